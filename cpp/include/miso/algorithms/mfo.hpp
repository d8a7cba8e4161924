// MFO: the Moth-Flame Optimization algorithm.
//
// Mirjalili, S. (2015). Moth-flame optimization algorithm: A novel nature-inspired heuristic
// paradigm. Knowledge-Based Systems 89, 228-249. doi:10.1016/j.knosys.2015.07.006.
// (The MISO paper cites it as "Jangir et al. [24]", which appears to be a mis-citation.)
// Equation numbers (3.12)-(3.14) are those of the MFO paper, as the reference code cites them.
//
// Follows the author's reference MATLAB code (MFO.m, version 1.0), including its one-iteration
// flame lag: at iteration it >= 2 the flames are the best N of (the moths evaluated at iteration
// it-1) and (the previous flames), so the moths just evaluated enter the flames one iteration
// later and those of the last iteration never do (at it = 2 every moth appears twice). Option
// flame_update = "current" merges the current moths instead (the MFO paper's description).
// tau is drawn per moth and dimension; moths beyond the flame count orbit the last flame but
// their distance is still measured to their own flame (as in the reference); no greedy
// selection. Table 3 lists phi1 = phi2 = 2.05 for MFO, a copy of the CPSOGSA row; MFO's own
// constants are b = 1 and a decreasing from -1 to -2. A run of T iterations costs N*T
// evaluations (the initial population is iteration 1's). docs/algorithms/mfo.md.
#pragma once

#include "miso/core/fastmath.hpp"
#include "miso/core/population.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace miso {

struct MFOParams {
    enum class FlameUpdate { reference_lag, current };
    // clang-format off
    double b = 1.0;             ///< logarithmic spiral shape constant of Eq. (3.12)
    FlameUpdate flame_update = FlameUpdate::reference_lag;  ///< "reference_lag", "current"
    // clang-format on

    void check() const {
        if (!std::isfinite(b)) throw std::invalid_argument("b must be finite, got " + detail::fmt_double(b));
    }

    static const detail::ParamTable<MFOParams>& table() {
        static const detail::ParamTable<MFOParams> t = [] {
            detail::ParamTable<MFOParams> p;
            p.add(&MFOParams::b, "b", "logarithmic spiral shape constant (Eq. 3.12)", -100.0, 100.0)
                .add_choice(&MFOParams::flame_update, "flame_update",
                            "flames = best N of the previous flames and the moths of the previous iteration "
                            "(reference code, one-iteration lag) or of the current iteration",
                            {{"reference_lag", FlameUpdate::reference_lag}, {"current", FlameUpdate::current}});
            return p;
        }();
        return t;
    }
};

class MothFlameOptimization final : public FirstSweepAlgorithm<MothFlameOptimization, MFOParams> {
public:
    using FirstSweepAlgorithm::FirstSweepAlgorithm;
    std::string name() const override { return "MFO"; }
    std::string summary() const override {
        return "Moth-Flame Optimization (Mirjalili 2015), faithful to the author's reference code";
    }

    /// The flames (D x N, best first) and their fitness.
    const Mat& flames() const { return m_flames; }
    const std::vector<Fitness>& flame_fitness() const { return m_fflames; }

    /// Number of flames at iteration it of T, Eq. (3.14), with MATLAB's round (half away from zero).
    static Index flame_count(Index N, Index it, Index T) {
        const double n = static_cast<double>(N);
        return static_cast<Index>(
            std::round(n - static_cast<double>(it) * ((n - 1.0) / static_cast<double>(T))));  // Eq. (3.14)
    }

protected:
    void initialize(Context& ctx) override {
        evaluated_random_population(ctx, m_X, m_fit);
        // Iteration 1: the flames are the sorted first moths.
        m_flames.resize(ctx.D, ctx.N);
        m_fflames.assign(m_fit.size(), Fitness{});
        m_order.resize(static_cast<std::size_t>(ctx.N));
        std::iota(m_order.begin(), m_order.end(), Index(0));
        std::stable_sort(m_order.begin(), m_order.end(), [&](Index a, Index b) {
            return m_fit[static_cast<std::size_t>(a)] < m_fit[static_cast<std::size_t>(b)];
        });
        for (Index k = 0; k < ctx.N; ++k) {
            m_flames.col(k) = m_X.col(m_order[static_cast<std::size_t>(k)]);
            m_fflames[static_cast<std::size_t>(k)] = m_fit[static_cast<std::size_t>(m_order[static_cast<std::size_t>(k)])];
        }
        m_prev = m_X;
        m_fprev = m_fit;
    }

