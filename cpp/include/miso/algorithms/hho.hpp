// HHO: Harris Hawks Optimization.
//
// Heidari, A. A., Mirjalili, S., Faris, H., Aljarah, I., Mafarja, M. & Chen, H. (2019). Harris
// hawks optimization: Algorithm and applications. Future Generation Computer Systems 97,
// 849-872. doi:10.1016/j.future.2019.02.028.
// Equation numbers (1)-(13) are those of the HHO paper (section 3).
//
// Follows the authors' official reference MATLAB code (HHO.m, demo version 1.0):
// - the rabbit is the best point of the evaluation sweeps only: the rapid-dive candidates Y and
//   Z do not update it until the next sweep;
// - hawks move one at a time, in place: mean(X) is the mean of the partly updated population,
//   and a random hawk may already have moved;
// - in the rapid dives f(X_i) is evaluated again for every comparison, so a diving hawk costs 2
//   (Y accepted) or 4 evaluations and the budget per run is random (about 2.4 N T);
// - the Levy step is Mantegna's with beta = 1.5 and no 0.01 factor (the paper's Eq. (9) has it);
// - no greedy selection outside the rapid dives.
// Deliberate differences: Y and Z are clipped to the box before they are evaluated (the
// reference evaluates them out of bounds), and an accepted Y or Z is the clipped point; option
// reevaluate = "cached" reuses f(X_i) from the sweep instead of paying for it again.
// A run of T iterations does T sweeps (N T evaluations) plus the dives of T moves, as the
// reference: the initial population is iteration 1's sweep. docs/algorithms/hho.md.
#pragma once

#include "miso/core/optimizer.hpp"

#include <cmath>
#include <vector>

namespace miso {

struct HHOParams {
    enum class Reevaluate { reference, cached };
    // clang-format off
    double E1_initial = 2.0;  ///< E1 = E1_initial (1 - t/T), Eq. (3); Table 3: E1 in [0, 2]
    double beta = 1.5;        ///< Levy exponent of Eq. (9)
    double levy_scale = 1.0;  ///< factor of the Levy step: 1 in the reference code, 0.01 in the paper's Eq. (9)
    Reevaluate reevaluate = Reevaluate::reference;  ///< "reference" (pay for f(X_i) in every dive comparison), "cached"
    // clang-format on

    void check() const {
        if (!(E1_initial >= 0.0) || !std::isfinite(E1_initial))
            throw std::invalid_argument("E1_initial must be finite and >= 0, got " + detail::fmt_double(E1_initial));
        if (!(beta > 0.0 && beta <= 2.0))
            throw std::invalid_argument("beta must be in (0, 2], got " + detail::fmt_double(beta));
        if (!(levy_scale >= 0.0) || !std::isfinite(levy_scale))
            throw std::invalid_argument("levy_scale must be finite and >= 0, got " + detail::fmt_double(levy_scale));
    }

    static const detail::ParamTable<HHOParams>& table() {
        static const detail::ParamTable<HHOParams> t = [] {
            detail::ParamTable<HHOParams> p;
            p.add(&HHOParams::E1_initial, "E1_initial", "initial escaping-energy factor, E1 = E1_initial (1 - t/T)",
                  0.0, 1e6)
                .add(&HHOParams::beta, "beta", "Levy flight exponent (Eq. 9)", 0.01, 2.0)
                .add(&HHOParams::levy_scale, "levy_scale",
                     "scale of the Levy step: 1 as in the reference code, 0.01 as in the paper", 0.0, 1e6)
                .add_choice(&HHOParams::reevaluate, "reevaluate",
                            "f(X_i) in the rapid-dive comparisons: evaluated again each time (reference code, "
                            "costs evaluations) or taken from the last sweep",
                            {{"reference", Reevaluate::reference}, {"cached", Reevaluate::cached}});
            return p;
        }();
        return t;
    }
};

class HarrisHawksOptimization final : public Algorithm<HarrisHawksOptimization, HHOParams> {
public:
    using Algorithm::Algorithm;
    std::string name() const override { return "HHO"; }
    std::string summary() const override {
        return "Harris Hawks Optimization (Heidari et al. 2019), faithful to the authors' reference code";
    }
    // T iterations cost N*T sweep evaluations plus the dives; the initial population is
    // iteration 1's sweep. The dives cost about 1.4 N per iteration with re-evaluation (measured
    // on sphere and Rastrigin, docs/algorithms/hho.md), about 0.7 N when f(X_i) is cached.
    Index initial_evals(Index) const override { return 0; }
    Index evals_per_iteration(Index n) const override {
        return m_p.reevaluate == Params::Reevaluate::reference ? (12 * n + 4) / 5 : (17 * n + 5) / 10;
    }

protected:
    void initialize(Context& ctx) override {
        m_rabbit = Vec::Zero(ctx.D);
        m_frabbit = Fitness{};
        m_sigma = Rng::mantegna_sigma(m_p.beta);
        m_Y.resize(ctx.D);
        m_Yeval.resize(ctx.D);
        m_Z.resize(ctx.D);
        m_mean.resize(ctx.D);
        evaluated_random_population(ctx, m_X, m_fit);
        update_rabbit();
    }

