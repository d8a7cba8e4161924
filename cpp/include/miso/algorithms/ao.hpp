// AO: the Aquila Optimizer.
//
// Abualigah, L., Yousri, D., Abd Elaziz, M., Ewees, A. A., Al-qaness, M. A. A. & Gandomi, A. H.
// (2021). Aquila Optimizer: A novel meta-heuristic optimization algorithm. Computers &
// Industrial Engineering 157, 107250. doi:10.1016/j.cie.2021.107250. Equation numbers are
// that paper's (the reference code's comments carry the same numbers).
//
// Follows the authors' MATLAB reference code (AO.m, version 1.0) (docs/algorithms/ao.md):
// every iteration first clips and re-evaluates the whole population and updates the best
// (N evaluations), then makes one candidate per eagle, evaluated at once and kept only if
// better (in place: later eagles see the updated population through X_R and the mean); the
// best is updated only at the next sweep. So a run costs 2·N·T evaluations. Eq. (3) uses the
// mean of the eagle's own coordinates, as in the code (option eq3_mean); the Lévy steps are
// Mantegna's without the paper's 0.01 factor, as in the code.
// Deliberate differences: candidates are clipped to the box before they are evaluated (the
// code evaluates them unclipped); the spiral constant U defaults to Table 3's 0.00565 (the
// code has 0.0265; option u); the re-evaluation sweep, which only repeats known values once
// every point is clipped, can be switched off (option reevaluate) for equal-evaluation studies.
#pragma once

#include "miso/core/optimizer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace miso {

struct AOParams {
    enum class Eq3Mean { individual, population };
    enum class Reevaluate { reference, off };
    // clang-format off
    double alpha = 0.1;    ///< exploitation adjustment α of Eq. (13)
    double delta = 0.1;    ///< exploitation adjustment δ of Eq. (13)
    double r1 = 10.0;      ///< initial spiral radius r1 of Eq. (11)
    double u = 0.00565;    ///< spiral radius growth U of Eq. (11) (Table 3; the code has 0.0265)
    double omega = 0.005;  ///< spiral angle decrement ω of Eq. (12)
    Eq3Mean eq3_mean = Eq3Mean::individual;      ///< "individual" (the code: mean of the eagle's coordinates), "population" (Eq. 4)
    Reevaluate reevaluate = Reevaluate::reference;  ///< "reference": re-evaluate the population every iteration; "off"
    // clang-format on

    void check() const {}

    static const detail::ParamTable<AOParams>& table() {
        static const detail::ParamTable<AOParams> t = [] {
            detail::ParamTable<AOParams> p;
            p.add(&AOParams::alpha, "alpha", "exploitation adjustment alpha of Eq. (13)", 0.0, 1e6)
                .add(&AOParams::delta, "delta", "exploitation adjustment delta of Eq. (13)", 0.0, 1e6)
                .add(&AOParams::r1, "r1", "initial spiral radius r1 of Eq. (11)", 0.0, 1e6)
                .add(&AOParams::u, "u", "spiral radius growth U of Eq. (11); Table 3 0.00565, the code 0.0265",
                     0.0, 1e6)
                .add(&AOParams::omega, "omega", "spiral angle decrement omega of Eq. (12)", 0.0, 1e6)
                .add_choice(&AOParams::eq3_mean, "eq3_mean",
                            "mean in Eq. (3): the eagle's own coordinates (reference code) or the population "
                            "mean of Eq. (4)",
                            {{"individual", Eq3Mean::individual}, {"population", Eq3Mean::population}})
                .add_choice(&AOParams::reevaluate, "reevaluate",
                            "re-evaluate the whole population at the start of every iteration (reference code, "
                            "2NT evaluations) or not (NT + N)",
                            {{"reference", Reevaluate::reference}, {"off", Reevaluate::off}});
            return p;
        }();
        return t;
    }
};

class AquilaOptimizer final : public Algorithm<AquilaOptimizer, AOParams> {
public:
    using Algorithm::Algorithm;
    std::string name() const override { return "AO"; }
    std::string summary() const override {
        return "Aquila Optimizer (Abualigah et al. 2021), faithful to the reference code (2NT evaluations)";
    }
    /// Reference: the sweep at the start of every iteration is the first evaluation, so
    /// initialize() evaluates nothing and an iteration costs 2N. Without the re-evaluation,
    /// initialize() evaluates the population once and an iteration costs N.
    Index initial_evals(Index n) const override { return reevaluating() ? 0 : n; }
    Index evals_per_iteration(Index n) const override { return reevaluating() ? 2 * n : n; }

protected:
    void initialize(Context& ctx) override {
        if (reevaluating()) {
            draw_population(ctx, m_X, m_fit);
        } else {
            evaluated_random_population(ctx, m_X, m_fit);
        }
        m_best = Vec::Zero(ctx.D);
        m_best_fit = Fitness{};
        m_sigma = Rng::mantegna_sigma(1.5);
        m_levy.resize(ctx.D);
        m_cand.resize(ctx.D);
        // The spiral of Eqs. (9)-(12) depends only on the dimension index.
        m_spiral.resize(ctx.D);
        for (Index j = 0; j < ctx.D; ++j) {
            const double D1 = static_cast<double>(j + 1);
            const double r = m_p.r1 + m_p.u * D1;                                   // Eq. (11)
            const double theta = -m_p.omega * D1 + 3.0 * 3.14159265358979323846 / 2.0;  // Eq. (12)
            const double x = r * std::sin(theta);                                    // Eq. (9)
            const double y = r * std::cos(theta);                                    // Eq. (10)
            m_spiral[j] = y - x;
        }
    }

