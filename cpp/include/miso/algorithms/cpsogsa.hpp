// CPSOGSA: constriction-coefficient PSO hybridised with the Gravitational Search Algorithm.
//
// Rather, S. A. & Bala, P. S. — the hybrid of constriction-coefficient particle swarm
// optimisation (Clerc & Kennedy's χ) and the gravitational search algorithm (Rashedi et al.
// 2009). Reference [92] of the MISO paper; the journal details were not verified here.
//
// Follows the authors' MATLAB benchmark code (CPSOGSA.m of "Chaotic GSA for Engineering Design
// Problems"); equation numbers are the ones that code's comments give (docs/algorithms/cpsogsa.md).
// Each iteration evaluates the whole swarm first, then computes masses, sign-only forces and
// the PSO-style velocity; the positions after the last move are never evaluated, so a run costs
// N·T evaluations. The code's mass normalisation divides by a sum that already holds the masses
// normalised before it (option mass_normalisation). Its personal bests are stored wrongly and
// never used; they are absent here.
// Deliberate differences: when best == worst (a flat swarm) the code's masses are 0/0 = NaN;
// here every mass is then 1 before normalisation (the GSA convention), and a zero or non-finite
// normalising sum also falls back to equal masses. Every point is clipped before evaluation (the
// code does the same).
#pragma once

#include "miso/core/optimizer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace miso {

namespace detail {

/// GSA masses of the code: m_i = (f_i − 0.99·worst)/(best − worst), then M_i = 5·m_i/Σm with
/// the sum taken either after the earlier masses were normalised (sequential: the code's loop
/// mass(i) = mass(i)*5/sum(mass)) or once (simultaneous). A flat swarm (best == worst, where
/// the code gives NaN), a non-finite fitness or a zero / non-finite sum gives equal masses 5/N.
inline void cpsogsa_masses(const std::vector<Fitness>& fit, bool sequential, std::vector<double>& mass) {
    const std::size_t n = fit.size();
    mass.assign(n, 0.0);
    double best = fit[0].f, worst = fit[0].f;
    for (const auto& fi : fit) {
        best = std::min(best, fi.f);
        worst = std::max(worst, fi.f);
    }
    bool ok = best != worst && std::isfinite(best) && std::isfinite(worst);
    if (ok)
        for (std::size_t i = 0; i < n; ++i) mass[i] = (fit[i].f - 0.99 * worst) / (best - worst);
    if (ok && sequential) {
        for (std::size_t i = 0; i < n && ok; ++i) {
            double s = 0.0;
            for (double m : mass) s += m;
            ok = s != 0.0 && std::isfinite(s);
            if (ok) mass[i] = mass[i] * 5.0 / s;
        }
    } else if (ok) {
        double s = 0.0;
        for (double m : mass) s += m;
        ok = s != 0.0 && std::isfinite(s);
        if (ok)
            for (double& m : mass) m = m * 5.0 / s;
    }
    for (double m : mass) ok = ok && std::isfinite(m);
    if (!ok)
        for (double& m : mass) m = 5.0 / static_cast<double>(n);
}

}  // namespace detail

struct CPSOGSAParams {
    enum class MassNormalisation { sequential, simultaneous };
    // clang-format off
    double phi1 = 2.05;       ///< personal-learning constant φ1 (χ·φ1 weighs the gravitational acceleration)
    double phi2 = 2.05;       ///< global-learning constant φ2 (χ·φ2 weighs the pull to gBest)
    double G0 = 1.0;          ///< initial gravitational constant, Eq. (4)
    double G_decay = 23.0;    ///< G = G0 exp(−G_decay · it/T), Eq. (4)
    double velocity_init = 0.3;  ///< initial velocity = velocity_init · N(0, 1)
    MassNormalisation mass_normalisation = MassNormalisation::sequential;  ///< "sequential" (the code), "simultaneous"
    // clang-format on

    void check() const {
        if (!(phi1 + phi2 >= 4.0))
            throw std::invalid_argument("CPSOGSA needs phi1 + phi2 >= 4 for a real constriction coefficient, got " +
                                        detail::fmt_double(phi1 + phi2));
    }

    static const detail::ParamTable<CPSOGSAParams>& table() {
        static const detail::ParamTable<CPSOGSAParams> t = [] {
            detail::ParamTable<CPSOGSAParams> p;
            p.add(&CPSOGSAParams::phi1, "phi1", "constriction constant phi1 (C1 = chi phi1)", 0.0, 1e3)
                .add(&CPSOGSAParams::phi2, "phi2", "constriction constant phi2 (C2 = chi phi2)", 0.0, 1e3)
                .add(&CPSOGSAParams::G0, "G0", "initial gravitational constant of Eq. (4)", 0.0, 1e300)
                .add(&CPSOGSAParams::G_decay, "G_decay", "G = G0 exp(-G_decay it/T), Eq. (4)", 0.0, 1e3)
                .add(&CPSOGSAParams::velocity_init, "velocity_init", "initial velocity = velocity_init N(0,1)",
                     0.0, 1e300)
                .add_choice(&CPSOGSAParams::mass_normalisation, "mass_normalisation",
                            "the code normalises mass i by a sum that already holds the normalised masses 1..i-1 "
                            "(sequential); simultaneous divides all by the same sum",
                            {{"sequential", MassNormalisation::sequential}, {"simultaneous", MassNormalisation::simultaneous}});
            return p;
        }();
        return t;
    }
};

