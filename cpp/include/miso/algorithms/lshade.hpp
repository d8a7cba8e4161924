// L-SHADE: success-history based adaptive differential evolution with linear population size
// reduction.
//
// Tanabe, R. & Fukunaga, A. S. (2014). Improving the search performance of SHADE using linear
// population size reduction. Proc. IEEE Congress on Evolutionary Computation (CEC 2014),
// 1658-1665. doi:10.1109/CEC.2014.6900380. Equation numbers (1)-(10) are those of that paper.
//
// Follows the authors' C++ code L-SHADE 1.0.1 (the competition version with the archive fix):
// current-to-pbest/1/bin with the archive, memories M_CR, M_F of H = 6 entries starting at 0.5,
// weighted Lehmer means for both, the terminal CR value, N_init = round(18 D), N_min = 4,
// |A| = round(2.6 N), p = 0.11, the midpoint bound repair, and LPSR over the evaluation budget.
// One iteration of the run loop is one generation. The budget the schedule is planned over is
// the strict budget (max_evals) when there is one; under max_iter = T alone it is the nominal
// budget whose reference schedule runs exactly T generations (detail::shade::budget_for_generations).
// docs/algorithms/lshade.md lists every deviation.
#pragma once

#include "miso/algorithms/detail/shade_common.hpp"
#include "miso/core/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace miso {

struct LSHADEParams {
    enum class InitPop { reference, pop_size };
    enum class BoundRepair { midpoint, random };
    // clang-format off
    InitPop init_pop = InitPop::reference;  ///< "reference": N_init = round(r_Ninit D); "pop_size": N_init = pop_size
    double r_Ninit = 18.0;      ///< N_init = round(r_Ninit * D) (reference: 18)
    double N_min = 4;           ///< population size at the end of the budget (reference: 4)
    double r_arc = 2.6;         ///< archive capacity |A| = round(r_arc * N) (reference: 2.6)
    double p_best_rate = 0.11;  ///< x_pbest from the best max(2, round(p N)) (reference: 0.11)
    double memory_size = 6;     ///< H (reference: 6)
    double M_F_init = 0.5;      ///< initial content of M_F
    BoundRepair bound_repair = BoundRepair::midpoint;  ///< "midpoint" (reference: (bound + parent)/2), "random" (uniform in the box)
    double M_CR_init = 0.5;     ///< initial content of M_CR
    // clang-format on

    void check() const {
        if (!(r_Ninit > 0.0) || !std::isfinite(r_Ninit))
            throw std::invalid_argument("r_Ninit must be finite and > 0, got " + detail::fmt_double(r_Ninit));
        if (!(p_best_rate > 0.0 && p_best_rate <= 1.0))
            throw std::invalid_argument("p_best_rate must be in (0, 1], got " + detail::fmt_double(p_best_rate));
        if (!(M_F_init > 0.0 && M_F_init <= 1.0))
            throw std::invalid_argument("M_F_init must be in (0, 1], got " + detail::fmt_double(M_F_init));
        if (!(M_CR_init >= 0.0 && M_CR_init <= 1.0))
            throw std::invalid_argument("M_CR_init must be in [0, 1], got " + detail::fmt_double(M_CR_init));
    }