    void iterate(Context& ctx) override {
        Rng& rng = ctx.rng;
        const Index N = ctx.N, D = ctx.D;
        const double t = static_cast<double>(ctx.t), T = static_cast<double>(ctx.T);

        if (reevaluating()) ctx.ev.evaluate_batch(m_X, m_fit);  // the code's clip + re-evaluation sweep
        for (Index i = 0; i < N; ++i)
            if (m_fit[static_cast<std::size_t>(i)] < m_best_fit) {
                m_best_fit = m_fit[static_cast<std::size_t>(i)];
                m_best = m_X.col(i);
            }

        // The code calls these G2 and G1; the formulas are the paper's G1 (Eq. 16) and G2 (Eq. 17).
        const double g = rng.uniform();
        const double G1 = 2.0 * g - 1.0;        // Eq. (16)
        const double G2 = 2.0 * (1.0 - t / T);  // Eq. (17)
        const double q = rng.uniform();
        const double qf_den = (1.0 - T) * (1.0 - T);
        // Eq. (15); with T = 1 the exponent is ±inf and 1^±inf = 1, which is what pow gives.
        const double QF = std::pow(t, (2.0 * q - 1.0) / qf_den);

        // Eqs. (4) and (13) use the mean of the partly updated population: the code recomputes
        // mean(X) for every eagle, after the earlier eagles' greedy replacements.
        const bool expanded = t <= (2.0 / 3.0) * T;
        for (Index i = 0; i < N; ++i) {
            const double r = rng.uniform();
            if (expanded) {
                if (r < 0.5) {
                    // Eq. (3): expanded exploration (high soar with a vertical stoop).
                    const double u1 = rng.uniform();
                    if (m_p.eq3_mean == Params::Eq3Mean::individual) {
                        const double own_mean = m_X.col(i).mean();
                        m_cand = (m_best * (1.0 - t / T)).array() + (own_mean - m_best.array()) * u1;
                    } else {
                        m_cand = m_best * (1.0 - t / T) + (m_X.rowwise().mean() - m_best) * u1;  // Eq. (4)
                    }
                } else {
                    // Eq. (5): narrowed exploration (contour flight with a short glide attack).
                    for (Index j = 0; j < D; ++j) m_levy[j] = rng.mantegna(1.5, m_sigma);  // Eq. (6)
                    const Index k = rng.randint(N);
                    const double u2 = rng.uniform();
                    m_cand = m_best.cwiseProduct(m_levy) + m_X.col(k) + m_spiral * u2;
                }
            } else {
                if (r < 0.5) {
                    // Eq. (13): expanded exploitation (low flight with a slow descent attack).
                    const double u3 = rng.uniform();
                    const double u4 = rng.uniform();
                    const Vec mean = m_X.rowwise().mean();
                    m_cand = ((m_best - mean) * m_p.alpha).array() - u3 +
                             ((ctx.ub - ctx.lb) * u4 + ctx.lb).array() * m_p.delta;
                } else {
                    // Eq. (14): narrowed exploitation (walk and grab the prey).
                    const double u5 = rng.uniform();
                    for (Index j = 0; j < D; ++j) m_levy[j] = rng.mantegna(1.5, m_sigma);
                    const double u6 = rng.uniform();
                    m_cand = (QF * m_best - G1 * m_X.col(i) * u5 - G2 * m_levy).array() + u6 * G1;
                }
            }
            const Fitness fc = ctx.ev.evaluate(m_cand);  // clipped in place, unlike the code
            if (fc < m_fit[static_cast<std::size_t>(i)]) {
                m_X.col(i) = m_cand;
                m_fit[static_cast<std::size_t>(i)] = fc;
            }
        }
    }

private:
    bool reevaluating() const { return m_p.reevaluate == Params::Reevaluate::reference; }

    Vec m_best, m_levy, m_cand, m_spiral;
    Fitness m_best_fit;
    double m_sigma = 0.0;
};

}  // namespace miso
