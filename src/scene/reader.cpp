#include "scene/reader.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "scene/units.hpp"

namespace granflow::scene {

const char* to_string(NormalLaw law) {
    switch (law) {
        case NormalLaw::hertz: return "hertz";
        case NormalLaw::hertz_literal: return "hertz_literal";
        case NormalLaw::linear: return "linear";
    }
    return "?";
}
const char* to_string(Integrator i) {
    return i == Integrator::verlet ? "verlet" : "symplectic_euler";
}
const char* to_string(ColourBy c) {
    switch (c) {
        case ColourBy::contact: return "contact";
        case ColourBy::contacts: return "contacts";
        case ColourBy::chain: return "chain";
        case ColourBy::speed: return "speed";
        case ColourBy::none: return "none";
        case ColourBy::force: return "force";
    }
    return "?";
}
const char* to_string(TangentialLaw t) { return t == TangentialLaw::viscous ? "viscous" : "spring"; }
const char* to_string(ForceUnit u) { return u == ForceUnit::newton ? "N" : "mg"; }

bool parse_hex_colour(const std::string& text, std::array<int, 3>& out) {
    std::string h = !text.empty() && text[0] == '#' ? text.substr(1) : text;
    if (h.size() != 6) return false;
    for (char c : h)
        if (!std::isxdigit(static_cast<unsigned char>(c))) return false;
    for (int k = 0; k < 3; ++k) out[k] = std::stoi(h.substr(2 * k, 2), nullptr, 16);
    return true;
}

const char* to_string(ShapeKind k) {
    switch (k) {
        case ShapeKind::channel: return "channel";
        case ShapeKind::silo: return "silo";
        case ShapeKind::hopper: return "hopper";
        case ShapeKind::none: return "none";
    }
    return "?";
}

const char* to_string(ClogRestart r) { return r == ClogRestart::off ? "off" : "remove_arch"; }
const char* to_string(Arrivals a) { return a == Arrivals::poisson ? "poisson" : "regular"; }
const char* to_string(Shape s) { return s == Shape::bead ? "bead" : "disk"; }
const char* to_string(Precision p) { return p == Precision::mixed ? "mixed" : "double"; }
const char* to_string(FillKind k) {
    switch (k) {
        case FillKind::none: return "none";
        case FillKind::lattice: return "lattice";
        case FillKind::random: return "random";
        case FillKind::file: return "file";
    }
    return "?";
}

void Scene::fail(const std::string& key, const std::string& value,
                 const std::string& allowed) const {
    auto it = where.find(key);
    std::string place = it != where.end() ? it->second : source;
    throw SceneError(place + ": " + key + " = " + value + ": " + allowed);
}

namespace {

// A number as messages write it (scene::format_number).
std::string fmt(double v) {
    return format_number(v);
}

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

// A number node as a double. An integer too large for a double's 53-bit mantissa is rounded
// (toml++'s value<double>() declines it, which must not become an uncaught bad_optional_access).
double as_double(const toml::node& n) {
    if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
    return n.as_floating_point()->get();
}

// A check on a number: ok(v) and the text saying what is allowed.
struct Check {
    std::function<bool(double)> ok;
    std::string allowed;
};
Check positive() { return {[](double v) { return v > 0; }, "must be > 0"}; }
Check nonnegative() { return {[](double v) { return v >= 0; }, "must be >= 0"}; }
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

class Reader {
public:
    Reader(toml::table& root, std::string source, std::map<std::string, std::string> overridden)
        : root_(root), source_(std::move(source)), overridden_(std::move(overridden)) {}

    ReducedUnits units;  // set once d, m and g are read

    const std::string& source() const { return source_; }

    // The value as it reads in TOML, on one line and at most 80 characters (a table or array can
    // be long and span lines; the error stays one line).
    static std::string one_line(const toml::node& n) {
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

    std::string place(const std::string& key, const toml::node* n) const {
        if (auto it = overridden_.find(key); it != overridden_.end()) return it->second;
        // A section that a --set created has no place in the file: name that --set.
        for (const auto& [k, where] : overridden_)
            if (k.rfind(key + ".", 0) == 0) return where;
        if (n) {
            const auto& src = n->source();
            std::string file = src.path ? *src.path : source_;
            return file + ":" + std::to_string(src.begin.line) + ":" +
                   std::to_string(src.begin.column);
        }
        return source_;
    }

    [[noreturn]] void fail(const std::string& key, const toml::node* n, const std::string& what,
                           bool unknown = false) const {
        throw SceneError(place(key, n) + ": " + key + (n ? " = " + one_line(*n) : "") + ": " + what,
                         key, unknown, n ? static_cast<int>(n->source().begin.line) : 0);
    }

    // The same error for a key that may have been defaulted: its place and value as written (or
    // its --set), or "FILE (default...)" and the value the default took.
    [[noreturn]] void fail_value(const Scene& s, const std::string& key, double v,
                                 const std::string& what) const {
        if (const toml::node* n = root_.at_path(key).node()) fail(key, n, what);
        auto it = s.where.find(key);
        throw SceneError((it != s.where.end() ? it->second : source_) + ": " + key + " = " +
                             fmt(v) + ": " + what,
                         key);
    }

    // Another key an error names: "key = v m (FILE:LINE:COLUMN)", "(--set ...)" or "(default: ..)".
    std::string named(const Scene& s, const std::string& key, double v) const {
        auto it = s.where.find(key);
        std::string at = it != s.where.end() ? it->second : source_;
        const std::string pre = source_ + " (";
        if (at.rfind(pre, 0) == 0 && at.back() == ')')
            at = at.substr(pre.size(), at.size() - pre.size() - 1);
        return key + " = " + fmt(v) + " m (" + at + ")";
    }

    const toml::node* find(const std::string& key) {
        known_.insert(key);
        // A value where a section belongs ("channel = 3") is named as such, not as a missing key.
        for (auto dot = key.find('.'); dot != std::string::npos; dot = key.find('.', dot + 1)) {
            const std::string parent = key.substr(0, dot);
            const toml::node* p = root_.at_path(parent).node();
            if (p && !p->is_table()) fail(parent, p, "must be a section (a table of keys), not a value");
        }
        return root_.at_path(key).node();
    }

    void record(Scene& s, const std::string& key, const toml::node* n) const {
        s.where[key] = place(key, n);
    }

    // A dimensional number: plain SI, or { reduced = X }.
    double number(Scene& s, const std::string& key, const Dim& dim, const Check& check,
                  std::optional<double> fallback, const std::string& what_default = {}) {
        const toml::node* n = find(key);
        std::string unit = dim.si_unit();
        std::string form = unit == "1" ? "a number" : "a number in " + unit + " or { reduced = X }";
        if (!n) {
            if (!fallback) {
                fail_misspelt(key);
                throw SceneError(source_ + ": missing required key '" + key + "' (" + form + ")",
                                 key);
            }
            s.where[key] = source_ + " (default" + (what_default.empty() ? "" : ": " + what_default) + ")";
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
            if (!(units.g > 0))
                fail(key, n, "reduced units need gravity.g > 0 (tau = sqrt(d/g))");
            v = as_double(*r) * units.factor(dim);
        } else {
            fail(key, n, "expected " + form);
        }
        if (!std::isfinite(v)) fail(key, n, "must be a finite number");
        if (!check.ok(v)) fail(key, n, check.allowed + (unit == "1" ? "" : " (" + unit + ")"));
        return v;
    }

    long long integer(Scene& s, const std::string& key, long long lo, long long hi,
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
            fail(key, n, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        return v;
    }

    template <class E>
    E choice(Scene& s, const std::string& key, std::initializer_list<std::pair<const char*, E>> options,
             E fallback) {
        const toml::node* n = find(key);
        std::string allowed = "one of";
        for (auto& [name, e] : options) allowed += std::string(" \"") + name + "\"";
        if (!n) {
            s.where[key] = source_ + " (default)";
            return fallback;
        }
        record(s, key, n);
        if (!n->is_string()) fail(key, n, "expected a string, " + allowed);
        const std::string& v = n->as_string()->get();
        for (auto& [name, e] : options)
            if (v == name) return e;
        fail(key, n, "must be " + allowed);
    }

    std::string text(Scene& s, const std::string& key, const std::string& fallback) {
        const toml::node* n = find(key);
        if (!n) {
            s.where[key] = source_ + " (default)";
            return fallback;
        }
        record(s, key, n);
        if (!n->is_string()) fail(key, n, "expected a string");
        return n->as_string()->get();
    }

    bool boolean(Scene& s, const std::string& key, bool fallback) {
        const toml::node* n = find(key);
        if (!n) {
            s.where[key] = source_ + " (default)";
            return fallback;
        }
        record(s, key, n);
        if (!n->is_boolean()) fail(key, n, "expected true or false");
        return n->as_boolean()->get();
    }

    // A list of numbers in SI (each may also be { reduced = X }), each passing check.
    std::vector<double> numbers(Scene& s, const std::string& key, const Dim& dim, const Check& check) {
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
                                                            t->get("reduced")->is_number() && units.g > 0) {
                v = as_double(*t->get("reduced")) * units.factor(dim);
            } else {
                fail(key, n, "every entry must be a number in " + dim.si_unit() + " or { reduced = X }");
            }
            if (!std::isfinite(v) || !check.ok(v))
                fail(key, n, "every entry " + check.allowed + " (" + dim.si_unit() + "); " + fmt(v) + " is not");
            out.push_back(v);
        }
        return out;
    }

