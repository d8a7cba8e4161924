// The machinery L-SHADE and jSO share: success-history memories, the external archive,
// current-to-pbest(-w)/1/bin with the archive, the midpoint bound repair, and linear population
// size reduction (LPSR) with its budget planning.
//
// Equation numbers (1)-(10) are those of Tanabe & Fukunaga, "Improving the search performance of
// SHADE using linear population size reduction", IEEE CEC 2014 (docs/algorithms/lshade.md maps
// them); jSO's own rules are labelled (J1)-(J7) in docs/algorithms/jso.md.
#pragma once

#include "miso/core/optimizer.hpp"
#include "miso/core/rng.hpp"
#include "miso/core/types.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace miso::detail::shade {

/// The terminal value ⊥ of M_CR (the reference codes store it as -1): CR_i = 0 from then on.
inline constexpr double terminal_cr = -1.0;

/// Cauchy(mu, gamma) by inversion, as the reference codes' cauchy_g.
inline double cauchy(Rng& rng, double mu, double gamma) {
    constexpr double pi = 3.14159265358979323846;
    const double u = rng.uniform();
    return mu + gamma * std::tan(pi * (u - 0.5));
}

/// N_{G+1} = round(((N_min - N_init) / MAX_NFE) * NFE + N_init), Eq. (10) (round half away from zero,
/// as C's round in the reference codes).
inline Index planned_size(Index n_init, Index n_min, Index nfes, Index max_nfes) {
    const double slope = static_cast<double>(n_min - n_init) / static_cast<double>(max_nfes);
    return static_cast<Index>(std::round(slope * static_cast<double>(nfes) + static_cast<double>(n_init)));
}

/// The population size after a generation that ended at nfes: the reference shrinks to the plan of
/// Eq. (10), never below n_min, and never grows.
inline Index next_size(Index n, Index n_init, Index n_min, Index nfes, Index max_nfes) {
    const Index plan = planned_size(n_init, n_min, nfes, max_nfes);
    return n > plan ? std::max(plan, n_min) : n;
}

/// Number of generations the reference loop runs for a budget: the initial population, then
/// generations of the current size (the last one cut by the budget) until nfes >= budget.
inline Index generation_count(Index n_init, Index n_min, Index budget) {
    Index nfes = std::min(n_init, budget);
    Index n = n_init;
    Index g = 0;
    while (nfes < budget) {
        nfes += std::min(n, budget - nfes);
        ++g;
        n = next_size(n, n_init, n_min, nfes, budget);
    }
    return g;
}

/// The nominal budget of a run of T generations (the max_iter protocol): the smallest budget whose
/// reference schedule runs at least T generations, so that the population reaches n_min as the
/// T-th generation ends.
inline Index budget_for_generations(Index n_init, Index n_min, Index T) {
    Index lo = n_init;                 // 0 generations
    Index hi = n_init + T * n_init;    // every generation at most n_init evaluations: >= T generations
    while (hi - lo > 1) {
        const Index mid = lo + (hi - lo) / 2;
        if (generation_count(n_init, n_min, mid) >= T) hi = mid;
        else lo = mid;
    }
    return hi;
}

/// The sizes of a run of the L-SHADE family, planned once: check_sizes and initialize use the
/// same plan, so what is refused before the run is what the run would allocate.
struct Plan {
    Index n_init = 0;            ///< N_init
    Index max_nfes = 0;          ///< MAX_NFE of Eq. (10): the strict budget, or the nominal one of T generations
    Index archive_capacity = 0;  ///< |A| at the start
};

/// The plan through the sizing rule (detail::sized): the population and its trials (2 D per
/// member) are checked against the memory limit, naming `n_init_option`; the archive's capacity
/// round(r_arc N_init) is capped at max_nfes (at least 2: an archive of capacity <= 1 stays empty).
/// A run replaces fewer parents than that: at most its evaluations after the first N_init, which
/// are at most max_nfes - N_init under a budget and B_T - 1 under max_iter (whose T-th generation
/// may pass B_T by up to N_init - 1). The archive never fills up to the cap, so it changes no run.
inline Plan plan(const std::string& method, const std::string& n_init_option, Index n_init, Index n_min,
                 double r_arc, Index D, Index budget, Index T) {
    Plan p;
    p.n_init = detail::sized(method + "'s initial population (" + n_init_option + ")", n_init_option, n_init, 0,
                             2.0 * static_cast<double>(D) + 2.0);
    p.max_nfes = budget > 0 ? budget : budget_for_generations(p.n_init, n_min, T);
    const auto capacity = std::max<Index>(0, static_cast<Index>(std::round(static_cast<double>(p.n_init) * r_arc)));
    p.archive_capacity = capacity <= 1 ? capacity
                                       : detail::sized(method + "'s archive (r_arc * N_init)", "r_arc", capacity,
                                                       std::max<Index>(2, p.max_nfes),
                                                       static_cast<double>(D));
    return p;
}