    static const detail::ParamTable<LSHADEParams>& table() {
        static const detail::ParamTable<LSHADEParams> t = [] {
            detail::ParamTable<LSHADEParams> p;
            p.add_choice(&LSHADEParams::init_pop, "init_pop",
                         "initial population size: round(r_Ninit * D) as the reference code, or pop_size",
                         {{"reference", InitPop::reference}, {"pop_size", InitPop::pop_size}})
                .add(&LSHADEParams::r_Ninit, "r_Ninit", "N_init = round(r_Ninit * D) under init_pop = reference",
                     1e-3, 1e4)
                .add(&LSHADEParams::N_min, "N_min", "population size reached at the end of the budget (LPSR, Eq. 10)",
                     3.0, 1e6, true)
                .add(&LSHADEParams::r_arc, "r_arc", "archive capacity = round(r_arc * population size)", 0.0, 1e3)
                .add(&LSHADEParams::p_best_rate, "p_best_rate",
                     "x_pbest is drawn from the best max(2, round(p_best_rate * N)) individuals", 1e-6, 1.0)
                .add(&LSHADEParams::memory_size, "memory_size", "H, the number of entries of M_CR and M_F", 1.0,
                     1e6, true)
                .add(&LSHADEParams::M_F_init, "M_F_init", "initial value of every M_F entry", 1e-6, 1.0)
                .add(&LSHADEParams::M_CR_init, "M_CR_init", "initial value of every M_CR entry", 0.0, 1.0)
                .add_choice(&LSHADEParams::bound_repair, "bound_repair",
                            "a trial coordinate outside the box: midpoint between the parent and the violated "
                            "bound (reference code) or redrawn uniformly in the box",
                            {{"midpoint", BoundRepair::midpoint}, {"random", BoundRepair::random}});
            return p;
        }();
        return t;
    }
};

class LSHADE final : public Algorithm<LSHADE, LSHADEParams> {
public:
    using Algorithm::Algorithm;
    std::string name() const override { return "LSHADE"; }
    std::string summary() const override {
        return "L-SHADE (Tanabe & Fukunaga 2014, CEC 2014 winner), faithful to the authors' C++ code 1.0.1";
    }
    /// pop_size is N_init only under init_pop = pop_size; otherwise any pop_size >= 2 is accepted
    /// (and bounds only the number of user-supplied initial individuals).
    Index min_pop_size() const override {
        return m_p.init_pop == Params::InitPop::pop_size ? static_cast<Index>(m_p.N_min) : 2;
    }
    /// N_init depends on the dimension, which the schedule helpers do not see: 0 under the
    /// reference size (initial_population gives the real N_init, which max_evals must cover).
    Index initial_evals(Index n) const override { return m_p.init_pop == Params::InitPop::pop_size ? n : 0; }
    InitialPopulation initial_population(Index n, Index dim) const override {
        if (m_p.init_pop == Params::InitPop::pop_size)
            return {n, "N_init = pop_size " + std::to_string(n) + " under init_pop = pop_size"};
        return {reference_size(dim), "N_init = round(r_Ninit * D) = round(" + detail::fmt_double(m_p.r_Ninit) + " * " +
                                         std::to_string(dim) + ")"};
    }
    /// The smallest generation (N_min), so a budget-derived iteration count never stops the run
    /// before the budget does.
    Index evals_per_iteration(Index) const override { return static_cast<Index>(m_p.N_min); }

    // State after (or during) a run, for tests and diagnostics.
    Index initial_size() const { return m_n_init; }
    Index max_nfes() const { return m_max_nfes; }
    Index archive_size() const { return m_archive.count; }
    Index archive_capacity() const { return m_archive.capacity; }
    Index p_num() const { return m_p_num; }
    const detail::shade::Memory& memory() const { return m_mem; }

protected:
    void check_sizes(const Context& ctx) const override { plan(ctx); }

    void initialize(Context& ctx) override {
        const auto sizes = plan(ctx);
        m_n_init = sizes.n_init;
        m_max_nfes = sizes.max_nfes;
        m_mem.reset(static_cast<Index>(m_p.memory_size), m_p.M_F_init, m_p.M_CR_init);
        m_archive.reset(ctx.D, sizes.archive_capacity);
        m_p_num = p_best_count(m_n_init);
        m_U.resize(ctx.D, m_n_init);
        m_fitU.assign(static_cast<std::size_t>(m_n_init), Fitness{});
        detail::shade::initial_population(ctx.rng, ctx.lb, ctx.ub, ctx.init, m_n_init, m_X);
        m_fit.assign(static_cast<std::size_t>(m_n_init), Fitness{});
        ctx.ev.evaluate_batch(m_X, m_fit);
    }