    void sweep(Context& ctx) override {
        move(ctx, ctx.t - 1);  // the move of the reference's iteration it = t-1
        ctx.ev.evaluate_batch(m_X, m_fit);
        if (m_p.flame_update == Params::FlameUpdate::reference_lag)
            merge_flames(m_prev, m_fprev);  // the lag: the moths of iteration t-1
        else
            merge_flames(m_X, m_fit);
        m_prev = m_X;
        m_fprev = m_fit;
    }

private:
    void move(Context& ctx, Index it) {
        const Index N = ctx.N;
        const Index nF = flame_count(N, it, ctx.T);
        const double a = -1.0 + static_cast<double>(it) * (-1.0 / static_cast<double>(ctx.T));  // -1 -> -2
        // A local copy keeps the engine's state in registers through the loop (the same stream).
        Rng rng = ctx.rng;
        for (Index i = 0; i < N; ++i) {
            const Index target = i < nF ? i : nF - 1;
            for (Index j = 0; j < ctx.D; ++j) {
                const double dist = std::abs(m_flames(j, i) - m_X(j, i));  // Eq. (3.13), to flame i even if i >= nF
                const double u = rng.uniform();
                const double tau = (a - 1.0) * u + 1.0;  // tau in [a, 1]
                m_X(j, i) = dist * std::exp(m_p.b * tau) * detail::cos_2pi(tau) + m_flames(j, target);  // Eq. (3.12)
            }
        }
        ctx.rng = rng;
    }

    /// Flames <- the best N of [moths; flames] (stable: on ties the moths come first, as the
    /// reference's sort of the concatenation). The flames are sorted already, so a stable sort
    /// of the moths and a stable merge give that order without sorting 2N entries.
    void merge_flames(const Mat& moths, const std::vector<Fitness>& fmoths) {
        const auto N = static_cast<std::size_t>(moths.cols());
        m_order.resize(N);
        std::iota(m_order.begin(), m_order.end(), Index(0));
        std::stable_sort(m_order.begin(), m_order.end(),
                         [&](Index a, Index b) { return fmoths[static_cast<std::size_t>(a)] < fmoths[static_cast<std::size_t>(b)]; });
        m_next.resize(moths.rows(), moths.cols());
        m_fnext.resize(N);
        std::size_t a = 0, b = 0;  // next moth (in sorted order), next flame
        for (std::size_t k = 0; k < N; ++k) {
            const auto ma = a < N ? static_cast<std::size_t>(m_order[a]) : 0;
            // std::merge's rule: the second range (flames) goes first only when strictly better.
            if (a < N && !(m_fflames[b] < fmoths[ma])) {
                m_next.col(static_cast<Index>(k)) = moths.col(static_cast<Index>(ma));
                m_fnext[k] = fmoths[ma];
                ++a;
            } else {
                m_next.col(static_cast<Index>(k)) = m_flames.col(static_cast<Index>(b));
                m_fnext[k] = m_fflames[b];
                ++b;
            }
        }
        m_flames.swap(m_next);
        m_fflames.swap(m_fnext);
    }

    Mat m_flames, m_prev, m_next;
    std::vector<Fitness> m_fflames, m_fprev, m_fnext;
    std::vector<Index> m_order;
};

}  // namespace miso
