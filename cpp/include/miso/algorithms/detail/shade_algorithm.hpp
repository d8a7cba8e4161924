// The generation of the L-SHADE family, written once for L-SHADE and jSO: parameters drawn from
// the success-history memories, current-to-pbest(-w)/1/bin with the archive, selection (Eq. 3),
// the memory update (Eqs. 6-9) and linear population size reduction (Eq. 10) with the archive
// capacity and the p-best count following the new size.
//
// A member of the family (CRTP: Derived) supplies only what its paper changes, as static hooks:
//   Index reference_n_init(Index D) const         N_init under init_pop = reference
//   std::string reference_n_init_text(Index D) const   how that N_init was computed (for errors)
//   double initial_p_rate() const                 p at the start
//   double next_p_rate(double p, double frac) const    p after a reduction at nfes/max_nfes = frac
//   void memory_means(const Memory& m, Index r, double& mu_f, double& mu_cr) const   entry r as read
//   void schedule(double nfes, double max_nfes, double& f, double& cr) const  floors and caps of F, CR
//   bool pbest_may_be_self(double nfes, double max_nfes) const
//   double weighted_f(double f, double nfes, double max_nfes) const   F_w of the pbest difference
//   static constexpr bool average_memory_with_old                 (J5)
// Params needs init_pop (reference / pop_size), r_Ninit, N_min, r_arc, memory_size, M_F_init,
// M_CR_init and bound_repair (midpoint / random).
#pragma once

#include "miso/algorithms/detail/shade_common.hpp"
#include "miso/core/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace miso::detail::shade {

/// The checks of the parameters every member's Params has (its own ones it checks itself).
template <class P>
void check_common_params(const P& p) {
    if (!(p.r_Ninit > 0.0) || !std::isfinite(p.r_Ninit))
        throw std::invalid_argument("r_Ninit must be finite and > 0, got " + fmt_double(p.r_Ninit));
    if (!(p.M_F_init > 0.0 && p.M_F_init <= 1.0))
        throw std::invalid_argument("M_F_init must be in (0, 1], got " + fmt_double(p.M_F_init));
    if (!(p.M_CR_init >= 0.0 && p.M_CR_init <= 1.0))
        throw std::invalid_argument("M_CR_init must be in [0, 1], got " + fmt_double(p.M_CR_init));
}

/// The memory entries and the bound repair in a member's parameter table (H's doc and lower
/// limit are the member's: jSO fixes its last entry, so it needs two).
template <class P>
ParamTable<P>& add_memory_and_repair(ParamTable<P>& t, const std::string& memory_doc, double memory_min) {
    return t.add(&P::memory_size, "memory_size", memory_doc, memory_min, 1e6, true)
        .add(&P::M_F_init, "M_F_init", "initial value of every M_F entry", 1e-6, 1.0)
        .add(&P::M_CR_init, "M_CR_init", "initial value of every M_CR entry", 0.0, 1.0)
        .add_choice(&P::bound_repair, "bound_repair",
                    "a trial coordinate outside the box: midpoint between the parent and the violated "
                    "bound (reference code) or redrawn uniformly in the box",
                    {{"midpoint", P::BoundRepair::midpoint}, {"random", P::BoundRepair::random}});
}

template <class Derived, class P>
class ShadeAlgorithm : public Algorithm<Derived, P> {
    using Base = Algorithm<Derived, P>;

public:
    using Base::Base;
    using typename Base::InitialPopulation;

    /// pop_size is N_init only under init_pop = pop_size; otherwise any pop_size >= 2 is accepted
    /// (and bounds only the number of user-supplied initial individuals).
    Index min_pop_size() const override { return own_size() ? static_cast<Index>(this->m_p.N_min) : 2; }
    /// N_init depends on the dimension, which the schedule helpers do not see: 0 under the
    /// reference size (initial_population gives the real N_init, which max_evals must cover).
    Index initial_evals(Index n) const override { return own_size() ? n : 0; }
    /// The smallest generation (N_min), so a budget-derived iteration count never stops the run
    /// before the budget does.
    Index evals_per_iteration(Index) const override { return static_cast<Index>(this->m_p.N_min); }
    InitialPopulation initial_population(Index n, Index dim) const override {
        if (own_size()) return {n, "N_init = pop_size " + std::to_string(n) + " under init_pop = pop_size"};
        return {self().reference_n_init(dim), self().reference_n_init_text(dim)};
    }

    // State after (or during) a run, for tests and diagnostics.
    Index initial_size() const { return m_n_init; }
    Index max_nfes() const { return m_max_nfes; }
    Index archive_size() const { return m_archive.count; }
    Index archive_capacity() const { return m_archive.capacity; }
    Index p_num() const { return m_p_num; }
    double p_rate() const { return m_p_rate; }
    const Memory& memory() const { return m_mem; }

protected:
    void check_sizes(const Context& ctx) const override { plan_run(ctx); }

