// The reader's core (reader_core.hpp): errors, suggestions for misspelt keys, key declaration.
#include "scene/reader_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string_view>

namespace granflow::scene {

void Scene::fail(const std::string& key, const std::string& value,
                 const std::string& allowed) const {
    auto it = where.find(key);
    std::string place = it != where.end() ? it->second : source;
    throw SceneError(place + ": " + key + " = " + value + ": " + allowed, key, value);
}

namespace detail {

std::string fmt(double v) {
    return format_number(v);
}

namespace {

// Edit distance of a and b, counting a swap of two neighbouring letters as one edit (optimal
// string alignment: Damerau 1964, with Levenshtein's insertions, deletions and substitutions).
std::size_t edit_distance(std::string_view a, std::string_view b) {
    const std::size_t n = a.size(), m = b.size();
    std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
    for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
    for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
    for (std::size_t i = 1; i <= n; ++i)
        for (std::size_t j = 1; j <= m; ++j) {
            const std::size_t sub = a[i - 1] == b[j - 1] ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + sub});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    return d[n][m];
}

// A name is taken for a misspelling of an allowed one within a third of the allowed name's
// length (at least one edit): "openning" for "opening", "widht" for "width", "muu" for "mu".
bool near(std::string_view written, std::string_view allowed) {
    return edit_distance(written, allowed) <= std::max<std::size_t>(1, allowed.size() / 3);
}

// The allowed names nearest to `written` (all at the smallest distance), if near enough.
std::vector<std::string> nearest(std::string_view written, const std::set<std::string>& allowed) {
    std::vector<std::string> best;
    std::size_t best_d = std::numeric_limits<std::size_t>::max();
    for (const std::string& a : allowed) {
        if (!near(written, a)) continue;
        const std::size_t d = edit_distance(written, a);
        if (d < best_d) best.clear();
        if (d <= best_d) {
            best_d = d;
            best.push_back(a);
        }
    }
    return best;
}

std::string quoted_list(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "'" : ", '") + n + "'";
    return out;
}

// A TOML value on one line as toml++ writes it, except floating-point numbers, written as fmt()
// does (toml++ writes 17 significant digits); ".0" is kept on a whole number so it still reads as
// a float.
void write_value(std::ostream& out, const toml::node& n) {
    if (const auto* f = n.as_floating_point()) {
        std::string t = fmt(f->get());
        if (t.find_first_of(".eEn") == std::string::npos) t += ".0";  // n: inf, nan
        out << t;
    } else if (const auto* a = n.as_array()) {
        out << "[";
        for (std::size_t i = 0; i < a->size(); ++i) {
            out << (i ? ", " : " ");
            write_value(out, *a->get(i));
        }
        out << (a->empty() ? "]" : " ]");
    } else if (const auto* t = n.as_table()) {
        out << "{";
        bool first = true;
        for (auto&& [k, v] : *t) {
            out << (first ? " " : ", ") << k.str() << " = ";
            write_value(out, v);
            first = false;
        }
        out << (first ? "}" : " }");
    } else {
        n.visit([&](auto&& v) { out << v; });
    }
}

}  // namespace

double as_double(const toml::node& n) {
    if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
    return n.as_floating_point()->get();
}

Check positive() {
    return {[](double v) { return v > 0; }, "must be > 0"};
}
Check nonnegative() {
    return {[](double v) { return v >= 0; }, "must be >= 0"};
}
// A bound from the scene (a channel's length) is written to 4 significant digits when its
// shortest text is longer, and the message says so.
Check within(double lo, double hi, bool hi_open) {
    auto bound = [](double b) {
        char t[32];
        std::snprintf(t, sizeof t, "%.4g", b);
        return std::make_pair(std::string(t), std::string(t) != fmt(b));
    };
    const auto [l, lr] = bound(lo);
    const auto [h, hr] = bound(hi);
    return {[=](double v) { return v >= lo && (hi_open ? v < hi : v <= hi); },
            "must be in [" + l + ", " + h + (hi_open ? ")" : "]") +
                (lr || hr ? " (bounds to 4 significant digits)" : "")};
}

std::string Reader::one_line(const toml::node& n) {
    std::ostringstream value;
    write_value(value, n);
    std::string out;
    for (char c : value.str()) {
        if (c == '\n' || c == '\r' || c == '\t') c = ' ';
        if (c == ' ' && !out.empty() && out.back() == ' ') continue;
        out += c;
    }
    if (out.size() > 80) out = out.substr(0, 77) + "...";
    return out;
}

