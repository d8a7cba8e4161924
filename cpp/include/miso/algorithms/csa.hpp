// CSA: the Chameleon Swarm Algorithm (not Cuckoo Search).
//
// Braik, M. S. (2021). Chameleon Swarm Algorithm: A bio-inspired optimizer for solving
// engineering design problems. Expert Systems with Applications 174, 114685.
// doi:10.1016/j.eswa.2021.114685. Reference [44] of the MISO paper.
//
// Follows the author's MATLAB reference code (Chameleon.m, version 1.0), not the paper's prose,
// where they differ (docs/algorithms/csa.md): personal bests P and a global best g; per
// chameleon one scalar U per term; the eye-rotation step is commented out in the code and is
// therefore absent here; positions are clipped, evaluated, P updated greedily, then g; one
// extra evaluation of g after the last iteration (N + N·T + 1 evaluations). Table 3 of the MISO
// paper lists AO's parameters in the CSA row (a copy error); the defaults are the code's.
//
// Deliberate difference (option first_iteration): the velocity move divides by
// 2a = 2·2590·(1 − 1/t), which is 0 at t = 1. In the code every coordinate becomes +inf there
// and the bound handling puts the whole swarm at the upper corner of the box. By default this
// outcome is reproduced without an infinity: where (v² − v0²) > 0 the coordinate goes to the
// upper bound, where < 0 to the lower bound, where = 0 it stays (the code's 0/0 = NaN there:
// a chameleon with zero velocity, possible only when ω = 0, i.e. T = 1) ("reference_corner"). The
// alternative "skip_velocity_move" leaves the positions unchanged by the velocity move at
// t = 1 (the velocity itself is still updated).
#pragma once

#include "miso/core/optimizer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace miso {

struct CSAParams {
    enum class FirstIteration { reference_corner, skip_velocity_move };
    enum class FinalEvaluation { reference, off };
    // clang-format off
    double rho = 1.0;          ///< exponent factor of the inertia weight ω
    double gamma = 2.0;        ///< scale of μ (Eq. 3)
    double alpha = 4.0;        ///< time scale of μ
    double beta = 3.0;         ///< exponent of μ
    double a_max = 2590.0;     ///< a = a_max (1 − 1/t), the acceleration of the velocity move
    double relocation_probability = 0.1;  ///< probability of the random relocation around g (Eq. 2, second case)
    double velocity_init = 0.1;           ///< v(0) = velocity_init · initial positions
    FirstIteration first_iteration = FirstIteration::reference_corner;  ///< "reference_corner", "skip_velocity_move" (a = 0 at t = 1)
    FinalEvaluation final_evaluation = FinalEvaluation::reference;  ///< "reference": re-evaluate g once at the end; "off"
    // clang-format on

    void check() const {}

    static const detail::ParamTable<CSAParams>& table() {
        static const detail::ParamTable<CSAParams> t = [] {
            detail::ParamTable<CSAParams> p;
            p.add(&CSAParams::rho, "rho", "inertia weight omega = (1 - t/T)^(rho sqrt(t/T))", 0.0, 1e6)
                .add(&CSAParams::gamma, "gamma", "mu = gamma exp(-(alpha t/T)^beta), Eq. (3)", 0.0, 1e6)
                .add(&CSAParams::alpha, "alpha", "time scale alpha of mu, Eq. (3)", 0.0, 1e6)
                .add(&CSAParams::beta, "beta", "exponent beta of mu, Eq. (3)", 0.0, 1e6)
                .add(&CSAParams::a_max, "a_max", "acceleration a = a_max (1 - 1/t) of the velocity move", 1e-300,
                     1e300)
                .add(&CSAParams::relocation_probability, "relocation_probability",
                     "probability of the random relocation around the global best (Eq. 2, second case)", 0.0, 1.0)
                .add(&CSAParams::velocity_init, "velocity_init", "initial velocity = velocity_init * position",
                     -1e6, 1e6)
                .add_choice(&CSAParams::first_iteration, "first_iteration",
                            "what the velocity move does at t = 1 where a = 0: the reference outcome (every "
                            "coordinate to the bound in the direction of v^2 - v0^2) or no move",
                            {{"reference_corner", FirstIteration::reference_corner},
                             {"skip_velocity_move", FirstIteration::skip_velocity_move}})
                .add_choice(&CSAParams::final_evaluation, "final_evaluation",
                            "the reference re-evaluates the global best once after the last iteration",
                            {{"reference", FinalEvaluation::reference}, {"off", FinalEvaluation::off}});
            return p;
        }();
        return t;
    }
};

