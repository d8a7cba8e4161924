// The run defaults, written once: RunOptions, EvaluatorOptions, the constraint handlers,
// miso::opt and the Python side (_core.run_defaults()) all take them from here.
#pragma once

#include "miso/core/types.hpp"

namespace miso::defaults {

/// N and T of the paper's protocol (section 4.1).
inline constexpr Index pop_size = 30;
inline constexpr Index max_iter = 500;
/// Static penalty λ·Σ max(0, g_k)^p: λ = 1e15, p = 2 as in the engineering objective files of
/// the GWO/WOA/MFO family of MATLAB codes the paper's comparisons come from.
inline constexpr double penalty = 1e15;
inline constexpr double penalty_power = 2.0;
/// Share of the total budget reserved for the polish when it is on.
inline constexpr double polish_fraction = 0.1;
/// The polish method: "auto" picks by problem (detail::polish_plan).
inline constexpr const char* polish_method = "auto";
// The default constraint handler (the static penalty) is ConstraintHandling{}'s, in
// core/constraint_handler.hpp, next to the handlers' names.

}  // namespace miso::defaults
