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

#include "miso/algorithms/detail/shade_algorithm.hpp"

#include <algorithm>
#include <cmath>
#include <string>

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
        detail::shade::check_common_params(*this);
        if (!(p_best_rate > 0.0 && p_best_rate <= 1.0))
            throw std::invalid_argument("p_best_rate must be in (0, 1], got " + detail::fmt_double(p_best_rate));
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
                     "x_pbest is drawn from the best max(2, round(p_best_rate * N)) individuals", 1e-6, 1.0);
            return detail::shade::add_memory_and_repair(p, "H, the number of entries of M_CR and M_F", 1.0);
        }();
        return t;
    }
};

class LSHADE final : public detail::shade::ShadeAlgorithm<LSHADE, LSHADEParams> {
public:
    using ShadeAlgorithm::ShadeAlgorithm;
    std::string name() const override { return "LSHADE"; }
    std::string summary() const override {
        return "L-SHADE (Tanabe & Fukunaga 2014, CEC 2014 winner), faithful to the authors' C++ code 1.0.1";
    }

private:
    friend class detail::shade::ShadeAlgorithm<LSHADE, LSHADEParams>;
    static constexpr bool average_memory_with_old = false;

    /// N_init = round(r_Ninit D) (at least N_min).
    Index reference_n_init(Index D) const {
        return std::max<Index>(static_cast<Index>(m_p.N_min),
                               static_cast<Index>(std::round(m_p.r_Ninit * static_cast<double>(D))));
    }
    std::string reference_n_init_text(Index D) const {
        return "N_init = round(r_Ninit * D) = round(" + detail::fmt_double(m_p.r_Ninit) + " * " + std::to_string(D) +
               ")";
    }
    double initial_p_rate() const { return m_p.p_best_rate; }
    double next_p_rate(double p, double) const { return p; }
    void memory_means(const detail::shade::Memory& m, Index r, double& mu_f, double& mu_cr) const {
        mu_f = m.MF[static_cast<std::size_t>(r)];
        mu_cr = m.MCR[static_cast<std::size_t>(r)];
    }
    void schedule(double, double, double&, double&) const {}
    bool pbest_may_be_self(double, double) const { return true; }
    double weighted_f(double f, double, double) const { return f; }
};

}  // namespace miso