std::string Reader::place(const std::string& key, const toml::node* n) const {
    if (auto it = overridden_.find(key); it != overridden_.end()) return it->second;
    // A section that a --set created has no place in the file: name that --set.
    for (const auto& [k, where] : overridden_)
        if (k.rfind(key + ".", 0) == 0) return where;
    if (n) {
        const auto& src = n->source();
        std::string file = src.path ? *src.path : source_;
        return file + ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column);
    }
    return source_;
}

void Reader::fail(const std::string& key, const toml::node* n, const std::string& what,
                  bool unknown) const {
    const std::string value = n ? one_line(*n) : "";
    throw SceneError(place(key, n) + ": " + key + (n ? " = " + value : "") + ": " + what, key,
                     value, unknown, n ? static_cast<int>(n->source().begin.line) : 0);
}

void Reader::fail_value(const Scene& s, const std::string& key, double v,
                        const std::string& what) const {
    if (const toml::node* n = root_.at_path(key).node()) fail(key, n, what);
    auto it = s.where.find(key);
    throw SceneError(
        (it != s.where.end() ? it->second : source_) + ": " + key + " = " + fmt(v) + ": " + what,
        key, fmt(v));
}

std::string Reader::named(const Scene& s, const std::string& key, double v) const {
    auto it = s.where.find(key);
    std::string at = it != s.where.end() ? it->second : source_;
    const std::string pre = source_ + " (";
    if (at.rfind(pre, 0) == 0 && at.back() == ')')
        at = at.substr(pre.size(), at.size() - pre.size() - 1);
    return key + " = " + fmt(v) + " m (" + at + ")";
}

const toml::node* Reader::find(const std::string& key) {
    known_.insert(key);
    // A value where a section belongs ("channel = 3") is named as such, not as a missing key.
    for (auto dot = key.find('.'); dot != std::string::npos; dot = key.find('.', dot + 1)) {
        const std::string parent = key.substr(0, dot);
        const toml::node* p = root_.at_path(parent).node();
        if (p && !p->is_table())
            fail(parent, p, "must be a section (a table of keys), not a value");
    }
    return root_.at_path(key).node();
}

void Reader::record(Scene& s, const std::string& key, const toml::node* n) const {
    s.where[key] = place(key, n);
}

double Reader::number(Scene& s, const std::string& key, const Dim& dim, const Check& check,
                      std::optional<double> fallback, const std::string& what_default) {
    const toml::node* n = find(key);
    std::string unit = dim.si_unit();
    std::string form = unit == "1" ? "a number" : "a number in " + unit + " or { reduced = X }";
    if (!n) {
        if (!fallback) {
            fail_misspelt(key);
            throw SceneError(source_ + ": missing required key '" + key + "' (" + form + ")", key,
                             "");
        }
        s.where[key] =
            source_ + " (default" + (what_default.empty() ? "" : ": " + what_default) + ")";
        return *fallback;
    }
    record(s, key, n);
    double v = 0;
    if (n->is_number()) {
        v = as_double(*n);
    } else if (const toml::table* t = n->as_table(); t && dim.si_unit() != "1") {
        const toml::node* r = t->get("reduced");
        if (t->size() != 1 || !r || !r->is_number())
            fail(key, n, "expected " + form + " (the only key of the table is 'reduced')");
        if (!(units.g > 0)) fail(key, n, "reduced units need gravity.g > 0 (tau = sqrt(d/g))");
        v = as_double(*r) * units.factor(dim);
    } else {
        fail(key, n, "expected " + form);
    }
    if (!std::isfinite(v)) fail(key, n, "must be a finite number");
    if (!check.ok(v)) fail(key, n, check.allowed + (unit == "1" ? "" : " (" + unit + ")"));
    return v;
}

