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

#include "miso/algorithms/detail/shade_algorithm.hpp"

#include <algorithm>
#include <cmath>
#include <string>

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
        detail::shade::check_common_params(*this);
        if (!(p_max > 0.0 && p_max <= 1.0))
            throw std::invalid_argument("p_max must be in (0, 1], got " + detail::fmt_double(p_max));
        if (!(p_min > 0.0 && p_min <= p_max))
            throw std::invalid_argument("p_min must be in (0, p_max], got " + detail::fmt_double(p_min));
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
                            {{"linear", PSchedule::linear}, {"code", PSchedule::code}});
            return detail::shade::add_memory_and_repair(p, "H; the last entry is read as M_F = M_CR = 0.9", 2.0);
        }();
        return t;
    }
};

class JSO final : public detail::shade::ShadeAlgorithm<JSO, JSOParams> {
public:
    using ShadeAlgorithm::ShadeAlgorithm;
    std::string name() const override { return "jSO"; }
    std::string summary() const override {
        return "jSO (Brest, Maucec & Boskovic 2017, CEC 2017), faithful to the authors' C++ code";
    }

    /// N_init = round(r ln(D) sqrt(D)) (at least N_min: it is 0 at D = 1).
    static Index reference_size(double r, Index D, Index n_min) {
        const double d = static_cast<double>(D);
        return std::max<Index>(n_min, static_cast<Index>(std::round(r * std::log(d) * std::sqrt(d))));
    }

private:
    friend class detail::shade::ShadeAlgorithm<JSO, JSOParams>;
    static constexpr bool average_memory_with_old = true;  // (J5)

    Index reference_n_init(Index D) const { return reference_size(m_p.r_Ninit, D, static_cast<Index>(m_p.N_min)); }
    std::string reference_n_init_text(Index D) const {
        return "N_init = round(r_Ninit * ln(D) * sqrt(D)) with r_Ninit = " + detail::fmt_double(m_p.r_Ninit) +
               ", D = " + std::to_string(D);
    }
    double initial_p_rate() const { return m_p.p_max; }
    double next_p_rate(double p, double frac) const {
        if (m_p.p_schedule == Params::PSchedule::code) return p * (1.0 - 0.5 * frac);  // compounded at every reduction
        return m_p.p_max - (m_p.p_max - m_p.p_min) * std::min(1.0, frac);              // (J7)
    }
    /// (J6): the last entry is read as 0.9, 0.9.
    void memory_means(const detail::shade::Memory& m, Index r, double& mu_f, double& mu_cr) const {
        const bool fixed = r == static_cast<Index>(m.MF.size()) - 1;
        mu_f = fixed ? 0.9 : m.MF[static_cast<std::size_t>(r)];
        mu_cr = fixed ? 0.9 : m.MCR[static_cast<std::size_t>(r)];
    }
    void schedule(double nfes, double max_nfes, double& f, double& cr) const {
        if (nfes < 0.25 * max_nfes && cr < 0.7) cr = 0.7;  // (J2)
        if (nfes < 0.5 * max_nfes && cr < 0.6) cr = 0.6;   // (J2)
        if (nfes < 0.6 * max_nfes && f > 0.7) f = 0.7;     // (J3)
    }
    bool pbest_may_be_self(double nfes, double max_nfes) const { return !(nfes < 0.5 * max_nfes); }  // (J4)
    /// (J1): F_w weights the pbest difference only.
    double weighted_f(double f, double nfes, double max_nfes) const {
        return nfes < 0.2 * max_nfes ? 0.7 * f : (nfes < 0.4 * max_nfes ? 0.8 * f : 1.2 * f);
    }
};

}  // namespace miso