    void iterate(Context& ctx) override {
        if (ctx.t >= 2) {
            move(ctx, ctx.t - 2, nullptr);  // the reference's loop counter t = 0, 1, ..., T-2
            ctx.ev.evaluate_batch(m_X, m_fit);
            update_rabbit();
        }
        if (ctx.final_iteration()) {
            // The reference's last move is never swept, but its rapid dives are evaluated (and
            // counted): make them, then keep only positions that were evaluated.
            m_before = m_X;
            m_evaluated.assign(static_cast<std::size_t>(ctx.N), 0);
            move(ctx, ctx.T - 1, &m_evaluated);
            for (Index i = 0; i < ctx.N; ++i)
                if (!m_evaluated[static_cast<std::size_t>(i)]) m_X.col(i) = m_before.col(i);
        }
    }

private:
    void update_rabbit() {
        for (Index i = 0; i < m_X.cols(); ++i)
            if (m_fit[static_cast<std::size_t>(i)] < m_frabbit) {
                m_frabbit = m_fit[static_cast<std::size_t>(i)];
                m_rabbit = m_X.col(i);
            }
    }

    const Vec& population_mean() {
        m_mean = m_X.rowwise().mean();
        return m_mean;
    }

    /// f(X_i) for a dive comparison: evaluated again (reference) or from the last sweep.
    Fitness current_fitness(Context& ctx, Index i) {
        if (m_p.reevaluate == Params::Reevaluate::cached) return m_fit[static_cast<std::size_t>(i)];
        m_Xi = m_X.col(i);
        return ctx.ev.evaluate(m_Xi);
    }

    /// Y of Eqs. (7)/(12) has been written to m_Y; tries Y, then Z of Eqs. (8)/(13) (Eq. 10/11).
    void rapid_dive(Context& ctx, Index i, std::vector<char>* evaluated) {
        Rng& rng = ctx.rng;
        m_Yeval = m_Y;
        const Fitness fy = ctx.ev.evaluate(m_Yeval);  // clipped in place before evaluation
        const Fitness fx = current_fitness(ctx, i);
        if (fy < fx) {
            m_X.col(i) = m_Yeval;
            m_fit[static_cast<std::size_t>(i)] = fy;
            if (evaluated) (*evaluated)[static_cast<std::size_t>(i)] = 1;
            return;
        }
        for (Index j = 0; j < ctx.D; ++j) {
            const double s = rng.uniform();
            const double lf = m_p.levy_scale * rng.mantegna(m_p.beta, m_sigma);  // Eq. (9)
            m_Z[j] = m_Y[j] + s * lf;                                            // Eq. (8)/(13)
        }
        const Fitness fz = ctx.ev.evaluate(m_Z);
        const Fitness fx2 = current_fitness(ctx, i);
        if (fz < fx2) {
            m_X.col(i) = m_Z;
            m_fit[static_cast<std::size_t>(i)] = fz;
        }
        if (evaluated) (*evaluated)[static_cast<std::size_t>(i)] = 1;  // X_i is Z or its old, evaluated self
    }

    void move(Context& ctx, Index it, std::vector<char>* evaluated) {
        Rng& rng = ctx.rng;
        const Index N = ctx.N, D = ctx.D;
        const Vec& lb = ctx.lb;
        const Vec& ub = ctx.ub;
        const double E1 = m_p.E1_initial * (1.0 - static_cast<double>(it) / static_cast<double>(ctx.T));  // Eq. (3)
        for (Index i = 0; i < N; ++i) {
            const double E0 = 2.0 * rng.uniform() - 1.0;
            const double E = E1 * E0;  // Eq. (3)
            if (std::abs(E) >= 1.0) {
                // Exploration, Eq. (1).
                const double q = rng.uniform();
                const Index k = rng.randint(N);
                if (q < 0.5) {
                    const double r1 = rng.uniform();
                    const double r2 = rng.uniform();
                    m_Y = m_X.col(k);  // copy: k may be i
                    for (Index j = 0; j < D; ++j) m_X(j, i) = m_Y[j] - r1 * std::abs(m_Y[j] - 2.0 * r2 * m_X(j, i));
                } else {
                    const double r3 = rng.uniform();
                    const double r4 = rng.uniform();
                    const Vec& xm = population_mean();  // Eq. (2), the partly updated population
                    for (Index j = 0; j < D; ++j)
                        m_X(j, i) = (m_rabbit[j] - xm[j]) - r3 * ((ub[j] - lb[j]) * r4 + lb[j]);
                }
                continue;
            }
            const double r = rng.uniform();
            const bool hard = std::abs(E) < 0.5;
            if (r >= 0.5 && hard) {
                // Hard besiege, Eq. (6).
                for (Index j = 0; j < D; ++j) m_X(j, i) = m_rabbit[j] - E * std::abs(m_rabbit[j] - m_X(j, i));
            } else if (r >= 0.5) {
                // Soft besiege, Eqs. (4)-(5).
                const double J = 2.0 * (1.0 - rng.uniform());
                for (Index j = 0; j < D; ++j)
                    m_X(j, i) = (m_rabbit[j] - m_X(j, i)) - E * std::abs(J * m_rabbit[j] - m_X(j, i));
            } else if (!hard) {
                // Soft besiege with progressive rapid dives, Eqs. (7), (8), (10).
                const double J = 2.0 * (1.0 - rng.uniform());
                for (Index j = 0; j < D; ++j) m_Y[j] = m_rabbit[j] - E * std::abs(J * m_rabbit[j] - m_X(j, i));
                rapid_dive(ctx, i, evaluated);
            } else {
                // Hard besiege with progressive rapid dives, Eqs. (11)-(13).
                const double J = 2.0 * (1.0 - rng.uniform());
                const Vec& xm = population_mean();
                for (Index j = 0; j < D; ++j) m_Y[j] = m_rabbit[j] - E * std::abs(J * m_rabbit[j] - xm[j]);
                rapid_dive(ctx, i, evaluated);
            }
        }
    }

    Vec m_rabbit;
    Fitness m_frabbit;
    double m_sigma = 0.0;
    Vec m_Y, m_Yeval, m_Z, m_Xi, m_mean;
    Mat m_before;
    std::vector<char> m_evaluated;
};

}  // namespace miso