    void initialize(Context& ctx) override {
        const auto& p = this->m_p;
        const auto sizes = plan_run(ctx);
        m_n_init = sizes.n_init;
        m_max_nfes = sizes.max_nfes;
        m_mem.reset(static_cast<Index>(p.memory_size), p.M_F_init, p.M_CR_init);
        m_archive.reset(ctx.D, sizes.archive_capacity);
        m_p_rate = self().initial_p_rate();
        m_p_num = p_best_count(m_n_init);
        shade::initial_population(ctx.rng, ctx.lb, ctx.ub, ctx.init, m_n_init, this->m_X);
        this->m_fit.assign(static_cast<std::size_t>(m_n_init), Fitness{});
        ctx.ev.evaluate_batch(this->m_X, this->m_fit);
    }

    void iterate(Context& ctx) override {
        const Derived& d = self();
        Rng& rng = ctx.rng;
        Mat& X = this->m_X;
        std::vector<Fitness>& fit = this->m_fit;
        const Index N = X.cols();
        const Index H = static_cast<Index>(m_mem.MF.size());
        // Every schedule of a generation reads nfes at its start, as the reference codes do.
        const double nfes = static_cast<double>(ctx.ev.nfev());
        const double max_nfes = static_cast<double>(m_max_nfes);
        const bool random_repair = this->m_p.bound_repair == P::BoundRepair::random;
        sort_indices(fit, m_sorted);
        m_F.resize(static_cast<std::size_t>(N));
        m_CR.resize(static_cast<std::size_t>(N));
        m_U.resize(ctx.D, N);
        for (Index i = 0; i < N; ++i) {
            double mu_f = 0.0, mu_cr = 0.0;
            d.memory_means(m_mem, rng.randint(H), mu_f, mu_cr);
            // A negative entry (the terminal value, or in jSO one averaged with it) gives CR_i = 0.
            double cr = 0.0;
            if (!(mu_cr < 0.0)) cr = std::min(1.0, std::max(0.0, rng.normal(mu_cr, 0.1)));  // Eq. (4)
            double f = 0.0;
            do {
                f = cauchy(rng, mu_f, 0.1);  // Eq. (5): regenerated while <= 0, truncated to 1
            } while (f <= 0.0);
            f = std::min(f, 1.0);
            d.schedule(nfes, max_nfes, f, cr);
            Index pbest = 0;
            do {
                pbest = m_sorted[static_cast<std::size_t>(rng.randint(m_p_num))];
            } while (pbest == i && !d.pbest_may_be_self(nfes, max_nfes));
            current_to_pbest_bin(rng, X, m_archive, i, pbest, d.weighted_f(f, nfes, max_nfes), f, cr, m_U.col(i),
                                 ctx.lb, ctx.ub, random_repair);
            m_F[static_cast<std::size_t>(i)] = f;
            m_CR[static_cast<std::size_t>(i)] = cr;
        }
        m_fitU.resize(static_cast<std::size_t>(N));
        ctx.ev.evaluate_batch(m_U, m_fitU);

        // Selection, Eq. (3): a trial at least as good replaces its parent; a strictly better one
        // sends the parent to the archive and its F, CR to S_F, S_CR.
        for (Index i = 0; i < N; ++i) {
            const auto k = static_cast<std::size_t>(i);
            const Fitness fu = m_fitU[k];
            const Fitness fx = fit[k];
            if (fu < fx) {
                m_archive.insert(X.col(i), rng);
                m_mem.record(m_F[k], m_CR[k], improvement(fx, fu));
            } else if (fx < fu) {
                continue;
            }
            X.col(i) = m_U.col(i);
            fit[k] = fu;
        }
        m_mem.update(Derived::average_memory_with_old);  // Eqs. (6)-(9)

        // LPSR, Eq. (10), then the archive capacity, p and the p-best count follow the new size.
        const Index done = ctx.ev.nfev();
        const Index next = next_size(N, m_n_init, static_cast<Index>(this->m_p.N_min), done, m_max_nfes);
        if (next < N) {
            remove_worst(X, fit, N - next);
            m_archive.shrink(static_cast<Index>(static_cast<double>(next) * this->m_p.r_arc));
            m_p_rate = d.next_p_rate(m_p_rate, static_cast<double>(done) / max_nfes);
            m_p_num = p_best_count(next);
        }
    }

private:
    const Derived& self() const { return static_cast<const Derived&>(*this); }
    bool own_size() const { return this->m_p.init_pop == P::InitPop::pop_size; }

    Plan plan_run(const Context& ctx) const {
        const bool own = own_size();
        return plan(self().name(), own ? "pop_size" : "r_Ninit", own ? ctx.N : self().reference_n_init(ctx.D),
                    static_cast<Index>(this->m_p.N_min), this->m_p.r_arc, ctx.D, ctx.ev.options().max_evals, ctx.T);
    }

    /// p_num = round(p N), at least 2.
    Index p_best_count(Index n) const {
        return std::max<Index>(2, static_cast<Index>(std::round(static_cast<double>(n) * m_p_rate)));
    }

    Index m_n_init = 0;
    Index m_max_nfes = 0;
    Index m_p_num = 2;
    double m_p_rate = 0.0;
    Memory m_mem;
    Archive m_archive;
    Mat m_U;
    std::vector<Fitness> m_fitU;
    std::vector<double> m_F, m_CR;
    std::vector<Index> m_sorted;
};

}  // namespace miso::detail::shade
