// GWO: the Grey Wolf Optimizer.
//
// Mirjalili, S., Mirjalili, S. M. & Lewis, A. (2014). Grey Wolf Optimizer. Advances in
// Engineering Software 69, 46-61. doi:10.1016/j.advengsoft.2013.12.007.
// Equation numbers (3.3)-(3.7) are those of the GWO paper, as the reference code cites them.
//
// Follows the authors' reference MATLAB code (GWO.m, version 1.0): the leaders alpha, beta,
// delta are never-worsening archives that start at the zero vector with fitness +inf; a wolf
// replaces alpha if strictly better, beta if strictly between alpha and beta, delta if strictly
// worse than both and strictly better than delta; a new alpha does NOT demote the old one to
// beta. No greedy selection: every wolf moves every iteration. Fresh r1, r2 per wolf, dimension
// and leader. A run of T iterations costs N*T evaluations: the reference evaluates at the top of
// each of its T iterations, so the initial population is iteration 1's evaluation and the move
// of the reference's last iteration (never evaluated) is not computed.
// Option leader_update = "demote" gives the textbook ranking (a new alpha pushes alpha to beta
// and beta to delta). docs/algorithms/gwo.md has the details.
#pragma once

#include "miso/core/population.hpp"

#include <cmath>
#include <vector>

namespace miso {

struct GWOParams {
    enum class LeaderUpdate { reference, demote };
    // clang-format off
    double a_initial = 2.0;      ///< a decreases linearly from a_initial to 0 (Table 3: a in [0, 2])
    LeaderUpdate leader_update = LeaderUpdate::reference;  ///< "reference" (never demoted archives), "demote"
    // clang-format on

    void check() const {
        if (!(a_initial >= 0.0) || !std::isfinite(a_initial))
            throw std::invalid_argument("a_initial must be finite and >= 0, got " + detail::fmt_double(a_initial));
    }

    static const detail::ParamTable<GWOParams>& table() {
        static const detail::ParamTable<GWOParams> t = [] {
            detail::ParamTable<GWOParams> p;
            p.add(&GWOParams::a_initial, "a_initial", "a decreases linearly from this value to 0 (Eq. 3.3)", 0.0,
                  1e6)
                .add_choice(&GWOParams::leader_update, "leader_update",
                            "alpha/beta/delta archives: never demoted, starting at the zero vector (reference "
                            "code) or demoted down the ranking when a better wolf appears",
                            {{"reference", LeaderUpdate::reference}, {"demote", LeaderUpdate::demote}});
            return p;
        }();
        return t;
    }
};

class GreyWolfOptimizer final : public FirstSweepAlgorithm<GreyWolfOptimizer, GWOParams> {
public:
    using FirstSweepAlgorithm::FirstSweepAlgorithm;
    std::string name() const override { return "GWO"; }
    std::string summary() const override {
        return "Grey Wolf Optimizer (Mirjalili et al. 2014), faithful to the authors' reference code";
    }

    /// The leader archives after the last sweep (tests, diagnostics).
    const Vec& alpha() const { return m_alpha.x; }
    const Vec& beta() const { return m_beta.x; }
    const Vec& delta() const { return m_delta.x; }
    Fitness alpha_fitness() const { return m_alpha.f; }
    Fitness beta_fitness() const { return m_beta.f; }
    Fitness delta_fitness() const { return m_delta.f; }

protected:
    void initialize(Context& ctx) override {
        m_alpha.reset_zero(ctx.D);  // +inf at the zero vector
        m_beta.reset_zero(ctx.D);
        m_delta.reset_zero(ctx.D);
        evaluated_random_population(ctx, m_X, m_fit);
        update_leaders();
    }

    void sweep(Context& ctx) override {
        move(ctx, ctx.t - 2);    // the reference's loop counter l = 0, 1, ..., T-2
        ctx.ev.evaluate_batch(m_X, m_fit);
        update_leaders();
    }

private:
    // The leader comparisons of the reference, in the order of its sweep (one wolf at a time).
    void update_leaders() {
        const bool demote = m_p.leader_update == Params::LeaderUpdate::demote;
        for (Index i = 0; i < m_X.cols(); ++i) {
            const Fitness fi = m_fit[static_cast<std::size_t>(i)];
            const auto xi = m_X.col(i);
            if (demote) {
                if (fi < m_alpha.f) {
                    m_delta = m_beta;
                    m_beta = m_alpha;
                    m_alpha.assign(xi, fi);
                } else if (fi > m_alpha.f && fi < m_beta.f) {
                    m_delta = m_beta;
                    m_beta.assign(xi, fi);
                } else if (fi > m_beta.f) {
                    m_delta.offer(xi, fi);
                }
                continue;
            }
            m_alpha.offer(xi, fi);
            if (fi > m_alpha.f) m_beta.offer(xi, fi);
            if (fi > m_alpha.f && fi > m_beta.f) m_delta.offer(xi, fi);
        }
    }

    void move(Context& ctx, Index l) {
        const double a = m_p.a_initial - static_cast<double>(l) * (m_p.a_initial / static_cast<double>(ctx.T));
        // A local copy keeps the engine's state in registers through the loop (the same stream).
        Rng rng = ctx.rng;
        const Vec* leaders[3] = {&m_alpha.x, &m_beta.x, &m_delta.x};
        for (Index i = 0; i < ctx.N; ++i)
            for (Index j = 0; j < ctx.D; ++j) {
                const double xij = m_X(j, i);
                double sum = 0.0;
                for (const Vec* L : leaders) {
                    const double r1 = rng.uniform();
                    const double r2 = rng.uniform();
                    const double A = 2.0 * a * r1 - a;                 // Eq. (3.3)
                    const double C = 2.0 * r2;                         // Eq. (3.4)
                    const double dist = std::abs(C * (*L)[j] - xij);   // Eq. (3.5)
                    sum += (*L)[j] - A * dist;                         // Eq. (3.6)
                }
                m_X(j, i) = sum / 3.0;  // Eq. (3.7)
            }
        ctx.rng = rng;
    }

    BestArchive m_alpha, m_beta, m_delta;
};

}  // namespace miso
