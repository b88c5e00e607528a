#include "scene/units.hpp"

#include <cmath>
#include <cstdio>

namespace granflow::scene {

namespace {
void append_power(std::string& out, const char* base, double p) {
    if (p == 0) return;
    if (!out.empty()) out += ' ';
    out += base;
    if (p != 1) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "^%g", p);
        out += buf;
    }
}
}  // namespace

std::string Dim::si_unit() const {
    std::string s;
    append_power(s, "kg", M);
    append_power(s, "m", L);
    append_power(s, "s", T);
    return s.empty() ? "1" : s;
}

double ReducedUnits::tau() const { return std::sqrt(d / g); }

double ReducedUnits::factor(const Dim& dim) const {
    return std::pow(d, dim.L) * std::pow(m, dim.M) * std::pow(tau(), dim.T);
}

}  // namespace granflow::scene
