// jSO: the L-SHADE variant of Brest, Maučec & Bošković.
//
// Brest, J., Maučec, M. S. & Bošković, B. (2017). Single objective real-parameter optimization:
// Algorithm jSO. Proc. IEEE Congress on Evolutionary Computation (CEC 2017), 1311-1318.
// doi:10.1109/CEC.2017.7969456. Shared L-SHADE equations are numbered (1)-(10) as in
// Tanabe & Fukunaga (2014); jSO's own rules are (J1)-(J7), listed in docs/algorithms/jso.md.
//
// Follows the authors' CEC 2017 C++ code (built on L-SHADE 1.0.1): current-to-pBest-w/1/bin with
// F_w = 0.7F / 0.8F / 1.2F by nfes/max_nfes (J1), the CR floors 0.7 / 0.6 before 25% / 50% and the
// F cap 0.7 before 60% of the budget (J2, J3), x_pbest != x_i before 50% (J4), memories of H = 5
// entries starting at M_F = 0.3, M_CR = 0.8 whose last entry is read as 0.9 / 0.9 (J6), updates
// averaged with the old entry (J5), N_init = round(25 ln(D) sqrt(D)), |A| = round(N),
// N_min = 4, the midpoint bound repair, LPSR over the budget (Eq. 10), and p decreasing from
// p_max = 0.25 to p_min = 0.125 linearly in nfes (J7, the paper; p_schedule = "code" gives the
// code's compounded decrease). One iteration of the run loop is one generation; the planning
// budget is the strict budget, or under max_iter = T alone the nominal budget whose reference
// schedule runs exactly T generations. docs/algorithms/jso.md lists every deviation.
#pragma once

#include "miso/algorithms/detail/shade_common.hpp"
#include "miso/core/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace miso {

struct JSOParams {
    enum class InitPop { reference, pop_size };
    enum class PSchedule { linear, code };
    enum class BoundRepair { midpoint, random };
    // clang-format off
    InitPop init_pop = InitPop::reference;  ///< "reference": N_init = round(r_Ninit ln(D) sqrt(D)); "pop_size"
    double r_Ninit = 25.0;     ///< N_init = round(r_Ninit * ln(D) * sqrt(D)) (reference: 25)
    double N_min = 4;          ///< population size at the end of the budget (reference: 4)
    double r_arc = 1.0;        ///< archive capacity |A| = round(r_arc * N) (reference: 1)
    double p_max = 0.25;       ///< p at the start (reference: 0.25)
    double p_min = 0.125;      ///< p at the end of the budget (reference: p_max / 2)
    PSchedule p_schedule = PSchedule::linear;  ///< "linear" (paper), "code" (the reference code's compounded decrease)
    double memory_size = 5;    ///< H, the last entry fixed at 0.9 (reference: 5)
    double M_F_init = 0.3;     ///< initial content of M_F (reference: 0.3)
    BoundRepair bound_repair = BoundRepair::midpoint;  ///< "midpoint" (reference: (bound + parent)/2), "random" (uniform in the box)
    double M_CR_init = 0.8;    ///< initial content of M_CR (reference: 0.8)
    // clang-format on

    void check() const {
        if (!(r_Ninit > 0.0) || !std::isfinite(r_Ninit))
            throw std::invalid_argument("r_Ninit must be finite and > 0, got " + detail::fmt_double(r_Ninit));
        if (!(p_max > 0.0 && p_max <= 1.0))
            throw std::invalid_argument("p_max must be in (0, 1], got " + detail::fmt_double(p_max));
        if (!(p_min > 0.0 && p_min <= p_max))
            throw std::invalid_argument("p_min must be in (0, p_max], got " + detail::fmt_double(p_min));
        if (!(M_F_init > 0.0 && M_F_init <= 1.0))
            throw std::invalid_argument("M_F_init must be in (0, 1], got " + detail::fmt_double(M_F_init));
        if (!(M_CR_init >= 0.0 && M_CR_init <= 1.0))
            throw std::invalid_argument("M_CR_init must be in [0, 1], got " + detail::fmt_double(M_CR_init));
    }