    bool present(const std::string& key) {
        known_.insert(key);
        return root_.at_path(key).node() != nullptr;
    }

    // Every key in the file must have been asked for: each one that was not, as an error, in
    // the file's order; keys under a top-level section in `skip` are not looked at.
    std::vector<SceneError> unknown_keys(const std::set<std::string>& skip = {}) const {
        std::vector<SceneError> out;
        walk(root_, "", skip, out);
        return out;
    }
    const std::set<std::string>& known_keys() const { return known_; }

  private:
    // A key or section is known when it was asked for, or a key asked for lies inside it.
    bool known(const std::string& key) const {
        if (known_.count(key)) return true;
        const auto it = known_.lower_bound(key + ".");
        return it != known_.end() && it->rfind(key + ".", 0) == 0;
    }

    // Required key `key` is missing: if the file has, where it belongs, an unknown key or section
    // near its name (a misspelling), that is the error, named as an unknown key.
    void fail_misspelt(const std::string& key) const {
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
                             (section
                                  ? "section [" + full + "], which holds required keys, is missing)"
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

    void walk(const toml::table& t, const std::string& prefix, const std::set<std::string>& skip,
              std::vector<SceneError>& out) const {
        for (auto&& [k, node] : t) {
            std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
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
                     "unknown key" + hint + " (allowed in [" + prefix + "]: " + allowed + ")",
                     true);
            } catch (const SceneError& e) {
                out.push_back(e);
            }
        }
    }