/// What a successful trial improved on its parent: |Δf|, or |Δv| when the two differ in
/// constraint violation (Deb's rules), the weight of Eq. (9).
inline double improvement(const Fitness& parent, const Fitness& child) {
    if (parent.v != child.v) return std::abs(parent.v - child.v);
    return std::abs(parent.f - child.f);
}

/// The success-history memories M_CR, M_F (H entries) and this generation's successes S_CR,
/// S_F with their improvements Δf.
struct Memory {
    std::vector<double> MF, MCR;
    std::size_t pos = 0;  ///< k, the entry the next update writes
    std::vector<double> SF, SCR, df;

    void reset(Index H, double mf, double mcr) {
        MF.assign(static_cast<std::size_t>(H), mf);
        MCR.assign(static_cast<std::size_t>(H), mcr);
        pos = 0;
        clear_successes();
    }
    void clear_successes() {
        SF.clear();
        SCR.clear();
        df.clear();
    }
    void record(double F, double CR, double d) {
        SF.push_back(F);
        SCR.push_back(CR);
        df.push_back(d);
    }

    /// Weighted Lehmer means of S_F and S_CR, Eqs. (8)-(9): mean_WL(S) = Σ w_k S_k² / Σ w_k S_k,
    /// w_k = Δf_k / Σ Δf. The CR mean is the terminal value when Σ w_k S_CR,k = 0 (every
    /// successful CR was 0). Infinite improvements (a parent at +inf) share the weight equally.
    void lehmer_means(double& mean_f, double& mean_cr) const {
        double sum = 0.0;
        std::size_t n_inf = 0;
        for (double d : df) {
            sum += d;
            if (std::isinf(d)) ++n_inf;
        }
        double num_f = 0.0, den_f = 0.0, num_cr = 0.0, den_cr = 0.0;
        for (std::size_t k = 0; k < df.size(); ++k) {
            const double w = n_inf > 0 ? (std::isinf(df[k]) ? 1.0 / static_cast<double>(n_inf) : 0.0)
                                       : (sum > 0.0 ? df[k] / sum : 1.0 / static_cast<double>(df.size()));
            num_f += w * SF[k] * SF[k];
            den_f += w * SF[k];
            num_cr += w * SCR[k] * SCR[k];
            den_cr += w * SCR[k];
        }
        mean_f = num_f / den_f;  // F > 0 always, so den_f > 0
        mean_cr = den_cr == 0.0 ? terminal_cr : num_cr / den_cr;
    }

    /// The update of entry k after a generation with successes, Eqs. (6)-(7); average_with_old
    /// gives jSO's M_k = (mean_WL + M_k) / 2 (J5). k then advances cyclically over all H entries.
    /// Returns false (and changes nothing) when there was no success.
    bool update(bool average_with_old) {
        if (SF.empty()) return false;
        double mf = 0.0, mcr = 0.0;
        lehmer_means(mf, mcr);
        if (average_with_old) {
            mf = 0.5 * (mf + MF[pos]);
            mcr = 0.5 * (mcr + MCR[pos]);
        }
        MF[pos] = mf;
        MCR[pos] = mcr;
        pos = (pos + 1) % MF.size();
        clear_successes();
        return true;
    }
};

/// The external archive A of parents replaced by better trials (capacity |A| = round(r_arc N)).
struct Archive {
    Mat A;            ///< D x capacity storage; the first `count` columns are in use
    Index count = 0;
    Index capacity = 0;