long long Reader::integer(Scene& s, const std::string& key, long long lo, long long hi,
                          long long fallback) {
    const toml::node* n = find(key);
    if (!n) {
        s.where[key] = source_ + " (default)";
        return fallback;
    }
    record(s, key, n);
    if (!n->is_integer()) fail(key, n, "expected an integer");
    long long v = n->as_integer()->get();
    if (v < lo || v > hi)
        fail(key, n,
             "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
}

std::string Reader::text(Scene& s, const std::string& key, const std::string& fallback) {
    const toml::node* n = find(key);
    if (!n) {
        s.where[key] = source_ + " (default)";
        return fallback;
    }
    record(s, key, n);
    if (!n->is_string()) fail(key, n, "expected a string");
    return n->as_string()->get();
}

bool Reader::boolean(Scene& s, const std::string& key, bool fallback) {
    const toml::node* n = find(key);
    if (!n) {
        s.where[key] = source_ + " (default)";
        return fallback;
    }
    record(s, key, n);
    if (!n->is_boolean()) fail(key, n, "expected true or false");
    return n->as_boolean()->get();
}

std::vector<double> Reader::numbers(Scene& s, const std::string& key, const Dim& dim,
                                    const Check& check) {
    const toml::node* n = find(key);
    if (!n) {
        s.where[key] = source_ + " (default: none)";
        return {};
    }
    record(s, key, n);
    const toml::array* a = n->as_array();
    if (!a) fail(key, n, "expected a list of numbers, e.g. [1.0, 1.5]");
    std::vector<double> out;
    for (const toml::node& e : *a) {
        double v = 0;
        if (e.is_number()) {
            v = as_double(e);
        } else if (const toml::table* t = e.as_table(); t && t->size() == 1 && t->get("reduced") &&
                                                        t->get("reduced")->is_number() &&
                                                        units.g > 0) {
            v = as_double(*t->get("reduced")) * units.factor(dim);
        } else {
            fail(key, n,
                 "every entry must be a number in " + dim.si_unit() + " or { reduced = X }");
        }
        if (!std::isfinite(v) || !check.ok(v))
            fail(
                key, n,
                "every entry " + check.allowed + " (" + dim.si_unit() + "); " + fmt(v) + " is not");
        out.push_back(v);
    }
    return out;
}

bool Reader::present(const std::string& key) {
    known_.insert(key);
    return root_.at_path(key).node() != nullptr;
}

bool Reader::known(const std::string& key) const {
    if (known_.count(key)) return true;
    const auto it = known_.lower_bound(key + ".");
    return it != known_.end() && it->rfind(key + ".", 0) == 0;
}

void Reader::fail_misspelt(const std::string& key) const {
    std::string prefix;
    const toml::table* t = &root_;
    for (std::size_t from = 0;;) {
        const std::size_t dot = key.find('.', from);
        const std::string part = key.substr(from, dot == std::string::npos ? dot : dot - from);
        const std::string full = prefix.empty() ? part : prefix + "." + part;
        const toml::node* here = t->get(part);
        if (!here || dot == std::string::npos || !here->is_table()) {
            for (auto&& [k, node] : *t) {
                const std::string written(k.str());
                const std::string wkey = prefix.empty() ? written : prefix + "." + written;
                if (known(wkey) || !near(written, part)) continue;
                const bool section = dot != std::string::npos;
                fail(wkey, &node,
                     std::string(section ? "unknown section" : "unknown key") +
                         ", nearest allowed: '" + part + "' (" +
                         (section ? "section [" + full + "], which holds required keys, is missing)"
                                  : "key " + full + " is required and missing)"),
                     true);
            }
            return;
        }
        t = here->as_table();
        prefix = full;
        from = dot + 1;
    }
}

std::vector<SceneError> Reader::unknown_keys(const std::set<std::string>& skip) const {
    std::vector<SceneError> out;
    walk(root_, "", skip, out);
    return out;
}

void Reader::walk(const toml::table& t, const std::string& prefix,
                  const std::set<std::string>& skip, std::vector<SceneError>& out) const {
    for (auto&& [k, node] : t) {
        std::string key =
            prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        if (known_.count(key)) continue;  // a value (a { reduced = X } table included)
        if (prefix.empty() && skip.count(key)) continue;
        bool is_section = false;
        for (auto& kn : known_)
            if (kn.rfind(key + ".", 0) == 0) is_section = true;
        if (is_section && node.is_table()) {
            walk(*node.as_table(), key, skip, out);
            continue;
        }
        std::string allowed;
        std::set<std::string> names;  // the allowed names here
        for (auto& kn : known_) {
            auto dot = kn.rfind('.');
            std::string parent = dot == std::string::npos ? "" : kn.substr(0, dot);
            if (parent == prefix) {
                allowed += (allowed.empty() ? "" : ", ") + kn.substr(parent.empty() ? 0 : dot + 1);
                names.insert(kn.substr(parent.empty() ? 0 : dot + 1));
            }
        }
        if (prefix.empty()) {
            names.clear();
            for (auto& kn : known_) names.insert(kn.substr(0, kn.find('.')));
            allowed.clear();
            for (auto& sec : names) allowed += (allowed.empty() ? "" : ", ") + sec;
        }
        const std::vector<std::string> close = nearest(k.str(), names);
        const std::string hint = close.empty() ? "" : ", nearest allowed: " + quoted_list(close);
        try {
            if (prefix.empty())
                fail(key, &node,
                     "unknown section or key" + hint + " (allowed sections: " + allowed + ")",
                     true);
            fail(key, &node,
                 "unknown key" + hint + " (allowed in [" + prefix + "]: " + allowed + ")", true);
        } catch (const SceneError& e) {
            out.push_back(e);
        }
    }
}

}  // namespace detail
}  // namespace granflow::scene