    toml::table& root_;
    std::string source_;
    std::map<std::string, std::string> overridden_;
    std::set<std::string> known_;
};

// Exponents p, q of the normal law F = k delta^p + gamma v delta^q (MODEL.md).
void law_exponents(NormalLaw law, double& p, double& q) {
    switch (law) {
        case NormalLaw::hertz: p = 1.5; q = 0.5; return;
        case NormalLaw::hertz_literal: p = 2.0; q = 1.0; return;
        case NormalLaw::linear: p = 1.0; q = 0.0; return;
    }
}

// [render], [movie], [snapshots], [frames], [dump]: pictures, movies and per-grain dumps.
void read_outputs(Reader& r, toml::table& root, Scene& s) {
    auto at = [&](const std::string& key) { return root.at_path(key).node(); };
    Render& rd = s.render;
    rd.width = static_cast<int>(r.integer(s, "render.width", 0, 8192, 0));
    if (rd.width != 0 && rd.width < 16)
        r.fail("render.width", at("render.width"), "must be 0 (from the camera's aspect) or in [16, 8192]");
    rd.height = static_cast<int>(r.integer(s, "render.height", 16, 8192, 1280));
    const std::string bg = r.text(s, "render.background", "#f5f5f0");
    if (!parse_hex_colour(bg, rd.background))
        r.fail("render.background", at("render.background"), "expected a colour \"#rrggbb\" (six hex digits)");
    rd.color = r.choice<ColourBy>(s, "render.color",
                                  {{"contact", ColourBy::contact}, {"contacts", ColourBy::contacts},
                                   {"chain", ColourBy::chain}, {"speed", ColourBy::speed}, {"none", ColourBy::none},
                                   {"force", ColourBy::force}},
                                  ColourBy::contact);
    // render.camera: "channel", or a region { x0, y0, x1, y1 } (each in m or { reduced = X }).
    const std::string cam_form =
        "expected \"channel\" or a region { x0 = .., y0 = .., x1 = .., y1 = .. } (m or { reduced = X })";
    if (const toml::node* cam = r.find("render.camera")) {
        r.record(s, "render.camera", cam);
        if (cam->is_string()) {
            if (cam->as_string()->get() != "channel") r.fail("render.camera", cam, cam_form);
            rd.camera_channel = true;
        } else if (const toml::table* t = cam->as_table()) {
            for (auto&& [k, v] : *t) {
                const std::string name(k.str());
                if (name != "x0" && name != "y0" && name != "x1" && name != "y1")
                    r.fail("render.camera", cam, "unknown key '" + name + "'; " + cam_form, true);
                (void)v;
            }
            auto coord = [&](const char* c) {
                const std::string key = std::string("render.camera.") + c;
                if (!at(key)) r.fail("render.camera", cam, std::string("missing ") + c + "; " + cam_form);
                return r.number(s, key, kLength, {[](double) { return true; }, ""}, std::nullopt);
            };
            rd.camera_channel = false;
            rd.camera_x0 = coord("x0");
            rd.camera_y0 = coord("y0");
            rd.camera_x1 = coord("x1");
            rd.camera_y1 = coord("y1");
            if (!(rd.camera_x1 > rd.camera_x0) || !(rd.camera_y1 > rd.camera_y0))
                r.fail("render.camera", cam, "the region needs x1 > x0 and y1 > y0");
        } else {
            r.fail("render.camera", cam, cam_form);
        }
    } else {
        s.where["render.camera"] = r.source() + " (default)";
    }
    rd.contacts = r.boolean(s, "render.contacts", false);
    rd.window = r.boolean(s, "render.window", true);
    rd.overlay = r.boolean(s, "render.overlay", true);
    rd.legend = r.boolean(s, "render.legend", true);
    rd.speed_max = r.number(s, "render.speed_max", kSpeed, nonnegative(), 0.0, "each frame's largest speed");
    // A force: N, or { reduced = X } in m g (the reduced unit m d / tau^2).
    rd.force_max = r.number(s, "render.force_max", Dim{1, 1, -2}, nonnegative(), 0.0,
                            "each frame's largest normal force");
    rd.force_unit = r.choice<ForceUnit>(s, "render.force_unit", {{"mg", ForceUnit::mg}, {"N", ForceUnit::newton}},
                                        ForceUnit::mg);

    const Check interval{[&](double v) { return v >= s.dt; }, "must be >= time.dt = " + fmt(s.dt) + " s"};
    s.movie.enabled = r.boolean(s, "movie.enabled", false);
    s.movie.interval = r.number(s, "movie.interval", kTime, interval, 0.01);
    s.movie.fps = r.number(s, "movie.fps", kDimless, {[](double v) { return v > 0 && v <= 1000; }, "must be in (0, 1000]"},
                           30.0);
    s.movie.crf = static_cast<int>(r.integer(s, "movie.crf", 0, 51, 20));
    s.movie.preset = r.choice<std::string>(
        s, "movie.preset",
        {{"ultrafast", "ultrafast"}, {"superfast", "superfast"}, {"veryfast", "veryfast"}, {"faster", "faster"},
         {"fast", "fast"}, {"medium", "medium"}, {"slow", "slow"}, {"slower", "slower"}, {"veryslow", "veryslow"}},
        "ultrafast");  // the cheapest to encode: docs/SCENE.md gives the measured trade-off

    s.snapshots.times = r.numbers(s, "snapshots.times", kTime, nonnegative());
    std::sort(s.snapshots.times.begin(), s.snapshots.times.end());
    for (std::size_t i = 1; i < s.snapshots.times.size(); ++i)
        if (s.snapshots.times[i] == s.snapshots.times[i - 1])
            r.fail("snapshots.times", at("snapshots.times"), "lists " + fmt(s.snapshots.times[i]) + " s twice");

    s.frames.enabled = r.boolean(s, "frames.enabled", false);
    s.frames.interval = r.number(s, "frames.interval", kTime, interval, 0.01);
    s.dump.enabled = r.boolean(s, "dump.enabled", false);
    s.dump.interval = r.number(s, "dump.interval", kTime, interval, 0.01);
    s.vtk.enabled = r.boolean(s, "vtk.enabled", false);
    s.vtk.interval = r.number(s, "vtk.interval", kTime, interval, 0.01);
    s.contact_list.enabled = r.boolean(s, "contacts.enabled", false);
    s.contact_list.interval = r.number(s, "contacts.interval", kTime, interval, 0.01);
}

// [geometry], [[walls]] and [[obstacles]] (docs/SCENE.md, "Geometry"). Values are range-checked
// here; the geometric checks that need the expanded segments (zero length, an opening, overlaps,
// window and band inside the walls) are physics::check_walls, run by physics::configure.
ShapeKind read_shape(Reader& r, Scene& s) {
    return s.geometry.shape = r.choice<ShapeKind>(
               s, "geometry.shape",
               {{"channel", ShapeKind::channel}, {"silo", ShapeKind::silo},
                {"hopper", ShapeKind::hopper}, {"none", ShapeKind::none}},
               ShapeKind::channel);
}

// A point [x, y] of a wall, each coordinate in m or { reduced = X }.
std::array<double, 2> read_point(Reader& r, const std::string& key, const toml::node& n) {
    const toml::array* a = n.as_array();
    const std::string form = "each point must be [x, y], each in m or { reduced = X }";
    if (!a || a->size() != 2) r.fail(key, &n, form);
    std::array<double, 2> p{};
    for (int k = 0; k < 2; ++k) {
        const toml::node& c = *a->get(static_cast<std::size_t>(k));
        double v = 0;
        if (c.is_number()) {
            v = as_double(c);
        } else if (const toml::table* t = c.as_table();
                   t && t->size() == 1 && t->get("reduced") && t->get("reduced")->is_number()) {
            if (!(r.units.g > 0)) r.fail(key, &n, "reduced units need gravity.g > 0");
            v = as_double(*t->get("reduced")) * r.units.factor(kLength);
        } else {
            r.fail(key, &n, form);
        }
        if (!std::isfinite(v)) r.fail(key, &n, "coordinates must be finite");
        p[static_cast<std::size_t>(k)] = v;
    }
    return p;
}

// A number of an entry table (m, s, or dimensionless; { reduced = X } allowed when dim has one).
double entry_number(Reader& r, const std::string& key, const toml::node& n, const Dim& dim,
                    const Check& check) {
    double v = 0;
    if (n.is_number()) {
        v = as_double(n);
    } else if (const toml::table* t = n.as_table(); t && dim.si_unit() != "1" && t->size() == 1 &&
                                                    t->get("reduced") &&
                                                    t->get("reduced")->is_number()) {
        if (!(r.units.g > 0)) r.fail(key, &n, "reduced units need gravity.g > 0");
        v = as_double(*t->get("reduced")) * r.units.factor(dim);
    } else {
        r.fail(key, &n, dim.si_unit() == "1" ? "expected a number"
                                             : "expected a number in " + dim.si_unit() +
                                                   " or { reduced = X }");
    }
    if (!std::isfinite(v) || !check.ok(v)) r.fail(key, &n, check.allowed);
    return v;
}

// One entry of [[walls]] (obstacle = false) or [[obstacles]].
WallSpec read_wall_entry(Reader& r, const toml::table& t, const std::string& key, bool obstacle) {
    WallSpec w;
    w.key = key;
    w.name = key;
    static const std::set<std::string> wall_keys{"name",        "points", "closed",
                                                 "remove_at",   "gamma",  "restitution",
                                                 "restitution_speed", "mu"};
    for (auto&& [k, v] : t) {
        const std::string name(k.str());
        if (wall_keys.count(name) || (obstacle && name == "disk")) continue;
        r.fail(key + "." + name, &v,
               std::string("unknown key (allowed: name, points, closed, ") +
                   (obstacle ? "disk, " : "") +
                   "remove_at, gamma, restitution, restitution_speed, mu)",
               true);
    }
    if (const toml::node* n = t.get("name")) {
        if (!n->is_string() || n->as_string()->get().empty())
            r.fail(key + ".name", n, "expected a non-empty string");
        w.name = n->as_string()->get();
    }
    const toml::node* pts = t.get("points");
    const toml::node* disk = t.get("disk");
    if (disk) {
        if (pts) r.fail(key + ".disk", disk, "give either disk or points, not both");
        const toml::table* d = disk->as_table();
        if (!d || d->size() != 3 || !d->get("x") || !d->get("y") || !d->get("diameter"))
            r.fail(key + ".disk", disk, "expected { x = .., y = .., diameter = .. } (m or { reduced = X })");
        const Check any{[](double) { return true; }, ""};
        w.disk = true;
        w.points.push_back({entry_number(r, key + ".disk.x", *d->get("x"), kLength, any),
                            entry_number(r, key + ".disk.y", *d->get("y"), kLength, any)});
        w.radius = entry_number(r, key + ".disk.diameter", *d->get("diameter"), kLength,
                                positive()) / 2;
    } else {
        if (!pts) r.fail(key, &t, obstacle ? "needs points = [[x, y], ...] or disk = { x, y, diameter }"
                                           : "needs points = [[x, y], [x, y], ...]");
        const toml::array* a = pts->as_array();
        if (!a || a->size() < 2)
            r.fail(key + ".points", pts, "expected a list of at least two points [[x, y], [x, y], ...]");
        for (const toml::node& p : *a) w.points.push_back(read_point(r, key + ".points", p));
    }
    if (const toml::node* n = t.get("closed")) {
        if (!n->is_boolean()) r.fail(key + ".closed", n, "expected true or false");
        w.closed = n->as_boolean()->get();
        if (w.closed && w.points.size() < 3)
            r.fail(key + ".closed", n, "a closed polyline needs at least three points");
    }
    if (const toml::node* n = t.get("remove_at"))
        w.remove_at = entry_number(r, key + ".remove_at", *n, kTime, nonnegative());
    WallMaterial& m = w.material;
    const toml::node* g = t.get("gamma");
    const toml::node* e = t.get("restitution");
    const toml::node* v = t.get("restitution_speed");
    if (g && e) r.fail(key + ".restitution", e, "give either gamma or restitution, not both");
    if (v && !e) r.fail(key + ".restitution_speed", v, "only meaningful with restitution");
    if (g) {
        m.has_damping = true;
        m.gamma = entry_number(r, key + ".gamma", *g, Dim{0, 1, -1}, nonnegative());
    }
    if (e) {
        m.has_damping = m.from_restitution = true;
        m.restitution = entry_number(r, key + ".restitution", *e, kDimless,
                                     {[](double x) { return x > 0 && x <= 1; }, "must be in (0, 1]"});
        m.restitution_speed = 1.0;
        if (v) m.restitution_speed = entry_number(r, key + ".restitution_speed", *v, kSpeed, positive());
    }
    if (const toml::node* n = t.get("mu")) {
        m.has_mu = true;
        m.mu = entry_number(r, key + ".mu", *n, kDimless, nonnegative());
    }
    return w;
}

std::vector<WallSpec> read_wall_list(Reader& r, toml::table& root, Scene& s, const char* section) {
    std::vector<WallSpec> out;
    const toml::node* n = r.find(section);
    if (!n) return out;
    r.record(s, section, n);
    const toml::array* a = n->as_array();
    // An empty list is none (e.g. --set obstacles=[] takes a scene's obstacles away).
    if (!a || (!a->empty() && !a->is_array_of_tables()))
        r.fail(section, n, std::string("expected a list of tables, [[") + section + "]] (or [] for none)");
    const bool obstacle = std::string(section) == "obstacles";
    for (std::size_t k = 0; k < a->size(); ++k) {
        const toml::table& t = *a->get(k)->as_table();
        const std::string key = std::string(section) + "[" + std::to_string(k) + "]";
        out.push_back(read_wall_entry(r, t, key, obstacle));
        // Where each entry is, for the geometric checks' errors (physics/walls.cpp).
        r.record(s, key, &t);
        for (const char* sub : {"points", "disk", "remove_at"})
            if (const toml::node* sn = t.get(sub)) r.record(s, key + "." + sub, sn);
    }
    (void)root;
    return out;
}

// The law of a silo's or hopper's own walls (the gate's too): geometry.mu, and geometry.restitution
// (with geometry.restitution_speed) or geometry.gamma; what is left out is the scene's [wall] law.
void read_shape_material(Reader& r, toml::table& root, Scene& s) {
    WallMaterial& m = s.geometry.material;
    const bool has_g = r.present("geometry.gamma"), has_e = r.present("geometry.restitution");
    if (has_g && has_e)
        r.fail("geometry.restitution", root.at_path("geometry.restitution").node(),
               "give either geometry.gamma or geometry.restitution, not both");
    if (r.present("geometry.restitution_speed") && !has_e)
        r.fail("geometry.restitution_speed", root.at_path("geometry.restitution_speed").node(),
               "only meaningful with geometry.restitution");
    if (has_g) {
        m.has_damping = true;
        m.gamma = r.number(s, "geometry.gamma", Dim{0, 1, -1}, nonnegative(), std::nullopt);
    }
    if (has_e) {
        m.has_damping = m.from_restitution = true;
        m.restitution = r.number(s, "geometry.restitution", kDimless,
                                 {[](double v) { return v > 0 && v <= 1; }, "must be in (0, 1]"},
                                 std::nullopt);
        m.restitution_speed = r.number(s, "geometry.restitution_speed", kSpeed, positive(), 1.0);
    }
    if (r.present("geometry.mu")) {
        m.has_mu = true;
        m.mu = r.number(s, "geometry.mu", kDimless, nonnegative(), std::nullopt);
    }
}

// The keys of a shape other than the channel; channel.width, .length and .opening then hold its
// bounding box (the frame the inflow, the fill and the window are placed in) and opening.
void read_shape_keys(Reader& r, toml::table& root, Scene& s, double d_max) {
    Geometry& g = s.geometry;
    for (const char* k : {"channel.width", "channel.length", "channel.opening"})
        if (const toml::node* n = root.at_path(k).node())
            r.fail(k, n, std::string("has no effect with geometry.shape = \"") + to_string(g.shape) +
                             "\"; give the geometry.* keys (docs/SCENE.md)");
    const bool shaped = g.shape != ShapeKind::none;
    auto unused = [&](const char* key, const char* used_by) {
        if (const toml::node* n = root.at_path(key).node())
            r.fail(key, n, std::string("has no effect with geometry.shape = \"") +
                               to_string(g.shape) + "\"; it is used by " + used_by);
    };
    if (!shaped) {
        for (const char* k : {"geometry.width", "geometry.height", "geometry.opening",
                              "geometry.gate", "geometry.mu", "geometry.restitution",
                              "geometry.restitution_speed", "geometry.gamma"})
            unused(k, "the shapes \"silo\" and \"hopper\"");
    }
    if (g.shape != ShapeKind::hopper) {
        unused("geometry.angle", "geometry.shape = \"hopper\"");
        unused("geometry.vertical", "geometry.shape = \"hopper\"");
    }
    if (g.shape == ShapeKind::hopper) unused("geometry.height", "geometry.shape = \"silo\" (a hopper's height follows from its angle and geometry.vertical)");
    if (shaped) {
        g.width = r.number(s, "geometry.width", kLength, positive(), std::nullopt);
        if (g.width <= d_max)
            r.fail("geometry.width", root.at_path("geometry.width").node(),
                   "must be wider than the largest grain (" + fmt(d_max) + " m)");
        g.opening = r.number(s, "geometry.opening", kLength,
                             {[&](double v) { return v > 0 && v < g.width; },
                              "must be in (0, geometry.width) = (0, " + fmt(g.width) + ") m"},
                             std::nullopt);
        if (r.present("geometry.gate"))
            g.gate = r.number(s, "geometry.gate", kTime, nonnegative(), std::nullopt);
    }
    if (shaped) read_shape_material(r, root, s);
    if (g.shape == ShapeKind::silo) {
        g.height = r.number(s, "geometry.height", kLength, positive(), std::nullopt);
        s.channel = {g.width, g.height, g.opening};
    } else if (g.shape == ShapeKind::hopper) {
        g.angle = r.number(s, "geometry.angle", kDimless,
                           {[](double v) { return v > 0 && v < 90; },
                            "must be in (0, 90) degrees to the horizontal"},
                           std::nullopt);
        g.vertical = r.number(s, "geometry.vertical", kLength, nonnegative(), 0.0);
        // The inclines rise from the opening's edges to the vertical walls at x = 0 and W.
        const double incline = (g.width - g.opening) / 2 * std::tan(g.angle * M_PI / 180);
        g.height = incline + g.vertical;
        s.channel = {g.width, g.height, g.opening};
    }
}

// After the shape: the listed walls and obstacles; with geometry.shape = "none" the walls'
// bounding box becomes the frame (geometry.x0, y0 and channel.width, length).
void read_walls(Reader& r, toml::table& root, Scene& s) {
    Geometry& g = s.geometry;
    g.walls = read_wall_list(r, root, s, "walls");
    g.obstacles = read_wall_list(r, root, s, "obstacles");
    if (g.shape != ShapeKind::none) return;
    if (g.walls.empty())
        r.fail("geometry.shape", root.at_path("geometry.shape").node(),
               "\"none\" needs at least one [[walls]] entry");
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const WallSpec& w : g.walls)
        for (const auto& p : w.points) {
            x0 = std::min(x0, p[0]);
            x1 = std::max(x1, p[0]);
            y0 = std::min(y0, p[1]);
            y1 = std::max(y1, p[1]);
        }
    if (!(x1 > x0) || !(y1 > y0))
        r.fail("walls", root.at_path("walls").node(),
               "with geometry.shape = \"none\" the walls must span an area (their bounding box is "
               "the frame of the inflow, the fill and the window)");
    g.x0 = x0;
    g.y0 = y0;
    s.channel = {x1 - x0, y1 - y0, 0.0};
}

// Gates must open within the run: a gate time after time.until never happens. When time.until
// comes from the command line (--until, --set: a shortened trial run), it is a warning.
void check_gate_times(Reader& r, toml::table& root, Scene& s) {
    const auto until_at = s.where.find("time.until");
    const bool trial = until_at != s.where.end() && until_at->second.rfind("--set", 0) == 0;
    if (s.geometry.gate > s.until && trial)
        s.warnings.push_back("geometry.gate = " + fmt(s.geometry.gate) +
                             " s is after time.until = " + fmt(s.until) + " s (" +
                             until_at->second + "): the gate never opens in this run");
    else if (s.geometry.gate > s.until)
        r.fail("geometry.gate", root.at_path("geometry.gate").node(),
               "must be at most time.until = " + fmt(s.until) + " s (the gate would never open)");
    for (const auto* list : {&s.geometry.walls, &s.geometry.obstacles})
        for (std::size_t k = 0; k < list->size(); ++k) {
            const WallSpec& w = (*list)[k];
            if (w.remove_at > s.until && trial) {
                s.warnings.push_back(w.key + ".remove_at = " + fmt(w.remove_at) +
                                     " s is after time.until = " + fmt(s.until) + " s (" +
                                     until_at->second + "): this gate never opens in this run");
            } else if (w.remove_at > s.until) {
                const toml::node* sec = root.get(list == &s.geometry.walls ? "walls" : "obstacles");
                const toml::node* n = sec->as_array()->get(k)->as_table()->get("remove_at");
                r.fail(w.key + ".remove_at", n,
                       "must be at most time.until = " + fmt(s.until) +
                           " s (the gate would never open)");
            }
        }
}

// A default given in reduced units (the paper's values): its SI value, or none when gravity.g = 0
// leaves no reduced units (the key must then be given).
std::optional<double> reduced_default(const Reader& r, const Scene& s, double x, const Dim& dim) {
    return s.gravity > 0 ? std::optional<double>(x * r.units.factor(dim)) : std::nullopt;
}

// [grains] and gravity.g.
void read_grains(Reader& r, Scene& s) {
    // d, m and g first: they define the reduced units of every other key.
    s.grains.diameter = r.number(s, "grains.diameter", kLength, positive(), 0.002, "the paper's 2 mm");
    s.grains.mass = r.number(s, "grains.mass", kMass, positive(), 1e-6, "the paper's 1e-6 kg");
    s.gravity = r.number(s, "gravity.g", kAccel, nonnegative(), 4.9, "the paper's 9.8 sin 30 m/s^2");
    r.units = {s.grains.diameter, s.grains.mass, s.gravity};

    s.grains.shape = r.choice<Shape>(s, "grains.shape", {{"bead", Shape::bead}, {"disk", Shape::disk}},
                                     Shape::bead);
    s.grains.polydispersity = r.number(s, "grains.polydispersity", kDimless, within(0, 0.5, true), 0.0);
    // The grains' density: a bead of diameter d and mass m is a sphere, a disk a cylinder as thick
    // as it is wide. Solids lie between aerogels (about 1 kg/m^3) and osmium (22 590 kg/m^3; CRC
    // Handbook of Chemistry and Physics); a density a factor 10 beyond either is of no material,
    // most often a length given in m meant as reduced units or mm. (The paper's beads, 2 mm and
    // 1e-6 kg, are 239 kg/m^3, a light plastic foam.)
    const double d = s.grains.diameter,
                 vol = s.grains.shape == Shape::bead ? M_PI / 6 * d * d * d : M_PI / 4 * d * d * d;
    const double rho = s.grains.mass / vol;
    if (rho < 0.1 || rho > 2.3e5) {
        char t[32];
        std::snprintf(t, sizeof t, "%.4g", rho);
        s.warnings.push_back("grains.diameter = " + fmt(d) + " m and grains.mass = " +
                             fmt(s.grains.mass) + " kg make grains of density " + t +
                             " kg/m^3 (4 significant digits), far from any material (about 1 for "
                             "aerogels to 22590 for osmium): are the units right (m, kg)?");
    }
}

// [contact]: the grain-grain law.
void read_contact(Reader& r, Scene& s) {
    s.contact.normal = r.choice<NormalLaw>(
        s, "contact.normal",
        {{"hertz", NormalLaw::hertz}, {"hertz_literal", NormalLaw::hertz_literal}, {"linear", NormalLaw::linear}},
        NormalLaw::hertz);
    double p = 1.5, q = 0.5;
    law_exponents(s.contact.normal, p, q);
    // k_n: force / length^p = M L^(1-p) T^-2; gamma_n: force / (speed length^q) = M L^-q T^-1.
    s.contact.k_n = r.number(s, "contact.k_n", Dim{1 - p, 1, -2}, positive(),
                             reduced_default(r, s, 1e5, Dim{1 - p, 1, -2}), "the paper's 1e5 reduced");
    s.contact.gamma_n = r.number(s, "contact.gamma_n", Dim{-q, 1, -1}, nonnegative(),
                                 reduced_default(r, s, 80, Dim{-q, 1, -1}), "the paper's 80 reduced");
    s.contact.gamma_s = r.number(s, "contact.gamma_s", Dim{0, 1, -1}, nonnegative(),
                                 reduced_default(r, s, 40, Dim{0, 1, -1}), "the paper's 40 reduced");
    s.contact.mu = r.number(s, "contact.mu", kDimless, nonnegative(), 0.4, "the paper's 0.4");
    s.contact.tangential = r.choice<TangentialLaw>(
        s, "contact.tangential", {{"viscous", TangentialLaw::viscous}, {"spring", TangentialLaw::spring}},
        TangentialLaw::viscous);
    // k_t / k_n of the Cundall-Strack spring (physics/laws.hpp): LAMMPS's default 2/7 (Silbert et
    // al. 2001), for which a stuck bead's tangential oscillation (k_t (1/m + r^2/I) = 3.5 k_t/m)
    // has the normal one's frequency; up to 1, where it is sqrt(3.5) faster than the normal
    // oscillation that the time-step check (time.dt) measures, so larger ratios are refused.
    const bool spring = s.contact.tangential == TangentialLaw::spring;
    const bool given = r.present("contact.k_t_ratio");
    s.contact.k_t_ratio = r.number(s, "contact.k_t_ratio", kDimless,
                                   {[](double v) { return v > 0 && v <= 1; }, "must be in (0, 1]"},
                                   2.0 / 7.0, "LAMMPS's and Silbert et al.'s 2/7");
    if (given && !spring)
        r.fail_value(s, "contact.k_t_ratio", s.contact.k_t_ratio,
                     "only meaningful with contact.tangential = \"spring\"");
}

// [wall]: the grain-wall law, damped by wall.gamma or by wall.restitution (not both).
void read_wall_law(Reader& r, toml::table& root, Scene& s) {
    s.wall.k_n = r.number(s, "wall.k_n", Dim{0, 1, -2}, positive(), reduced_default(r, s, 1e5, Dim{0, 1, -2}),
                          "the paper's 1e5 reduced, linear");
    const bool has_gamma = r.present("wall.gamma");
    const bool has_rest = r.present("wall.restitution");
    if (has_gamma && has_rest)
        r.fail("wall.restitution", root.at_path("wall.restitution").node(),
               "give either wall.gamma or wall.restitution, not both");
    if (has_gamma) {
        s.wall.gamma = r.number(s, "wall.gamma", Dim{0, 1, -1}, nonnegative(), std::nullopt);
        s.wall.damping_from_restitution = false;
    } else {
        s.wall.restitution = r.number(s, "wall.restitution", kDimless,
                                      {[](double v) { return v > 0 && v <= 1; }, "must be in (0, 1]"},
                                      0.83, "the paper's stated 0.83");
        s.wall.damping_from_restitution = true;
    }
    s.wall.restitution_speed = r.number(s, "wall.restitution_speed", kSpeed, positive(), 1.0,
                                        "the paper's 1 m/s");
    s.wall.mu = r.number(s, "wall.mu", kDimless, nonnegative(), s.contact.mu, "contact.mu");
    if (has_gamma && r.present("wall.restitution_speed"))
        r.fail("wall.restitution_speed", root.at_path("wall.restitution_speed").node(),
               "only meaningful with wall.restitution");
}

// geometry.shape and its keys: [channel] for the plain channel, else read_shape_keys.
void read_frame(Reader& r, toml::table& root, Scene& s, double d_max) {
    if (read_shape(r, s) == ShapeKind::channel) {
        s.channel.width = r.number(s, "channel.width", kLength, positive(), std::nullopt);
        if (s.channel.width <= d_max)
            r.fail("channel.width", root.at_path("channel.width").node(),
                   "must be wider than the largest grain (" + fmt(d_max) + " m)");
        s.channel.length = r.number(s, "channel.length", kLength, positive(), std::nullopt);
        s.channel.opening = r.number(s, "channel.opening", kLength,
                                     {[&](double v) { return v >= 0 && v < s.channel.width; },
                                      "must be in [0, channel.width) = [0, " + fmt(s.channel.width) + ")"},
                                     std::nullopt);
        s.geometry.floor_thickness = r.number(s, "channel.floor_thickness", kLength, nonnegative(), 0.0,
                                              "0: a line");
        if (s.geometry.floor_thickness > 0 && s.channel.opening == 0)
            r.fail_value(s, "channel.floor_thickness", s.geometry.floor_thickness,
                         "a floor slab needs an opening to make a slot: channel.opening is 0; use 0");
    } else {
        read_shape_keys(r, root, s, d_max);
    }
}

// Room for the largest grain between the floor and channel.length: "[d_max, L] m", or why none.
std::string grain_room(const Reader& r, const Scene& s, double d_max) {
    const double L = s.channel.length;
    return L >= d_max ? "[" + fmt(d_max) + ", " + fmt(L) + "] m"
                      : "[" + fmt(d_max) + ", " + fmt(L) + "] m, which is empty: " +
                            r.named(s, "channel.length", L) +
                            " is shorter than the largest grain diameter; lengthen it";
}

// [inflow]; `room` is grain_room.
void read_inflow(Reader& r, Scene& s, double d_max, const std::string& room) {
    s.inflow.rate = r.number(s, "inflow.rate", kRate, nonnegative(), 0.0);
    s.inflow.arrivals = r.choice<Arrivals>(
        s, "inflow.arrivals", {{"poisson", Arrivals::poisson}, {"regular", Arrivals::regular}}, Arrivals::poisson);
    s.inflow.speed = r.number(s, "inflow.speed", kSpeed, nonnegative(), 0.0);
    s.inflow.speed_spread = r.number(s, "inflow.speed_spread", kSpeed,
                                     {[&](double v) { return v >= 0 && v <= s.inflow.speed; },
                                      "must be in [0, inflow.speed] = [0, " + fmt(s.inflow.speed) +
                                          "] m/s, so that no arrival starts upwards"},
                                     0.0);
    const double L = s.channel.length;
    s.inflow.band = r.number(s, "inflow.band", kLength, within(0, L, false),
                             reduced_default(r, s, 4, kLength).value_or(4 * s.grains.diameter), "4 d");
    // Arrivals are placed with their disk in the top band of the channel (Sources::insert_arrival):
    // the band must hold the largest grain and must not reach below the floor. A given band above L
    // is refused as it is read; the default 4 d is checked here, against the channel it is used in.
    if (s.inflow.rate > 0 && s.inflow.band < d_max)
        r.fail_value(s, "inflow.band", s.inflow.band,
                     "with inflow.rate > 0 it must hold the largest grain diameter and lie in "
                     "the channel, in " +
                         room);
    if (s.inflow.rate > 0 && s.inflow.band > L) {
        const std::string band_range =
            "with inflow.rate > 0 the band must reach from the largest grain diameter to at most "
            "channel.length, in " +
            room;
        r.fail_value(s, "inflow.band", s.inflow.band,
                     "does not fit this channel: " + r.named(s, "channel.length", L) +
                         " is shorter, so arrivals would be placed in or below the floor; " +
                         band_range + (L >= d_max ? ": set inflow.band" : ""));
    }
    s.inflow.max_attempts = static_cast<int>(r.integer(s, "inflow.max_attempts", 1, 100000, 20));
}

// [fill]: the kind and its keys, then the room a lattice or random fill needs; `room` is
// grain_room.
void read_fill(Reader& r, toml::table& root, Scene& s, double d_max, const std::string& room) {
    s.fill.kind = r.choice<FillKind>(
        s, "fill.kind", {{"none", FillKind::none}, {"lattice", FillKind::lattice}, {"random", FillKind::random},
                        {"file", FillKind::file}},
        FillKind::none);
    s.fill.count = static_cast<int>(r.integer(s, "fill.count", 0, 10000000, 0));
    s.fill.height = r.number(s, "fill.height", kLength, within(0, s.channel.length, false), 0.0);
    s.fill.gap = r.number(s, "fill.gap", kLength, nonnegative(), 0.01 * s.grains.diameter, "0.01 d");
    s.fill.file = r.text(s, "fill.file", "");
    if (s.fill.kind == FillKind::file) {
        if (s.fill.file.empty())
            r.fail("fill.kind", root.at_path("fill.kind").node(), "\"file\" needs fill.file (a state.csv)");
        // A relative path is relative to the scene file's folder.
        if (s.fill.file[0] != '/') {
            auto slash = s.source.rfind('/');
            if (slash != std::string::npos) s.fill.file = s.source.substr(0, slash + 1) + s.fill.file;
        }
    } else if (!s.fill.file.empty()) {
        r.fail("fill.file", root.at_path("fill.file").node(), "only used with fill.kind = \"file\"");
    }
    // A key that the chosen kind does not use is an error, not silently ignored.
    {
        const std::string kind = std::string("fill.kind = \"") + to_string(s.fill.kind) + "\"" +
                                 (root.at_path("fill.kind").node() ? "" : " (the default)");
        auto unused = [&](const char* key, const char* used_by) {
            if (const toml::node* n = root.at_path(key).node())
                r.fail(key, n, "has no effect with " + kind + "; it is used by " + used_by);
        };
        if (s.fill.kind == FillKind::none || s.fill.kind == FillKind::file) {
            unused("fill.count", "fill.kind = \"lattice\" and \"random\"");
            unused("fill.height", "fill.kind = \"lattice\" and \"random\"");
        }
        if (s.fill.kind != FillKind::lattice) unused("fill.gap", "fill.kind = \"lattice\" only");
    }
    const bool placed_fill = s.fill.kind == FillKind::lattice || s.fill.kind == FillKind::random;
    if (placed_fill && s.fill.count == 0 && s.fill.height == 0)
        r.fail("fill.kind", root.at_path("fill.kind").node(), "needs fill.count > 0 or fill.height > 0");
    // A lattice or random fill puts each disk in [0, W] x [0, fill_top()] (Sources::fill): there
    // must be room for the largest grain above the floor.
    const double L = s.channel.length;
    if (placed_fill && s.fill.height > 0 && s.fill.height < d_max)
        r.fail_value(
            s, "fill.height", s.fill.height,
            "must be 0 (with fill.count: up to channel.length - inflow.band) or leave room for the "
            "largest grain diameter above the floor: in " +
                room);
    if (placed_fill && s.fill.height == 0 && s.fill_top() - s.geometry.y0 < d_max)
        r.fail_value(s, "fill.height", 0.0,
                     "the fill goes up to channel.length - inflow.band = " + fmt(s.fill_top()) +
                         " m, which leaves no room for the largest grain diameter " + fmt(d_max) +
                         " m above the floor: " + r.named(s, "channel.length", L) +
                         " is shorter than " + r.named(s, "inflow.band", s.inflow.band) +
                         " plus that diameter; set fill.height in " + room +
                         (L >= d_max ? ", or a smaller inflow.band" : ""));
}

// [window]: the observation window, inside the channel's frame.
void read_window(Reader& r, Scene& s) {
    s.window.enabled = r.boolean(s, "window.enabled", true);
    // The default window is 9.5 d x 8 d on the floor over the opening (the paper's); a hopper's
    // inclines close in on its opening, so there it is at most as wide as the opening.
    const bool hopper = s.geometry.shape == ShapeKind::hopper;
    const bool narrowed = hopper && s.geometry.opening < 9.5 * s.grains.diameter;
    s.window.width = r.number(s, "window.width", kLength, positive(),
                              narrowed ? s.geometry.opening : 9.5 * s.grains.diameter,
                              narrowed ? "the hopper's opening, narrower than 9.5 d" : "9.5 d");
    s.window.height = r.number(s, "window.height", kLength, positive(), 8 * s.grains.diameter, "8 d");
    const double gx0 = s.geometry.x0, gy0 = s.geometry.y0;  // the frame's corner (0, 0 but for "none")
    s.window.x_center = r.number(s, "window.x_center", kLength,
                                 within(gx0, gx0 + s.channel.width, false),
                                 gx0 + s.channel.width / 2, "the channel's centre");
    s.window.y_bottom = r.number(s, "window.y_bottom", kLength,
                                 within(gy0, gy0 + s.channel.length, false), gy0);
    s.window.contact_gap = r.number(s, "window.contact_gap", kLength, nonnegative(), 0.0);
    // The window [x_center - width/2, x_center + width/2] x [y_bottom, y_bottom + height] must lie
    // in the channel [0, W] x [0, L] (when it is measured; a disabled window is neither measured
    // nor drawn). The size is named when it alone cannot fit, else the position when it was given.
    if (!s.window.enabled) return;
    const double W = s.channel.width, L = s.channel.length, ww = s.window.width, wh = s.window.height;
    const double xc = s.window.x_center - gx0, yb = s.window.y_bottom - gy0;
    const double tol = 1e-12;  // relative: a window ending at a wall, up to rounding, is in
    if (ww > W * (1 + tol))
        r.fail_value(s, "window.width", ww,
                     "the window must lie within the channel: at most " + r.named(s, "channel.width", W));
    if (xc - ww / 2 < -tol * W || xc + ww / 2 > W * (1 + tol))
        r.fail_value(s, "window.x_center", xc,
                     "the window (" + r.named(s, "window.width", ww) +
                         ") must lie within the channel's width (" + r.named(s, "channel.width", W) +
                         "): window.x_center must be in [" + fmt(ww / 2) + ", " + fmt(W - ww / 2) + "] m");
    if (wh > L * (1 + tol))
        r.fail_value(s, "window.height", wh,
                     "the window must lie within the channel: at most " + r.named(s, "channel.length", L));
    if (yb + wh > L * (1 + tol))
        r.fail_value(s, "window.y_bottom", yb,
                     "the window (" + r.named(s, "window.height", wh) +
                         ") must lie within the channel's length (" + r.named(s, "channel.length", L) +
                         "): window.y_bottom must be in [0, " + fmt(L - wh) + "] m");
}

// [checkpoint], [onset] and [neighbours].
// <section>.snapshot, .movie, .before, .after, .movie_interval, .height, with p's values as the
// defaults.
void read_event_pictures(Reader& r, Scene& s, const std::string& section, EventPictures& p) {
    const std::string k = section + ".";
    p.snapshot = r.boolean(s, k + "snapshot", p.snapshot);
    p.movie = r.boolean(s, k + "movie", p.movie);
    p.before = r.number(s, k + "before", kTime, nonnegative(), p.before);
    p.after = r.number(s, k + "after", kTime, nonnegative(), p.after);
    p.movie_interval = r.number(s, k + "movie_interval", kTime, positive(), p.movie_interval);
    p.height = static_cast<int>(r.integer(s, k + "height", 16, 8192, p.height));
}

void read_run_settings(Reader& r, Scene& s) {
    s.checkpoint.interval = r.number(s, "checkpoint.interval", kTime, nonnegative(), 1.0);
    s.onset.window = r.number(s, "onset.window", kTime, positive(), 0.5);
    s.onset.rise_fraction = r.number(s, "onset.rise_fraction", kDimless, positive(), 0.1);
    s.onset.outflow_fraction = r.number(s, "onset.outflow_fraction", kDimless, within(0, 1, false), 0.9);
    s.onset.contacts_level = r.number(s, "onset.contacts_level", kDimless, positive(), 1.2, "the paper's 1.2");
    s.onset.stop = r.boolean(s, "onset.stop", false);
    read_event_pictures(r, s, "onset", s.onset.pictures);
    s.neighbours.skin = r.number(s, "neighbours.skin", kLength, positive(), 0.1 * s.grains.diameter, "0.1 d");
}

// [numerics]: the pair arithmetic (physics/pair_kernel.hpp) and the integrator (physics/integrate.hpp).
void read_numerics(Reader& r, toml::table& root, Scene& s) {
    s.numerics.precision = r.choice(s, "numerics.precision",
                                    {{"double", Precision::double_}, {"mixed", Precision::mixed}},
                                    Precision::double_);
    s.numerics.fma = r.boolean(s, "numerics.fma", false);
    // The spring's pair kernel (physics/pair_kernel.hpp, pair_kernel_spring) is the double formula
    // as written: a choice it would not honour is refused rather than ignored.
    if (s.contact.tangential == TangentialLaw::spring) {
        if (s.numerics.precision != Precision::double_)
            r.fail("numerics.precision", root.at_path("numerics.precision").node(),
                   "contact.tangential = \"spring\" is computed in double precision only: use \"double\"");
        if (s.numerics.fma)
            r.fail("numerics.fma", root.at_path("numerics.fma").node(),
                   "contact.tangential = \"spring\" has no fused multiply-adds: use false");
    }
    s.numerics.integrator = r.choice<Integrator>(
        s, "numerics.integrator",
        {{"verlet", Integrator::verlet}, {"symplectic_euler", Integrator::symplectic_euler}}, Integrator::verlet);
}

// [time], run.seed and [output].
void read_time(Reader& r, toml::table& root, Scene& s) {
    s.dt = r.number(s, "time.dt", kTime, positive(), std::nullopt);
    s.until = r.number(s, "time.until", kTime, positive(), std::nullopt);
    if (s.until < s.dt)
        r.fail("time.until", root.at_path("time.until").node(), "must be at least time.dt = " + fmt(s.dt) + " s");
    s.seed = static_cast<std::uint64_t>(
        r.integer(s, "run.seed", 0, std::numeric_limits<long long>::max(), 1));

    s.output.interval = r.number(s, "output.interval", kTime,
                                 {[&](double v) { return v >= s.dt; }, "must be >= time.dt = " + fmt(s.dt) + " s"},
                                 0.01);
    s.output.outflow_window = r.number(s, "output.outflow_window", kTime, positive(), 0.1);
    s.output.mean_from = r.number(s, "output.mean_from", kTime, within(0, s.until, true), s.until / 2,
                                  "half of time.until");
}

// [clog] (docs/SCENE.md, "Clogging"): read only where a clog can happen (Scene::clog_detection);
// elsewhere any [clog] key is an error saying why. The default clog.time is 10 tau = 10 sqrt(d/g):
// several times the longest pause of a flowing discharge and the fall time through a small opening.
void read_clog(Reader& r, toml::table& root, Scene& s) {
    if (!s.clog_detection()) {  // any key of the section, whatever keys it will have
        if (const toml::table* t = root["clog"].as_table(); t && !t->empty()) {
            const auto first = t->begin();  // kept: the iterator holds the pair it yields
            r.fail("clog." + std::string(first->first.str()), &first->second,
                   "clogs are detected only with an opening of geometry.shape \"channel\", \"silo\" or "
                   "\"hopper\" (opening > 0), sink.enabled = true and gravity.g > 0; this scene has none");
        }
        return;
    }
    s.clog.time = r.number(s, "clog.time", kTime, positive(), reduced_default(r, s, 10, kTime), "10 sqrt(d/g)");
    s.clog.restart = r.choice(s, "clog.restart",
                              {{"off", ClogRestart::off}, {"remove_arch", ClogRestart::remove_arch}},
                              ClogRestart::off);
    read_event_pictures(r, s, "clog", s.clog.pictures);
}

// The sections in the order their keys are read: a key's default or check may use the keys
// read before it, and the first error a bad scene gets depends on this order.
using Step = std::function<void(Reader&, Scene&)>;
std::vector<Step> read_steps(toml::table& table) {
    toml::table* rt = &table;
    // What the steps share beyond the Scene: the largest grain and the room for it.
    auto d_max = std::make_shared<double>(0.0);
    auto room = std::make_shared<std::string>();
    return {
        [=](Reader& r, Scene& s) {
            read_grains(r, s);
            *d_max = s.largest_diameter();
        },
        [rt](Reader& r, Scene& s) { read_contact(r, s); },
        [rt](Reader& r, Scene& s) { read_wall_law(r, *rt, s); },
        [rt, d_max](Reader& r, Scene& s) { read_frame(r, *rt, s, *d_max); },
        [rt, d_max, room](Reader& r, Scene& s) {
            read_walls(r, *rt, s);
            *room = grain_room(r, s, *d_max);
        },
        [rt, d_max, room](Reader& r, Scene& s) { read_inflow(r, s, *d_max, *room); },
        [rt, d_max, room](Reader& r, Scene& s) { read_fill(r, *rt, s, *d_max, *room); },
        [rt](Reader& r, Scene& s) {
            s.sink.depth =
                r.number(s, "sink.depth", kLength, positive(), 2 * s.grains.diameter, "2 d");
            s.sink.enabled = r.boolean(s, "sink.enabled", true);
        },
        [rt](Reader& r, Scene& s) { read_window(r, s); },
        [rt](Reader& r, Scene& s) { read_run_settings(r, s); },
        [rt](Reader& r, Scene& s) { read_numerics(r, *rt, s); },
        [rt](Reader& r, Scene& s) { read_time(r, *rt, s); },
        [rt](Reader& r, Scene& s) { check_gate_times(r, *rt, s); },
        [rt](Reader& r, Scene& s) { read_clog(r, *rt, s); },
        [rt](Reader& r, Scene& s) { read_outputs(r, *rt, s); },
    };
}

// Removes the node a key names ("a.b", "walls[1].mu", "obstacles[0]") from t.
bool erase_node(toml::table& t, const std::string& key) {
    toml::node* parent = &t;
    std::string rest = key;
    while (true) {
        const std::size_t dot = rest.find('.');
        std::string part = rest.substr(0, dot);
        std::optional<std::size_t> index;
        if (const auto br = part.find('['); br != std::string::npos && part.back() == ']') {
            index = std::stoul(part.substr(br + 1, part.size() - br - 2));
            part = part.substr(0, br);
        }
        toml::table* pt = parent->as_table();
        if (!pt) return false;
        toml::node* child = pt->get(part);
        if (!child) return false;
        if (index) {
            toml::array* a = child->as_array();
            if (!a || *index >= a->size()) return false;
            if (dot == std::string::npos) {
                a->erase(a->begin() + static_cast<std::ptrdiff_t>(*index));
                return true;
            }
            child = a->get(*index);
        } else if (dot == std::string::npos) {
            pt->erase(part);
            return true;
        }
        parent = child;
        rest = rest.substr(dot + 1);
    }
}

// Removes the node a key names ("a.b", "walls[1].mu", "obstacles[0]") from t, and a section
// left empty by it (an empty section is no key); false when there is none.
bool erase_key(toml::table& t, const std::string& key) {
    if (!erase_node(t, key)) return false;
    for (auto dot = key.rfind('.'); dot != std::string::npos;
         dot = dot == 0 ? std::string::npos : key.rfind('.', dot - 1)) {
        const std::string parent = key.substr(0, dot);
        const toml::table* p = t.at_path(parent).as_table();
        if (!p || !p->empty() || !erase_node(t, parent)) break;
    }
    return true;
}

// The errors of a scene: every unknown key first (in the file's order), then the first other error
// of the read, then those found after setting each erroneous key aside (its default taken, so
// the read goes on). A read stops at its first error, and the keys it had not reached yet would
// look unknown; so after an error the scene is read again without the key it named, until a read
// gets through or stops at a key that cannot be set aside (a required key, a default). A section
// whose step stopped that way is not searched for unknown keys (its later keys were not asked
// for), so no allowed key is ever reported unknown.
// (A fresh table is read each time: a copied toml::table loses the source positions.)
using Source = std::function<toml::table(std::map<std::string, std::string>&)>;
SceneErrors survey(const Source& make_root, const std::string& source, const SceneError& first) {
    SceneErrors out;
    if (!first.unknown) out.errors.push_back(first);
    std::vector<std::string> erased;
    for (std::size_t round = 0; round < 1000; ++round) {
        std::map<std::string, std::string> overridden;
        toml::table copy = make_root(overridden);
        for (const std::string& k : erased) erase_key(copy, k);
        Reader r(copy, source, overridden);
        Scene s;
        s.source = source;
        std::set<std::string> stopped;  // top-level sections of the steps that stopped
        bool again = false;
        for (const Step& step : read_steps(copy)) {
            const std::set<std::string> before = r.known_keys();
            try {
                step(r, s);
            } catch (const SceneError& e) {
                const bool have = std::any_of(out.errors.begin(), out.errors.end(),
                                              [&](const SceneError& x) { return x.key == e.key; });
                if (e.unknown)
                    out.unknown.push_back(e);
                else if (!have && !e.key.empty())
                    out.errors.push_back(e);
                if (!e.key.empty() && erase_key(copy, e.key)) {
                    erased.push_back(e.key);
                    again = true;
                    break;
                }
                for (const std::string& k : r.known_keys())
                    if (!before.count(k)) stopped.insert(k.substr(0, k.find_first_of(".[")));
                if (!e.key.empty()) stopped.insert(e.key.substr(0, e.key.find_first_of(".[")));
            }
        }
        if (again) continue;
        for (const SceneError& e : r.unknown_keys(stopped)) out.unknown.push_back(e);
        break;
    }
    std::stable_sort(out.unknown.begin(), out.unknown.end(),
                     [](const SceneError& a, const SceneError& b) { return a.line < b.line; });
    if (out.errors.empty() && out.unknown.empty()) out.errors.push_back(first);
    return out;
}

// One error for the user: every unknown key (one line each), or else the first other error.
SceneError combined(const SceneErrors& e) {
    if (e.unknown.empty()) return e.errors.front();
    if (e.unknown.size() == 1) return e.unknown.front();
    std::string what = std::to_string(e.unknown.size()) + " unknown keys (fix these first):";
    for (const SceneError& u : e.unknown) what += std::string("\n  ") + u.what();
    return SceneError(what, e.unknown.front().key, true, e.unknown.front().line);
}

Scene read_once(toml::table& root, const std::string& source,
                const std::map<std::string, std::string>& overridden) {
    Reader r(root, source, overridden);
    Scene s;
    s.source = source;
    for (const Step& step : read_steps(root)) step(r, s);
    const std::vector<SceneError> unknown = r.unknown_keys();
    if (!unknown.empty()) throw combined(SceneErrors{unknown, {}});
    return s;
}

// The scene of make_root(), or its errors (none when it reads).
SceneErrors errors_of(const Source& make_root, const std::string& source, Scene* scene) {
    std::map<std::string, std::string> overridden;
    toml::table root = make_root(overridden);
    try {
        Scene s = read_once(root, source, overridden);
        if (scene) *scene = std::move(s);
        return {};
    } catch (const SceneError& first) {
        return survey(make_root, source, first);
    }
}

bool bare_word(const std::string& v) {
    if (v.empty()) return false;
    for (char c : v)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
    return std::isalpha(static_cast<unsigned char>(v[0])) && v != "true" && v != "false" && v != "inf" && v != "nan";
}

void apply_override(toml::table& root, const std::string& spec,
                    std::map<std::string, std::string>& overridden) {
    auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0)
        throw SceneError("--set " + spec + ": expected key=value (for example channel.width=0.048)");
    std::string key = spec.substr(0, eq), value = spec.substr(eq + 1);
    for (char c : key)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-'))
            throw SceneError("--set " + spec + ": key '" + key + "' must be a dotted name such as channel.width");
    toml::table parsed;
    try {
        parsed = toml::parse("v = " + value, "--set " + key);
    } catch (const toml::parse_error& e) {
        if (!bare_word(value))
            throw SceneError("--set " + spec + ": value '" + value + "' is not TOML: " +
                             std::string(e.description()));
        parsed = toml::table{{"v", value}};
    }
    // Walk to the parent table, creating sections as needed.
    toml::table* t = &root;
    std::string rest = key;
    for (auto dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
        std::string part = rest.substr(0, dot);
        rest = rest.substr(dot + 1);
        if (part.empty()) throw SceneError("--set " + spec + ": empty part in key '" + key + "'");
        toml::node* child = t->get(part);
        if (!child) {
            t->insert(part, toml::table{});
            child = t->get(part);
        }
        if (!child->is_table())
            throw SceneError("--set " + spec + ": '" + part + "' in '" + key + "' is a value, not a section");
        t = child->as_table();
    }
    if (rest.empty()) throw SceneError("--set " + spec + ": empty key");
    t->insert_or_assign(rest, *parsed.get("v"));
    overridden[key] = "--set " + spec;
}