    void iterate(Context& ctx) override {
        namespace sh = detail::shade;
        Rng& rng = ctx.rng;
        const Index N = m_X.cols();
        const Index H = static_cast<Index>(m_mem.MF.size());
        sh::sort_indices(m_fit, m_sorted);
        m_F.resize(static_cast<std::size_t>(N));
        m_CR.resize(static_cast<std::size_t>(N));
        m_U.resize(ctx.D, N);
        for (Index i = 0; i < N; ++i) {
            const auto r = static_cast<std::size_t>(rng.randint(H));
            const double mu_f = m_mem.MF[r];
            const double mu_cr = m_mem.MCR[r];
            double cr = 0.0;  // CR_i = 0 under the terminal value
            if (mu_cr != sh::terminal_cr) cr = std::min(1.0, std::max(0.0, rng.normal(mu_cr, 0.1)));  // Eq. (4)
            double f = 0.0;
            do {
                f = sh::cauchy(rng, mu_f, 0.1);  // Eq. (5): regenerated while <= 0, truncated to 1
            } while (f <= 0.0);
            f = std::min(f, 1.0);
            const Index pbest = m_sorted[static_cast<std::size_t>(rng.randint(m_p_num))];
            sh::current_to_pbest_bin(rng, m_X, m_archive, i, pbest, f, f, cr, m_U.col(i), ctx.lb, ctx.ub,
                                    m_p.bound_repair == Params::BoundRepair::random);
            m_F[static_cast<std::size_t>(i)] = f;
            m_CR[static_cast<std::size_t>(i)] = cr;
        }
        m_fitU.resize(static_cast<std::size_t>(N));
        ctx.ev.evaluate_batch(m_U, m_fitU);

        // Selection, Eq. (3): a trial at least as good replaces its parent; a strictly better one
        // sends the parent to the archive and its F, CR to S_F, S_CR.
        for (Index i = 0; i < N; ++i) {
            const Fitness fu = m_fitU[static_cast<std::size_t>(i)];
            const Fitness fx = m_fit[static_cast<std::size_t>(i)];
            if (fu < fx) {
                m_archive.insert(m_X.col(i), rng);
                const auto k = static_cast<std::size_t>(i);
                m_mem.record(m_F[k], m_CR[k], sh::improvement(fx, fu));
            } else if (fx < fu) {
                continue;
            }
            m_X.col(i) = m_U.col(i);
            m_fit[static_cast<std::size_t>(i)] = fu;
        }
        m_mem.update(false);  // Eqs. (6)-(9)

        // LPSR, Eq. (10), then the archive capacity and the p-best count follow the new size.
        const Index n_min = static_cast<Index>(m_p.N_min);
        const Index next = sh::next_size(N, m_n_init, n_min, ctx.ev.nfev(), m_max_nfes);
        if (next < N) {
            sh::remove_worst(m_X, m_fit, N - next);
            m_archive.shrink(static_cast<Index>(static_cast<double>(next) * m_p.r_arc));
            m_p_num = p_best_count(next);
        }
    }

private:
    /// N_init = round(r_Ninit D) (at least N_min).
    Index reference_size(Index D) const {
        return std::max<Index>(static_cast<Index>(m_p.N_min),
                               static_cast<Index>(std::round(m_p.r_Ninit * static_cast<double>(D))));
    }
    detail::shade::Plan plan(const Context& ctx) const {
        const bool own = m_p.init_pop == Params::InitPop::pop_size;
        return detail::shade::plan(name(), own ? "pop_size" : "r_Ninit", own ? ctx.N : reference_size(ctx.D),
                                   static_cast<Index>(m_p.N_min), m_p.r_arc, ctx.D, ctx.ev.options().max_evals, ctx.T);
    }

    /// p_num = round(p N), at least 2.
    Index p_best_count(Index n) const {
        return std::max<Index>(2, static_cast<Index>(std::round(static_cast<double>(n) * m_p.p_best_rate)));
    }

    Index m_n_init = 0;
    Index m_max_nfes = 0;
    Index m_p_num = 2;
    detail::shade::Memory m_mem;
    detail::shade::Archive m_archive;
    Mat m_U;
    std::vector<Fitness> m_fitU;
    std::vector<double> m_F, m_CR;
    std::vector<Index> m_sorted;
};

}  // namespace miso
