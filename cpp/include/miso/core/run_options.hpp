// The run options' descriptions and their one check.
//
// A run option (pop_size, max_iter, penalty, polish_fraction, ...) is described once, in the
// table next to RunOptions (detail::run_option_table in core/optimizer.hpp), by a RunOptionSpec:
// the shape of an algorithm parameter's ParamSpec (name, doc, default, range) plus its kind and
// which bounds are open. check_run_option is the only check of an option's value: the run loop
// (check_run_options), miso::opt's setters, the Python conversion and, through
// _core.run_options(), minimize, Optimizer, the experiment grid and the CLI all use it.
#pragma once

#include "miso/core/params.hpp"
#include "miso/core/problem.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace miso {

/// The C++ type of a run option: a count (Index), a real number, a flag, a text or the seed.
enum class RunOptionKind { count, real, flag, text, seed };

inline const char* run_option_kind_name(RunOptionKind k) {
    switch (k) {
        case RunOptionKind::count: return "count";
        case RunOptionKind::real: return "real";
        case RunOptionKind::flag: return "flag";
        case RunOptionKind::text: return "text";
        case RunOptionKind::seed: return "seed";
    }
    return "";
}

/// A run option. Unlike an algorithm parameter, a bound of a real option may be open or closed
/// and infinite: [0, inf] accepts inf (max_time), [0, inf) does not (penalty), (0, 1) neither end.
struct RunOptionSpec : ParamSpec {
    RunOptionKind kind = RunOptionKind::real;
    bool min_open = false;
    bool max_open = false;
    /// A value outside the range that means "not set" (feasibility_tol's -1: the problem's own
    /// tolerance); NaN when there is none.
    double unset = std::numeric_limits<double>::quiet_NaN();
    /// What `unset` means, for the range text.
    std::string unset_doc;
    /// The default of a text option (default_value is that of a number).
    std::string default_text;
};

namespace detail {

/// The values check_run_option accepts for `s`, as its refusal writes them.
inline std::string run_option_range_text(const RunOptionSpec& s) {
    switch (s.kind) {
        case RunOptionKind::flag: return "True or False";
        case RunOptionKind::text: return "a string";
        case RunOptionKind::seed: return "an integer in [0, 2**64)";
        case RunOptionKind::count:
            return "an integer in [" + fmt_double(s.min_value) + ", " + fmt_double(s.max_value) + "]";
        case RunOptionKind::real: break;
    }
    std::string text = std::string("a real number in ") + (s.min_open ? "(" : "[") + fmt_double(s.min_value) + ", " +
                       fmt_double(s.max_value) + (s.max_open ? ")" : "]");
    if (!std::isnan(s.unset)) text += ", or " + fmt_double(s.unset) + " (" + s.unset_doc + ")";
    return text;
}

/// The one test of a numeric run option's value (count, real or flag, given as a double).
inline bool run_option_accepts(const RunOptionSpec& s, double v) {
    if (std::isnan(v)) return false;
    switch (s.kind) {
        case RunOptionKind::flag: return v == 0.0 || v == 1.0;
        case RunOptionKind::count:
            return v == std::floor(v) && v >= s.min_value && v <= s.max_value;
        case RunOptionKind::real:
            if (v == s.unset) return true;
            return (s.min_open ? v > s.min_value : v >= s.min_value) && (s.max_open ? v < s.max_value : v <= s.max_value);
        case RunOptionKind::text:
        case RunOptionKind::seed: return true;
    }
    return false;
}

/// The refusal of a value outside a run option's range: std::invalid_argument "<name> must be
/// <range>, got <value>"; `given` is how the caller writes the value (default fmt_double).
[[noreturn]] inline void refuse_run_option(const RunOptionSpec& s, const std::string& given) {
    throw std::invalid_argument(s.name + " must be " + run_option_range_text(s) + ", got " + given);
}

inline void check_run_option(const RunOptionSpec& s, double v) {
    if (!run_option_accepts(s, v)) refuse_run_option(s, fmt_double(v));
}

}  // namespace detail
}  // namespace miso
