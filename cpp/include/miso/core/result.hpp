// What a run returns.
#pragma once

#include "miso/core/status.hpp"
#include "miso/core/types.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace miso {

/// Per-iteration record. Entry 0 is the state after initialisation, entry t after iteration t,
/// so every vector has nit + 1 entries (the diagnostic ones only when requested).
struct History {
    std::vector<Index> nfev;   ///< evaluations used so far
    std::vector<double> best;  ///< best-so-far objective (raw f of the best point)
    // Diagnostics (RunOptions::record_diagnostics):
    std::vector<double> mean_fitness;  ///< mean of the population's fitness (Fig. 4, third column)
    std::vector<double> diversity;     ///< Div(t), Eq. (29)
    std::vector<double> inertia;       ///< moment-of-inertia diversity I_C(t), Eqs. (30)-(31)
    /// Exploration % and exploitation % per iteration, Eqs. (27)-(28) (Div_max over the run).
    std::vector<double> exploration;
    std::vector<double> exploitation;
    /// Population positions, D x N per entry (RunOptions::record_positions).
    std::vector<Mat> positions;
    std::vector<std::vector<double>> population_fitness;  ///< with positions
};

struct Result {
    std::string algorithm;
    Vec x;                     ///< best point (in the user's coordinates)
    double f = inf;            ///< its objective value (raw, in the user's sign)
    double violation = 0.0;    ///< its total constraint violation Σ max(0, g_k)
    bool feasible = true;      ///< violation <= feasibility_tol
    Index nfev = 0;            ///< evaluations, polish included
    Index nit = 0;             ///< iterations of the population phase
    Index polish_nfev = 0;     ///< evaluations spent by the local polish
    std::string polish_method; ///< the NLopt method the polish ran (empty: no polish)
    Status status = Status::success;
    std::string message;
    std::uint64_t seed = 0;
    double elapsed = 0.0;      ///< wall-clock seconds
    /// CPU seconds of the threads the algorithm started itself (NLopt's methods run NLopt on one),
    /// which the calling thread's own CPU time does not include; 0 for the others.
    double worker_cpu_time = 0.0;
    History history;
};

}  // namespace miso