// The table of a scene file (or text) with the overrides applied, for errors_of.
Source scene_source(std::function<toml::table()> parse, const std::vector<std::string>& overrides) {
    return [parse, overrides](std::map<std::string, std::string>& overridden) {
        toml::table root = parse();
        for (const auto& o : overrides) apply_override(root, o, overridden);
        return root;
    };
}

Scene finish(const Source& source, const std::string& name) {
    Scene s;
    const SceneErrors e = errors_of(source, name, &s);
    if (!e.unknown.empty() || !e.errors.empty()) throw combined(e);
    return s;
}

}  // namespace

Scene parse_scene(std::string_view text, const std::string& source_name,
                  const std::vector<std::string>& overrides) {
    const std::string copy(text);
    auto parse = [copy, source_name] {
        try {
            return toml::parse(copy, source_name);
        } catch (const toml::parse_error& e) {
            throw SceneError(source_name + ":" + std::to_string(e.source().begin.line) + ":" +
                             std::to_string(e.source().begin.column) +
                             ": malformed TOML: " + std::string(e.description()));
        }
    };
    return finish(scene_source(parse, overrides), source_name);
}

namespace {
Source file_source(const std::string& path, const std::vector<std::string>& overrides) {
    auto parse = [path] {
        try {
            return toml::parse_file(path);
        } catch (const toml::parse_error& e) {
            std::string desc(e.description());
            if (e.source().begin.line == 0 ||
                desc.find("File could not be opened") != std::string::npos)
                throw SceneError(path + ": cannot read the scene file (" + desc + ")");
            throw SceneError(path + ":" + std::to_string(e.source().begin.line) + ":" +
                             std::to_string(e.source().begin.column) + ": malformed TOML: " + desc);
        }
    };
    return scene_source(parse, overrides);
}
}  // namespace

