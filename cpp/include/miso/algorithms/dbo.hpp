// DBO: the Dung Beetle Optimizer.
//
// Xue, J. & Shen, B. (2023). Dung beetle optimizer: a new meta-heuristic algorithm for global
// optimization. The Journal of Supercomputing 79, 7305-7336. doi:10.1007/s11227-022-04959-6.
// Equation numbers are that paper's (the reference code's comments carry the same numbers).
//
// Follows the author's MATLAB demo code (DBO.m, updated 28 Nov. 2022) (docs/algorithms/dbo.md):
// rolling beetles (Eqs. 1-2, one obstacle draw for all of them per iteration), brood balls
// (Eqs. 3-4), small beetles (Eqs. 5-6), thieves (Eq. 7); personal bests pX with a greedy
// update after all moves and a global best; N + N·T evaluations. The quirks of the code are
// kept: the current best bestXX is taken over a fitness vector that mixes this iteration's
// rollers with the other groups' values of the previous iteration; where Lb* > Ub* (negative
// coordinates of bestXX) the brood clip ends on Ub*; the θ ∈ {90°, 180°} "do not move" guard is
// overwritten in the code, so tan 90° ≈ 1.6e16 throws the roller to a bound (option tan_guard).
// Deliberate difference: the code hard-codes the group ends 12 and 19 (N = 30); here they are
// round(0.4 N) and round(19 N / 30), which gives 6/6/7/11 at N = 30 (see the doc for other N).
#pragma once

#include "miso/core/optimizer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace miso {

namespace detail {

/// The code's Bounds(s, Lb, Ub): the lower bound is applied first, then the upper one, so
/// where Lb > Ub (around a best point with negative coordinates) the result is Ub.
inline double dbo_bound(double v, double lo, double hi) {
    if (v < lo) v = lo;
    if (v > hi) v = hi;
    return v;
}

/// tan θ of Eq. (2) for θ = deg degrees. The code's guard "θ ∈ {0, 90, 180}: do not move" is
/// overwritten by the next line, so tan 90° ≈ 1.6e16 (and tan 180° ≈ −1.2e-16) are used; with
/// the guard honoured the factor is 0 there (x = pX).
inline double dbo_tan(long deg, bool guard) {
    if (guard && (deg == 90 || deg == 180)) return 0.0;
    return std::tan(static_cast<double>(deg) * 3.14159265358979323846 / 180.0);
}

}  // namespace detail

struct DBOParams {
    enum class TanGuard { reference, no_move };
    // clang-format off
    double P_percent = 0.2;     ///< share of rolling beetles (producers)
    double b = 0.3;             ///< deflection coefficient of Eq. (1)
    double k = 0.1;             ///< deflection coefficient of Eq. (1)
    double lambda_probability = 0.1;  ///< probability of α = −1 in Eq. (1)
    double obstacle_probability = 0.1; ///< probability (one draw per iteration) of the dancing move, Eq. (2)
    TanGuard tan_guard = TanGuard::reference;  ///< "reference" (guard overwritten), "no_move" at θ = 90°, 180°
    // clang-format on

    void check() const {}

    static const detail::ParamTable<DBOParams>& table() {
        static const detail::ParamTable<DBOParams> t = [] {
            detail::ParamTable<DBOParams> p;
            p.add(&DBOParams::P_percent, "P_percent", "share of rolling dung beetles in the population", 0.0, 1.0)
                .add(&DBOParams::b, "b", "deflection coefficient b of Eq. (1)", 0.0, 1.0)
                .add(&DBOParams::k, "k", "deflection coefficient k of Eq. (1)", 0.0, 0.2)
                .add(&DBOParams::lambda_probability, "lambda_probability",
                     "probability of the natural coefficient alpha = -1 in Eq. (1)", 0.0, 1.0)
                .add(&DBOParams::obstacle_probability, "obstacle_probability",
                     "probability, drawn once per iteration for all rollers, of the dancing move Eq. (2)", 0.0,
                     1.0)
                .add_choice(&DBOParams::tan_guard, "tan_guard",
                            "theta = 90 or 180 degrees in Eq. (2): the reference code moves anyway (tan 90 deg is "
                            "about 1.6e16), no_move keeps the beetle in place as the code's guard intended",
                            {{"reference", TanGuard::reference}, {"no_move", TanGuard::no_move}});
            return p;
        }();
        return t;
    }
};

class DungBeetleOptimizer final : public Algorithm<DungBeetleOptimizer, DBOParams> {
public:
    using Algorithm::Algorithm;
    std::string name() const override { return "DBO"; }
    std::string summary() const override {
        return "Dung Beetle Optimizer (Xue & Shen 2023), faithful to the author's reference code";
    }

    /// Group ends (exclusive, 0-based) of rollers, brood balls and small beetles for N
    /// individuals; thieves fill the rest. N = 30 gives 6, 12, 19 as hard-coded in the code.
    struct Groups {
        Index rollers_end, brood_end, small_end;
    };
    Groups groups(Index N) const {
        const auto round_half_away = [](double v) { return static_cast<Index>(std::floor(v + 0.5)); };
        const double n = static_cast<double>(N);
        Groups g{};
        g.rollers_end = std::min<Index>(N, round_half_away(n * m_p.P_percent));
        g.brood_end = std::min<Index>(N, std::max(g.rollers_end, round_half_away(n * 12.0 / 30.0)));
        g.small_end = std::min<Index>(N, std::max(g.brood_end, round_half_away(n * 19.0 / 30.0)));
        return g;
    }

protected:
    void initialize(Context& ctx) override {
        evaluated_random_population(ctx, m_X, m_fit);
        m_pX = m_X;
        m_pfit = m_fit;
        m_XX = m_pX;
        Index b = 0;
        for (Index i = 1; i < ctx.N; ++i)
            if (m_fit[static_cast<std::size_t>(i)] < m_fit[static_cast<std::size_t>(b)]) b = i;
        m_bestX = m_X.col(b);
        m_fmin = m_fit[static_cast<std::size_t>(b)];
        m_b1.assign(static_cast<std::size_t>(ctx.D), 0.0);
    }

