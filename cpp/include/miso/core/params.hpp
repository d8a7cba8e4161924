// Named algorithm parameters (NLopt's set_param/get_param vocabulary).
//
// Each algorithm keeps its constants in a plain struct with documented defaults (LBFGSpp
// style) and describes them once in a table of ParamSpec; the table drives
// set_param/get_param, validation, miso::opt, the Python keyword options and methods().
// Numeric parameters are doubles. A choice parameter (e.g. which branch test MISO uses) is a
// named enum class whose enumerators carry the choices' names, as LBFGSpp's Param.h does; the
// table maps each name to its enumerator, so it is set by name or by index (the enumerator's
// position, which is what get_param and the spec's default report) and reports its name.
#pragma once

#include "miso/core/problem.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace miso {

struct ParamSpec {
    std::string name;
    std::string doc;
    double default_value = 0.0;
    double min_value = -inf;  ///< inclusive
    double max_value = inf;   ///< inclusive
    bool integer = false;
    std::vector<std::string> choices;  ///< non-empty for a choice parameter (value = index)
    bool min_open = false;  ///< true: min_value itself is refused (a value must be > min_value)
};

namespace detail {

inline std::string lower_case(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

/// The values set_param accepts for a spec: finite values in [min_value, max_value] ((min_value,
/// max_value] when min_open; integers for an integer or choice parameter). Non-finite values are
/// refused even where a bound is infinite: no constant of an algorithm is meaningful at +-inf, so
/// an infinite bound is open.
inline bool accepts(const ParamSpec& s, double value) {
    return std::isfinite(value) && (s.min_open ? value > s.min_value : value >= s.min_value) &&
           value <= s.max_value && (!s.integer || value == std::floor(value));
}

/// How the refusal of set_param writes the accepted values: exactly the set accepts() tests
/// (an infinite bound is written open, "[0, inf)").
inline std::string range_text(const ParamSpec& s) {
    if (!s.choices.empty()) return "a choice index 0.." + std::to_string(s.choices.size() - 1);
    return (std::isfinite(s.min_value) && !s.min_open ? "[" : "(") + fmt_double(s.min_value) + ", " + fmt_double(s.max_value) +
           (std::isfinite(s.max_value) ? "]" : ")") + (s.integer ? " (integer)" : "");
}

/// Refuses a value outside parameter `s`'s range with std::invalid_argument naming the parameter
/// and the accepted values (range_text).
inline void check_param_value(const ParamSpec& s, double value, const std::string& algorithm) {
    if (!accepts(s, value))
        throw std::invalid_argument("invalid value " + fmt_double(value) + " for parameter '" + s.name + "' of " +
                                    algorithm + ": expected " + range_text(s));
}

/// A ParamSpec bound to a member of a params struct P: a double, or a choice enum read and
/// written as its index.
template <class P>
struct ParamEntry {
    ParamSpec spec;
    std::function<double(const P&)> get;      ///< the value, or the choice's index
    std::function<void(P&, double)> assign;   ///< from a value already checked against spec
};

template <class P>
class ParamTable {
public:
    template <class C>
    ParamTable& add(double C::*member, std::string name, std::string doc, double lo = -inf, double hi = inf,
                    bool integer = false) {
        static_assert(std::is_base_of<C, P>::value, "the parameter must be a member of the params struct");
        double P::*field = member;
        m_entries.push_back({ParamSpec{std::move(name), std::move(doc), 0.0, lo, hi, integer, {}, false},
                             [field](const P& p) { return p.*field; },
                             [field](P& p, double v) { p.*field = v; }});
        return *this;
    }

    /// A choice parameter: an enum class member and its enumerators with their names, in
    /// enumerator order (the index of a choice is its enumerator's value, checked here).
    template <class E, class C>
    ParamTable& add_choice(E C::*member, std::string name, std::string doc,
                           std::vector<std::pair<std::string, E>> choices) {
        static_assert(std::is_enum<E>::value, "a choice parameter is an enum");
        static_assert(std::is_base_of<C, P>::value, "the parameter must be a member of the params struct");
        E P::*field = member;
        std::vector<std::string> names;
        for (std::size_t i = 0; i < choices.size(); ++i) {
            if (static_cast<std::size_t>(choices[i].second) != i)
                throw std::logic_error("choice '" + choices[i].first + "' of parameter '" + name +
                                       "' is not listed at its enumerator's position");
            names.push_back(choices[i].first);
        }
        const double hi = static_cast<double>(names.size()) - 1.0;
        m_entries.push_back({ParamSpec{std::move(name), std::move(doc), 0.0, 0.0, hi, true, std::move(names), false},
                             [field](const P& p) { return static_cast<double>(static_cast<int>(p.*field)); },
                             [field](P& p, double v) { p.*field = static_cast<E>(static_cast<int>(v)); }});
        return *this;
    }

    /// The specs with their defaults read from `defaults`: P{} for most algorithms, the values a
    /// variant is constructed with otherwise (DSO, LSO and BSO share MISO's struct).
    std::vector<ParamSpec> specs(const P& defaults = P{}) const {
        std::vector<ParamSpec> out;
        for (const auto& e : m_entries) {
            out.push_back(e.spec);
            out.back().default_value = e.get(defaults);
        }
        return out;
    }

    const ParamEntry<P>& find(const std::string& name, const std::string& algorithm) const {
        for (const auto& e : m_entries)
            if (e.spec.name == name) return e;
        std::string known;
        for (const auto& e : m_entries) known += (known.empty() ? "" : ", ") + e.spec.name;
        throw std::invalid_argument("unknown parameter '" + name + "' for " + algorithm + "; known parameters: " +
                                    (known.empty() ? "(none)" : known));
    }

    void set(P& p, const std::string& name, double value, const std::string& algorithm) const {
        const auto& e = find(name, algorithm);
        check_param_value(e.spec, value, algorithm);
        e.assign(p, value);
    }

    void set_choice(P& p, const std::string& name, const std::string& choice, const std::string& algorithm) const {
        const auto& e = find(name, algorithm);
        const auto& c = e.spec.choices;
        for (std::size_t i = 0; i < c.size(); ++i)
            if (c[i] == choice) {
                e.assign(p, static_cast<double>(i));
                return;
            }
        std::string known;
        for (const auto& k : c) known += (known.empty() ? "" : ", ") + k;
        throw std::invalid_argument("invalid choice '" + choice + "' for parameter '" + name + "' of " + algorithm +
                                    (c.empty() ? ": it is not a choice parameter" : "; expected one of: " + known));
    }

    double get(const P& p, const std::string& name, const std::string& algorithm) const {
        return find(name, algorithm).get(p);
    }

    /// The name of a choice parameter's current choice.
    std::string get_choice(const P& p, const std::string& name, const std::string& algorithm) const {
        const auto& e = find(name, algorithm);
        if (e.spec.choices.empty())
            throw std::invalid_argument("parameter '" + name + "' of " + algorithm + " is not a choice parameter");
        return e.spec.choices[static_cast<std::size_t>(e.get(p))];
    }

private:
    std::vector<ParamEntry<P>> m_entries;
};

}  // namespace detail
}  // namespace miso