SceneErrors scene_errors(const std::string& path, const std::vector<std::string>& overrides) {
    try {
        return errors_of(file_source(path, overrides), path, nullptr);
    } catch (const SceneError& x) {  // malformed TOML, a bad --set
        return {{}, {x}};
    }
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
    return finish(file_source(path, overrides), path);
}

namespace {
toml::table render_table(const Render& r) {
    char bg[8];
    std::snprintf(bg, sizeof bg, "#%02x%02x%02x", r.background[0], r.background[1], r.background[2]);
    toml::table t{{"width", r.width}, {"height", r.height}, {"background", std::string(bg)},
                  {"color", to_string(r.color)}, {"contacts", r.contacts}, {"window", r.window},
                  {"overlay", r.overlay}, {"legend", r.legend}, {"speed_max", r.speed_max},
                  {"force_max", r.force_max}, {"force_unit", to_string(r.force_unit)}};
    if (r.camera_channel)
        t.insert("camera", "channel");
    else
        t.insert("camera", toml::table{{"x0", r.camera_x0}, {"y0", r.camera_y0}, {"x1", r.camera_x1},
                                       {"y1", r.camera_y1}});
    return t;
}
}  // namespace

namespace {
// [geometry] in the summary: the shape's keys and the listed walls, in SI.
toml::array wall_specs_table(const std::vector<WallSpec>& list) {
    toml::array out;
    for (const WallSpec& w : list) {
        toml::array pts;
        for (const auto& p : w.points) pts.push_back(toml::array{p[0], p[1]});
        toml::table t{{"name", w.name}};
        if (w.disk)
            t.insert("disk", toml::table{{"x", w.points[0][0]}, {"y", w.points[0][1]},
                                         {"diameter", 2 * w.radius}});
        else
            t.insert("points", pts);
        if (w.closed) t.insert("closed", true);
        if (w.remove_at >= 0) t.insert("remove_at", w.remove_at);
        if (w.material.has_damping && w.material.from_restitution) {
            t.insert("restitution", w.material.restitution);
            t.insert("restitution_speed", w.material.restitution_speed);
        } else if (w.material.has_damping) {
            t.insert("gamma", w.material.gamma);
        }
        if (w.material.has_mu) t.insert("mu", w.material.mu);
        out.push_back(t);
    }
    return out;
}

toml::table geometry_table(const Geometry& g) {
    toml::table t{{"shape", to_string(g.shape)}};
    if (g.shape == ShapeKind::silo || g.shape == ShapeKind::hopper) {
        t.insert("width", g.width);
        t.insert("height", g.height);
        t.insert("opening", g.opening);
        if (g.gate >= 0) t.insert("gate", g.gate);
        if (g.material.has_mu) t.insert("mu", g.material.mu);
        if (g.material.from_restitution) {
            t.insert("restitution", g.material.restitution);
            t.insert("restitution_speed", g.material.restitution_speed);
        } else if (g.material.has_damping) {
            t.insert("gamma", g.material.gamma);
        }
    }
    if (g.shape == ShapeKind::hopper) {
        t.insert("angle", g.angle);
        t.insert("vertical", g.vertical);
    }
    t.insert("walls", wall_specs_table(g.walls));
    t.insert("obstacles", wall_specs_table(g.obstacles));
    return t;
}
}  // namespace