    static const detail::ParamTable<JSOParams>& table() {
        static const detail::ParamTable<JSOParams> t = [] {
            detail::ParamTable<JSOParams> p;
            p.add_choice(&JSOParams::init_pop, "init_pop",
                         "initial population size: round(r_Ninit * ln(D) * sqrt(D)) as the reference code, or "
                         "pop_size",
                         {{"reference", InitPop::reference}, {"pop_size", InitPop::pop_size}})
                .add(&JSOParams::r_Ninit, "r_Ninit",
                     "N_init = round(r_Ninit * ln(D) * sqrt(D)) under init_pop = reference", 1e-3, 1e4)
                .add(&JSOParams::N_min, "N_min", "population size reached at the end of the budget (LPSR, Eq. 10)", 3.0,
                     1e6, true)
                .add(&JSOParams::r_arc, "r_arc", "archive capacity = round(r_arc * population size)", 0.0, 1e3)
                .add(&JSOParams::p_max, "p_max", "p-best rate at the start of the budget", 1e-6, 1.0)
                .add(&JSOParams::p_min, "p_min", "p-best rate at the end of the budget (p_schedule = linear)", 1e-6,
                     1.0)
                .add_choice(&JSOParams::p_schedule, "p_schedule",
                            "p from p_max to p_min linearly in nfes (paper), or the reference code's "
                            "p <- p (1 - 0.5 nfes/max_nfes) at every reduction",
                            {{"linear", PSchedule::linear}, {"code", PSchedule::code}})
                .add(&JSOParams::memory_size, "memory_size", "H; the last entry is read as M_F = M_CR = 0.9", 2.0, 1e6,
                     true)
                .add(&JSOParams::M_F_init, "M_F_init", "initial value of the M_F entries", 1e-6, 1.0)
                .add(&JSOParams::M_CR_init, "M_CR_init", "initial value of the M_CR entries", 0.0, 1.0)
                .add_choice(&JSOParams::bound_repair, "bound_repair",
                            "a trial coordinate outside the box: midpoint between the parent and the violated "
                            "bound (reference code) or redrawn uniformly in the box",
                            {{"midpoint", BoundRepair::midpoint}, {"random", BoundRepair::random}});
            return p;
        }();
        return t;
    }
};

class JSO final : public Algorithm<JSO, JSOParams> {
public:
    using Algorithm::Algorithm;
    std::string name() const override { return "jSO"; }
    std::string summary() const override {
        return "jSO (Brest, Maucec & Boskovic 2017, CEC 2017), faithful to the authors' C++ code";
    }
    Index min_pop_size() const override {
        return m_p.init_pop == Params::InitPop::pop_size ? static_cast<Index>(m_p.N_min) : 2;
    }
    /// As LSHADE: N_init depends on D, so 0 under the reference size; N_min per generation.
    Index initial_evals(Index n) const override { return m_p.init_pop == Params::InitPop::pop_size ? n : 0; }
    Index evals_per_iteration(Index) const override { return static_cast<Index>(m_p.N_min); }
    InitialPopulation initial_population(Index n, Index dim) const override {
        if (m_p.init_pop == Params::InitPop::pop_size)
            return {n, "N_init = pop_size " + std::to_string(n) + " under init_pop = pop_size"};
        return {reference_size(m_p.r_Ninit, dim, static_cast<Index>(m_p.N_min)),
                "N_init = round(r_Ninit * ln(D) * sqrt(D)) with r_Ninit = " + detail::fmt_double(m_p.r_Ninit) +
                    ", D = " + std::to_string(dim)};
    }

    /// N_init = round(r ln(D) sqrt(D)) (at least N_min: it is 0 at D = 1).
    static Index reference_size(double r, Index D, Index n_min) {
        const double d = static_cast<double>(D);
        return std::max<Index>(n_min, static_cast<Index>(std::round(r * std::log(d) * std::sqrt(d))));
    }

    Index initial_size() const { return m_n_init; }
    Index max_nfes() const { return m_max_nfes; }
    Index archive_size() const { return m_archive.count; }
    Index archive_capacity() const { return m_archive.capacity; }
    Index p_num() const { return m_p_num; }
    double p_rate() const { return m_p_rate; }
    const detail::shade::Memory& memory() const { return m_mem; }

protected:
    void check_sizes(const Context& ctx) const override { plan(ctx); }

    void initialize(Context& ctx) override {
        const auto sizes = plan(ctx);
        m_n_init = sizes.n_init;
        m_max_nfes = sizes.max_nfes;
        m_mem.reset(static_cast<Index>(m_p.memory_size), m_p.M_F_init, m_p.M_CR_init);
        m_archive.reset(ctx.D, sizes.archive_capacity);
        m_p_rate = m_p.p_max;
        m_p_num = std::max<Index>(2, static_cast<Index>(std::round(static_cast<double>(m_n_init) * m_p_rate)));
        detail::shade::initial_population(ctx.rng, ctx.lb, ctx.ub, ctx.init, m_n_init, m_X);
        m_fit.assign(static_cast<std::size_t>(m_n_init), Fitness{});
        ctx.ev.evaluate_batch(m_X, m_fit);
    }