    void iterate(Context& ctx) override {
        Rng& rng = ctx.rng;
        const Index N = ctx.N, D = ctx.D;
        const Groups grp = groups(N);

        // The worst current position (first index of the maximum, as MATLAB's max).
        Index w = 0;
        for (Index i = 1; i < N; ++i)
            if (m_fit[static_cast<std::size_t>(w)] < m_fit[static_cast<std::size_t>(i)]) w = i;
        const Vec worse = m_X.col(w);
        const double r2 = rng.uniform();  // one obstacle draw for all rollers

        for (Index i = 0; i < grp.rollers_end; ++i) {
            auto x = m_X.col(i);
            if (r2 < 1.0 - m_p.obstacle_probability) {
                (void)rng.uniform();  // the code draws r1 here and never uses it
                const double a = rng.uniform() > m_p.lambda_probability ? 1.0 : -1.0;
                // Eq. (1), with x(t-1) = the previous personal best XX as in the code.
                x = m_pX.col(i) + m_p.b * (m_pX.col(i) - worse).cwiseAbs() + a * m_p.k * m_XX.col(i);
            } else {
                const Index deg = 1 + rng.randint(180);  // randperm(180, 1)
                const double tan_theta =
                    detail::dbo_tan(static_cast<long>(deg), m_p.tan_guard == Params::TanGuard::no_move);
                x = m_pX.col(i) + tan_theta * (m_pX.col(i) - m_XX.col(i)).cwiseAbs();  // Eq. (2)
            }
        }
        if (grp.rollers_end > 0) {
            auto R = m_X.leftCols(grp.rollers_end);
            ctx.ev.evaluate_batch(R, m_fit.data());
        }

        // bestXX over the mixed fitness vector (new rollers, last iteration's others).
        Index bi = 0;
        for (Index i = 1; i < N; ++i)
            if (m_fit[static_cast<std::size_t>(i)] < m_fit[static_cast<std::size_t>(bi)]) bi = i;
        const Vec bestXX = m_X.col(bi);
        const double R = 1.0 - static_cast<double>(ctx.t) / static_cast<double>(ctx.T);
        Vec lo1 = bestXX * (1.0 - R), hi1 = bestXX * (1.0 + R);  // Eq. (3)
        Vec lo2 = m_bestX * (1.0 - R), hi2 = m_bestX * (1.0 + R);  // Eq. (5)
        ctx.ev.clip(lo1);
        ctx.ev.clip(hi1);
        ctx.ev.clip(lo2);
        ctx.ev.clip(hi2);

        for (Index i = grp.rollers_end; i < grp.brood_end; ++i) {
            auto x = m_X.col(i);
            for (Index j = 0; j < D; ++j) {
                const double b1 = rng.uniform();
                m_b1[static_cast<std::size_t>(j)] = b1;
            }
            for (Index j = 0; j < D; ++j) {
                const double b2 = rng.uniform();
                const double v = bestXX[j] + m_b1[static_cast<std::size_t>(j)] * (m_pX(j, i) - lo1[j]) +
                                 b2 * (m_pX(j, i) - hi1[j]);  // Eq. (4)
                x[j] = detail::dbo_bound(v, lo1[j], hi1[j]);
            }
        }
        for (Index i = grp.brood_end; i < grp.small_end; ++i) {
            auto x = m_X.col(i);
            const double c1 = rng.normal();  // one scalar normal per beetle, as in the code
            for (Index j = 0; j < D; ++j) {
                const double c2 = rng.uniform();
                x[j] = m_pX(j, i) + c1 * (m_pX(j, i) - lo2[j]) + c2 * (m_pX(j, i) - hi2[j]);  // Eq. (6)
            }
        }
        for (Index i = grp.small_end; i < N; ++i) {
            auto x = m_X.col(i);
            for (Index j = 0; j < D; ++j) {
                const double g = rng.normal();
                x[j] = m_bestX[j] +
                       g * (std::abs(m_pX(j, i) - bestXX[j]) + std::abs(m_pX(j, i) - m_bestX[j])) / 2.0;  // Eq. (7)
            }
        }
        if (grp.rollers_end < N) {
            auto rest = m_X.rightCols(N - grp.rollers_end);
            ctx.ev.evaluate_batch(rest, m_fit.data() + grp.rollers_end);
        }

        m_XX = m_pX;
        for (Index i = 0; i < N; ++i) {
            const auto ui = static_cast<std::size_t>(i);
            if (m_fit[ui] < m_pfit[ui]) {
                m_pfit[ui] = m_fit[ui];
                m_pX.col(i) = m_X.col(i);
            }
            if (m_pfit[ui] < m_fmin) {
                m_fmin = m_pfit[ui];
                m_bestX = m_pX.col(i);
            }
        }
    }

private:
    Mat m_pX, m_XX;
    std::vector<Fitness> m_pfit;
    Vec m_bestX;
    Fitness m_fmin;
    std::vector<double> m_b1;
};

}  // namespace miso