class ChameleonSwarmAlgorithm final : public Algorithm<ChameleonSwarmAlgorithm, CSAParams> {
public:
    using Algorithm::Algorithm;
    std::string name() const override { return "CSA"; }
    std::string summary() const override {
        return "Chameleon Swarm Algorithm (Braik 2021), faithful to the author's reference code";
    }

protected:
    void initialize(Context& ctx) override {
        evaluated_random_population(ctx, m_X, m_fit);
        m_P = m_X;
        m_pfit = m_fit;
        m_g_index = argmin(m_fit);
        m_g = m_X.col(m_g_index);
        m_gfit = m_fit[static_cast<std::size_t>(m_g_index)];
        m_v = m_p.velocity_init * m_P;
        m_v0 = Mat::Zero(ctx.D, ctx.N);
    }

    void iterate(Context& ctx) override {
        Rng& rng = ctx.rng;
        const Index N = ctx.N, D = ctx.D;
        const double t = static_cast<double>(ctx.t), T = static_cast<double>(ctx.T);
        const double a = m_p.a_max * (1.0 - 1.0 / t);  // the code's 2590 (1 - exp(-log t))
        const double omega = std::pow(1.0 - t / T, m_p.rho * std::sqrt(t / T));
        const double p1 = 2.0 * std::exp(-2.0 * (t / T) * (t / T));
        const double p2 = 2.0 / (1.0 + std::exp((-t + T / 2.0) / 100.0));
        const double mu = m_p.gamma * std::exp(-std::pow(m_p.alpha * t / T, m_p.beta));  // Eq. (3)

        // Random partners ch(i), drawn for the whole swarm before the moves as in the code.
        m_ch.resize(static_cast<std::size_t>(N));
        for (Index i = 0; i < N; ++i) m_ch[static_cast<std::size_t>(i)] = rng.randint(N);

        for (Index i = 0; i < N; ++i) {
            auto x = m_X.col(i);
            const double r = rng.uniform();
            if (r >= m_p.relocation_probability) {
                const double r1 = rng.uniform();
                const double r2 = rng.uniform();
                x += p1 * (m_P.col(m_ch[static_cast<std::size_t>(i)]) - x) * r1 + p2 * (m_g - x) * r2;  // Eq. (2)
            } else {
                for (Index j = 0; j < D; ++j) {
                    const double r3 = rng.uniform();
                    const double s = rng.uniform();
                    const double sgn = (s - 0.5 > 0.0) ? 1.0 : ((s - 0.5 < 0.0) ? -1.0 : 0.0);
                    x[j] = m_g[j] + mu * ((ctx.ub[j] - ctx.lb[j]) * r3 + ctx.lb[j]) * sgn;  // Eq. (2)
                }
            }
        }
        // (The eye-rotation step is commented out in the reference code.)

        // Velocity update and the velocity move (tongue projection).
        for (Index i = 0; i < N; ++i) {
            auto x = m_X.col(i);
            const double r1 = rng.uniform();
            const double r2 = rng.uniform();
            m_v.col(i) = omega * m_v.col(i) + p1 * (m_P.col(i) - x) * r1 + p2 * (m_g - x) * r2;
            if (a > 0.0) {
                x += ((m_v.col(i).array().square() - m_v0.col(i).array().square()) / (2.0 * a)).matrix();
            } else if (m_p.first_iteration == Params::FirstIteration::reference_corner) {
                for (Index j = 0; j < D; ++j) {
                    const double d = m_v(j, i) * m_v(j, i) - m_v0(j, i) * m_v0(j, i);
                    if (d > 0.0) x[j] = ctx.ub[j];
                    else if (d < 0.0) x[j] = ctx.lb[j];
                }
            }
        }
        m_v0 = m_v;

        // Clip, evaluate, greedy personal bests (no move depends on another's new fitness).
        ctx.ev.evaluate_batch(m_X, m_fit);
        for (Index i = 0; i < N; ++i) {
            const auto ui = static_cast<std::size_t>(i);
            if (m_fit[ui] < m_pfit[ui]) {
                m_P.col(i) = m_X.col(i);
                m_pfit[ui] = m_fit[ui];
            }
        }
        const Index b = argmin(m_pfit);
        if (m_pfit[static_cast<std::size_t>(b)] < m_gfit) {
            m_g = m_P.col(b);
            m_gfit = m_pfit[static_cast<std::size_t>(b)];
        }

        if (ctx.final_iteration() && m_p.final_evaluation == Params::FinalEvaluation::reference &&
            ctx.ev.remaining() > 0) {
            // The code re-evaluates the best personal best once after the loop.
            m_final = m_P.col(argmin(m_pfit));
            ctx.ev.evaluate(m_final);
        }
    }

private:
    static Index argmin(const std::vector<Fitness>& f) {
        Index b = 0;
        for (Index i = 1; i < static_cast<Index>(f.size()); ++i)
            if (f[static_cast<std::size_t>(i)] < f[static_cast<std::size_t>(b)]) b = i;
        return b;
    }

    Mat m_P, m_v, m_v0;
    std::vector<Fitness> m_pfit;
    Vec m_g, m_final;
    Fitness m_gfit;
    Index m_g_index = 0;
    std::vector<Index> m_ch;
};

}  // namespace miso