    void iterate(Context& ctx) override {
        namespace sh = detail::shade;
        Rng& rng = ctx.rng;
        const Index N = m_X.cols();
        const Index H = static_cast<Index>(m_mem.MF.size());
        // Every schedule of a generation reads nfes at its start, as the reference code does.
        const double nfes = static_cast<double>(ctx.ev.nfev());
        const double max_nfes = static_cast<double>(m_max_nfes);
        sh::sort_indices(m_fit, m_sorted);
        m_F.resize(static_cast<std::size_t>(N));
        m_CR.resize(static_cast<std::size_t>(N));
        m_U.resize(ctx.D, N);
        for (Index i = 0; i < N; ++i) {
            const Index r = rng.randint(H);
            const bool fixed = r == H - 1;  // (J6): the last entry is read as 0.9, 0.9
            const double mu_f = fixed ? 0.9 : m_mem.MF[static_cast<std::size_t>(r)];
            const double mu_cr = fixed ? 0.9 : m_mem.MCR[static_cast<std::size_t>(r)];
            double cr = 0.0;  // a negative (terminal or averaged-with-terminal) entry gives CR_i = 0
            if (!(mu_cr < 0.0)) cr = std::min(1.0, std::max(0.0, rng.normal(mu_cr, 0.1)));  // Eq. (4)
            if (nfes < 0.25 * max_nfes && cr < 0.7) cr = 0.7;  // (J2)
            if (nfes < 0.5 * max_nfes && cr < 0.6) cr = 0.6;   // (J2)
            double f = 0.0;
            do {
                f = sh::cauchy(rng, mu_f, 0.1);  // Eq. (5)
            } while (f <= 0.0);
            f = std::min(f, 1.0);
            if (nfes < 0.6 * max_nfes && f > 0.7) f = 0.7;  // (J3)
            Index pbest = 0;
            do {
                pbest = m_sorted[static_cast<std::size_t>(rng.randint(m_p_num))];
            } while (nfes < 0.5 * max_nfes && pbest == i);  // (J4)
            // (J1): F_w weights the pbest difference only.
            const double fw = nfes < 0.2 * max_nfes ? 0.7 * f : (nfes < 0.4 * max_nfes ? 0.8 * f : 1.2 * f);
            sh::current_to_pbest_bin(rng, m_X, m_archive, i, pbest, fw, f, cr, m_U.col(i), ctx.lb, ctx.ub,
                                    m_p.bound_repair == Params::BoundRepair::random);
            m_F[static_cast<std::size_t>(i)] = f;
            m_CR[static_cast<std::size_t>(i)] = cr;
        }
        m_fitU.resize(static_cast<std::size_t>(N));
        ctx.ev.evaluate_batch(m_U, m_fitU);

        for (Index i = 0; i < N; ++i) {  // Eq. (3), as LSHADE
            const Fitness fu = m_fitU[static_cast<std::size_t>(i)];
            const Fitness fx = m_fit[static_cast<std::size_t>(i)];
            if (fu < fx) {
                const auto k = static_cast<std::size_t>(i);
                m_mem.record(m_F[k], m_CR[k], sh::improvement(fx, fu));
                m_archive.insert(m_X.col(i), rng);
            } else if (fx < fu) {
                continue;
            }
            m_X.col(i) = m_U.col(i);
            m_fit[static_cast<std::size_t>(i)] = fu;
        }
        m_mem.update(true);  // Eqs. (6)-(9) and (J5)

        const Index n_min = static_cast<Index>(m_p.N_min);
        const Index done = ctx.ev.nfev();
        const Index next = sh::next_size(N, m_n_init, n_min, done, m_max_nfes);  // Eq. (10)
        if (next < N) {
            sh::remove_worst(m_X, m_fit, N - next);
            m_archive.shrink(static_cast<Index>(static_cast<double>(next) * m_p.r_arc));
            const double frac = static_cast<double>(done) / max_nfes;
            if (m_p.p_schedule == Params::PSchedule::code)
                m_p_rate *= 1.0 - 0.5 * frac;  // the reference code: compounded at every reduction
            else
                m_p_rate = m_p.p_max - (m_p.p_max - m_p.p_min) * std::min(1.0, frac);  // (J7)
            m_p_num = std::max<Index>(2, static_cast<Index>(std::round(static_cast<double>(next) * m_p_rate)));
        }
    }

private:
    detail::shade::Plan plan(const Context& ctx) const {
        const auto n_min = static_cast<Index>(m_p.N_min);
        const bool own = m_p.init_pop == Params::InitPop::pop_size;
        return detail::shade::plan(name(), own ? "pop_size" : "r_Ninit",
                                   own ? ctx.N : reference_size(m_p.r_Ninit, ctx.D, n_min), n_min, m_p.r_arc, ctx.D,
                                   ctx.ev.options().max_evals, ctx.T);
    }

    Index m_n_init = 0;
    Index m_max_nfes = 0;
    Index m_p_num = 2;
    double m_p_rate = 0.25;
    detail::shade::Memory m_mem;
    detail::shade::Archive m_archive;
    Mat m_U;
    std::vector<Fitness> m_fitU;
    std::vector<double> m_F, m_CR;
    std::vector<Index> m_sorted;
};

}  // namespace miso
