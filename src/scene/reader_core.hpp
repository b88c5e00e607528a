// The reader's core, shared by the section readers (private to src/scene): the Reader, which
// declares every key as it reads it (so unknown keys are found and named with their nearest
// allowed names), its errors (one SceneError naming place, key, value and what is allowed) and
// the checks on numbers.
#pragma once
#include <toml++/toml.h>

#include <functional>
#include <initializer_list>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "scene/reader.hpp"
#include "scene/scene.hpp"
#include "scene/units.hpp"

namespace granflow::scene::detail {

// A number as messages write it (scene::format_number).
std::string fmt(double v);

// A number node as a double. An integer too large for a double's 53-bit mantissa is rounded
// (toml++'s value<double>() declines it, which must not become an uncaught bad_optional_access).
double as_double(const toml::node& n);

// A check on a number: ok(v) and the text saying what is allowed.
struct Check {
    std::function<bool(double)> ok;
    std::string allowed;
};
Check positive();
Check nonnegative();
Check within(double lo, double hi, bool hi_open);

class Reader {
  public:
    Reader(toml::table& root, std::string source, std::map<std::string, std::string> overridden)
        : root_(root), source_(std::move(source)), overridden_(std::move(overridden)) {}

    ReducedUnits units;  // set once d, m and g are read

    const std::string& source() const { return source_; }

    // The value as it reads in TOML, on one line and at most 80 characters (a table or array can
    // be long and span lines; the error stays one line).
    static std::string one_line(const toml::node& n);

    std::string place(const std::string& key, const toml::node* n) const;

    // `unknown`: the error is an unknown key or section (SceneError::unknown).
    [[noreturn]] void fail(const std::string& key, const toml::node* n, const std::string& what,
                           bool unknown = false) const;

    // The same error for a key that may have been defaulted: its place and value as written (or
    // its --set), or "FILE (default...)" and the value the default took.
    [[noreturn]] void fail_value(const Scene& s, const std::string& key, double v,
                                 const std::string& what) const;

    // Another key an error names: "key = v m (FILE:LINE:COLUMN)", "(--set ...)" or "(default: ..)".
    std::string named(const Scene& s, const std::string& key, double v) const;

    const toml::node* find(const std::string& key);

    void record(Scene& s, const std::string& key, const toml::node* n) const;

    // A dimensional number: plain SI, or { reduced = X }.
    double number(Scene& s, const std::string& key, const Dim& dim, const Check& check,
                  std::optional<double> fallback, const std::string& what_default = {});

    long long integer(Scene& s, const std::string& key, long long lo, long long hi,
                      long long fallback);

    template <class E>
    E choice(Scene& s, const std::string& key,
             std::initializer_list<std::pair<const char*, E>> options, E fallback) {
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

    std::string text(Scene& s, const std::string& key, const std::string& fallback);

    bool boolean(Scene& s, const std::string& key, bool fallback);

    // A list of numbers in SI (each may also be { reduced = X }), each passing check.
    std::vector<double> numbers(Scene& s, const std::string& key, const Dim& dim,
                                const Check& check);

    bool present(const std::string& key);

    // Every key in the file must have been asked for: each one that was not, as an error, in
    // the file's order; keys under a top-level section in `skip` are not looked at.
    std::vector<SceneError> unknown_keys(const std::set<std::string>& skip = {}) const;
    const std::set<std::string>& known_keys() const { return known_; }

  private:
    // A key or section is known when it was asked for, or a key asked for lies inside it.
    bool known(const std::string& key) const;

    // Required key `key` is missing: if the file has, where it belongs, an unknown key or section
    // near its name (a misspelling), that is the error, named as an unknown key.
    void fail_misspelt(const std::string& key) const;

    void walk(const toml::table& t, const std::string& prefix, const std::set<std::string>& skip,
              std::vector<SceneError>& out) const;

    toml::table& root_;
    std::string source_;
    std::map<std::string, std::string> overridden_;
    std::set<std::string> known_;
};

}  // namespace granflow::scene::detail