toml::table to_table(const Scene& s) {
    toml::array times;
    for (double t : s.snapshots.times) times.push_back(t);
    toml::table t{
        {"grains", toml::table{{"diameter", s.grains.diameter}, {"mass", s.grains.mass},
                               {"shape", to_string(s.grains.shape)},
                               {"polydispersity", s.grains.polydispersity}}},
        {"gravity", toml::table{{"g", s.gravity}}},
        {"contact", toml::table{{"normal", to_string(s.contact.normal)}, {"k_n", s.contact.k_n},
                                {"gamma_n", s.contact.gamma_n}, {"gamma_s", s.contact.gamma_s},
                                {"mu", s.contact.mu}, {"tangential", to_string(s.contact.tangential)}}},
        {"wall", toml::table{{"k_n", s.wall.k_n}, {"gamma", s.wall.gamma},
                             {"damping_from_restitution", s.wall.damping_from_restitution},
                             {"restitution", s.wall.restitution},
                             {"restitution_speed", s.wall.restitution_speed}, {"mu", s.wall.mu}}},
        {"channel", toml::table{{"width", s.channel.width}, {"length", s.channel.length},
                                {"opening", s.channel.opening},
                                {"floor_thickness", s.geometry.floor_thickness}}},
        {"inflow", toml::table{{"rate", s.inflow.rate}, {"arrivals", to_string(s.inflow.arrivals)},
                               {"speed", s.inflow.speed}, {"speed_spread", s.inflow.speed_spread},
                               {"band", s.inflow.band}, {"max_attempts", s.inflow.max_attempts}}},
        {"fill", toml::table{{"kind", to_string(s.fill.kind)}, {"count", s.fill.count},
                             {"height", s.fill.height}, {"gap", s.fill.gap}, {"file", s.fill.file}}},
        {"sink", toml::table{{"depth", s.sink.depth}, {"enabled", s.sink.enabled}}},
        {"geometry", geometry_table(s.geometry)},
        {"window", toml::table{{"enabled", s.window.enabled}, {"width", s.window.width}, {"height", s.window.height},
                               {"x_center", s.window.x_center}, {"y_bottom", s.window.y_bottom},
                               {"contact_gap", s.window.contact_gap}}},
        {"neighbours", toml::table{{"skin", s.neighbours.skin}}},
        {"numerics", toml::table{{"precision", to_string(s.numerics.precision)},
                                 {"fma", s.numerics.fma},
                                 {"integrator", to_string(s.numerics.integrator)}}},
        {"checkpoint", toml::table{{"interval", s.checkpoint.interval}}},
        {"clog", toml::table{{"detection", s.clog_detection()}, {"time", s.clog.time},
                             {"restart", to_string(s.clog.restart)}, {"snapshot", s.clog.pictures.snapshot},
                             {"movie", s.clog.pictures.movie}, {"before", s.clog.pictures.before}, {"after", s.clog.pictures.after},
                             {"movie_interval", s.clog.pictures.movie_interval}, {"height", s.clog.pictures.height}}},
        {"onset", toml::table{{"window", s.onset.window}, {"rise_fraction", s.onset.rise_fraction},
                              {"outflow_fraction", s.onset.outflow_fraction},
                              {"contacts_level", s.onset.contacts_level}, {"stop", s.onset.stop},
                              {"snapshot", s.onset.pictures.snapshot},
                              {"movie", s.onset.pictures.movie}, {"before", s.onset.pictures.before}, {"after", s.onset.pictures.after},
                              {"movie_interval", s.onset.pictures.movie_interval}, {"height", s.onset.pictures.height}}},
        {"time", toml::table{{"dt", s.dt}, {"until", s.until}}},
        {"run", toml::table{{"seed", static_cast<std::int64_t>(s.seed)}}},
        {"output", toml::table{{"interval", s.output.interval},
                               {"outflow_window", s.output.outflow_window},
                               {"mean_from", s.output.mean_from}}},
        {"render", render_table(s.render)},
        {"movie", toml::table{{"enabled", s.movie.enabled}, {"interval", s.movie.interval},
                              {"fps", s.movie.fps}, {"crf", s.movie.crf}, {"preset", s.movie.preset}}},
        {"snapshots", toml::table{{"times", times}}},
        {"frames", toml::table{{"enabled", s.frames.enabled}, {"interval", s.frames.interval}}},
        {"dump", toml::table{{"enabled", s.dump.enabled}, {"interval", s.dump.interval}}},
        {"vtk", toml::table{{"enabled", s.vtk.enabled}, {"interval", s.vtk.interval}}},
        {"contacts", toml::table{{"enabled", s.contact_list.enabled}, {"interval", s.contact_list.interval}}},
    };
    if (s.contact.tangential == TangentialLaw::spring)
        t["contact"].as_table()->insert("k_t_ratio", s.contact.k_t_ratio);
    return t;
}

}  // namespace granflow::scene