class CPSOGSA final : public Algorithm<CPSOGSA, CPSOGSAParams> {
public:
    using Algorithm::Algorithm;
    std::string name() const override { return "CPSOGSA"; }
    std::string summary() const override {
        return "Constriction-coefficient PSO + gravitational search hybrid (Rather & Bala), faithful to the "
               "reference code";
    }
    /// The reference evaluates at the start of every iteration, so initialize() evaluates nothing.
    Index initial_evals(Index) const override { return 0; }

protected:
    void initialize(Context& ctx) override {
        draw_population(ctx, m_X, m_fit);
        m_V.resize(ctx.D, ctx.N);
        for (Index i = 0; i < ctx.N; ++i)
            for (Index j = 0; j < ctx.D; ++j) m_V(j, i) = m_p.velocity_init * ctx.rng.normal();
        m_next = m_X;
        m_pending = false;
        m_gbest = Vec::Zero(ctx.D);
        m_gfit = Fitness{};
        const double phi = m_p.phi1 + m_p.phi2;
        m_chi = 2.0 / (phi - 2.0 + std::sqrt(phi * phi - 4.0 * phi));  // constriction coefficient
        m_mass.assign(static_cast<std::size_t>(ctx.N), 0.0);
        m_acc.resize(ctx.D, ctx.N);
    }

    // Iteration t runs the code's loop body for iter = t - 1 (G uses it = t - 1).
    void iterate(Context& ctx) override {
        if (m_pending) m_X.swap(m_next);
        m_pending = false;
        const Index N = ctx.N, D = ctx.D;
        const double it = static_cast<double>(ctx.t - 1);
        const double G = m_p.G0 * std::exp(-m_p.G_decay * it / static_cast<double>(ctx.T));  // Eq. (4)

        ctx.ev.evaluate_batch(m_X, m_fit);
        for (Index i = 0; i < N; ++i)
            if (m_fit[static_cast<std::size_t>(i)] < m_gfit) {
                m_gfit = m_fit[static_cast<std::size_t>(i)];
                m_gbest = m_X.col(i);
            }
        if (ctx.final_iteration()) return;  // the last move of the code is never evaluated

        compute_masses();
        Rng& rng = ctx.rng;
        // Accelerations: the force of Eq. (3) divided by M_i (Eq. 6). The code's force carries
        // the factor M_i, so it cancels; with M_i = 0 the code leaves the acceleration at 0 (but
        // still draws the force's random numbers).
        for (Index i = 0; i < N; ++i) {
            const double Mi = m_mass[static_cast<std::size_t>(i)];
            for (Index j = 0; j < D; ++j) {
                double force = 0.0;
                const double xij = m_X(j, i);
                for (Index k = 0; k < N; ++k) {
                    const double xkj = m_X(j, k);
                    if (xkj != xij) {
                        const double r = rng.uniform();
                        const double sgn = xkj > xij ? 1.0 : -1.0;  // (x_k - x_i)/|x_k - x_i|
                        force += r * G * m_mass[static_cast<std::size_t>(k)] * Mi * sgn;  // Eq. (3)
                    }
                }
                m_acc(j, i) = Mi != 0.0 ? force / Mi : 0.0;  // Eq. (6)
            }
        }
        const double w = m_chi, C1 = m_chi * m_p.phi1, C2 = m_chi * m_p.phi2;
        for (Index i = 0; i < N; ++i)
            for (Index j = 0; j < D; ++j) {
                const double r1 = rng.uniform();
                const double r2 = rng.uniform();
                const double r3 = rng.uniform();
                m_V(j, i) = w * r1 * m_V(j, i) + C1 * r2 * m_acc(j, i) + C2 * r3 * (m_gbest[j] - m_X(j, i));  // Eq. (9)
            }
        m_next = m_X + m_V;  // Eq. (10)
        m_pending = true;
    }

private:
    void compute_masses() {
        detail::cpsogsa_masses(m_fit, m_p.mass_normalisation == Params::MassNormalisation::sequential, m_mass);
    }

    Mat m_V, m_next, m_acc;
    bool m_pending = false;
    Vec m_gbest;
    Fitness m_gfit;
    double m_chi = 0.0;
    std::vector<double> m_mass;
};

}  // namespace miso