    void reset(Index D, Index cap) {
        A.resize(D, std::max<Index>(cap, 0));
        count = 0;
        capacity = std::max<Index>(cap, 0);
    }
    /// Inserts a defeated parent; a full archive overwrites a random member. As in the reference
    /// codes, an archive of capacity <= 1 stays empty.
    void insert(const Eigen::Ref<const Vec>& x, Rng& rng) {
        if (capacity <= 1) return;
        if (count < capacity) {
            A.col(count++) = x;
        } else {
            A.col(rng.randint(capacity)) = x;
        }
    }
    /// New capacity after a population reduction; surplus members are dropped from the end, as
    /// the reference codes do (the papers say "randomly deleted").
    void shrink(Index cap) {
        capacity = std::max<Index>(std::min(cap, capacity), 0);
        if (count > capacity) count = capacity;
    }
};

/// Indices 0..N-1 sorted by fitness, best first (stable: ties keep index order).
inline void sort_indices(const std::vector<Fitness>& fit, std::vector<Index>& idx) {
    idx.resize(fit.size());
    std::iota(idx.begin(), idx.end(), Index(0));
    std::stable_sort(idx.begin(), idx.end(), [&](Index a, Index b) {
        return fit[static_cast<std::size_t>(a)] < fit[static_cast<std::size_t>(b)];
    });
}

/// current-to-pbest/1 with the archive and binomial crossover, Eqs. (1)-(2); with Fw != F it is
/// jSO's current-to-pBest-w/1 (J1): v = x_i + Fw (x_pbest - x_i) + F (x_r1 - x~_r2), x~_r2 from
/// P ∪ A. r1 ≠ i from P, r2 ≠ i, r1 from P ∪ A; one coordinate j_rand always from v. Then the
/// midpoint repair of JADE: a coordinate below lb (above ub) becomes (lb + x_i)/2 ((ub + x_i)/2);
/// with random_repair it is redrawn uniformly in [lb, ub] instead (option bound_repair = "random").
/// The random draws are in the reference codes' order: r1, r2, j_rand, one uniform per coordinate.
inline void current_to_pbest_bin(Rng& rng, const Mat& X, const Archive& arc, Index i, Index pbest, double Fw,
                                 double F, double CR, Eigen::Ref<Vec> u, const Vec& lb, const Vec& ub,
                                 bool random_repair = false) {
    const Index N = X.cols();
    const Index D = X.rows();
    Index r1 = 0;
    do {
        r1 = rng.randint(N);
    } while (r1 == i);
    Index r2 = 0;
    do {
        r2 = rng.randint(N + arc.count);
    } while (r2 == i || r2 == r1);
    const Index jrand = rng.randint(D);
    const bool from_archive = r2 >= N;
    for (Index j = 0; j < D; ++j) {
        const double c = rng.uniform();
        const double xr2 = from_archive ? arc.A(j, r2 - N) : X(j, r2);
        if (c < CR || j == jrand)
            u[j] = X(j, i) + Fw * (X(j, pbest) - X(j, i)) + F * (X(j, r1) - xr2);  // Eqs. (1)-(2)
        else
            u[j] = X(j, i);
    }
    for (Index j = 0; j < D; ++j) {
        const bool below = u[j] < lb[j];
        if (!below && !(u[j] > ub[j])) continue;
        if (random_repair) u[j] = lb[j] + rng.uniform() * (ub[j] - lb[j]);
        else u[j] = below ? 0.5 * (lb[j] + X(j, i)) : 0.5 * (ub[j] + X(j, i));
    }
}

/// Removes the `count` worst individuals one at a time (the first worst on ties), keeping the
/// order of the others, as the reference codes' reducePopulationWithSort.
inline void remove_worst(Mat& X, std::vector<Fitness>& fit, Index count) {
    for (Index k = 0; k < count; ++k) {
        const Index n = X.cols();
        Index worst = 0;
        for (Index j = 1; j < n; ++j)
            if (fit[static_cast<std::size_t>(j)] > fit[static_cast<std::size_t>(worst)]) worst = j;
        for (Index j = worst; j + 1 < n; ++j) X.col(j) = X.col(j + 1);
        X.conservativeResize(Eigen::NoChange, n - 1);
        fit.erase(fit.begin() + worst);
    }
}

/// The initial population: n_init uniform points in the box, the user's initial individuals first.
inline void initial_population(Rng& rng, const Vec& lb, const Vec& ub, const Mat& init, Index n_init, Mat& X) {
    X.resize(lb.size(), n_init);
    for (Index i = 0; i < n_init; ++i) rng.uniform_in_box(X.col(i), lb, ub);
    const Index k = std::min<Index>(init.cols(), n_init);
    if (k > 0) X.leftCols(k) = init.leftCols(k);
}

}  // namespace miso::detail::shade
