// MISO: the multi-strategy improved Snake Optimizer, and its ablations DSO, LSO and BSO.
//
// Li, G., Cui, Y. & Su, J. A multi-strategy improved snake optimizer for three-dimensional UAV
// path planning and engineering problems (arXiv 2507.14043), section 3 and Algorithm 1.
//
// MISO = SO (so.hpp) with three strategies:
//  - DSO, first half (t < T/2): SO's steps scaled by the sine disturbance factor DF, Eqs. (14)-(18);
//  - LSO, second half: males jump from the food by a weighted Lévy flight, Eqs. (19)-(23);
//  - BSO, second half: females move from the food by weighted Brownian motion, Eqs. (24)-(26).
// No reference code exists. Every ambiguity of the paper is a named parameter whose default is
// argued in docs/algorithms/miso.md (e.g. the "Q > 0.6" of Algorithm 1 read as SO's Temp > 0.6,
// DF = (sin(2r) + 1)(1 - t/T) drawn once per iteration, Mantegna Lévy steps without the text's
// s = 0.01, all snakes moved).
// Evaluation, clipping and greedy selection follow SO's skeleton, so the budget is N(T+1).
#pragma once

#include "miso/algorithms/so.hpp"

#include <cmath>
#include <string>

namespace miso {

struct MISOParams : SOParams {
    enum class BranchTest { temp, q };
    enum class DfFormula { sin_2r, sin_2pi_r, half_sin_2pi_r };
    enum class DfGranularity { iteration, individual };
    enum class LevyGenerator { mantegna, uniform };
    enum class UpdateScope { all, leaders_only, leaders_and_so };
    // clang-format off
    double use_disturbance = 1;  ///< DSO: scale the first half's SO steps by DF (Eqs. 14-18)
    double use_levy = 1;         ///< LSO: males follow Eq. (19) in the second half
    double use_brownian = 1;     ///< BSO: females follow Eq. (24) in the second half
    double split = 0.5;          ///< first half: t < split·T (Algorithm 1: T/2)
    BranchTest branch_test = BranchTest::temp;  ///< "temp": Temp > 0.6 (SO code, Table 3); "q": Algorithm 1's literal Q > 0.6
    DfFormula df_formula = DfFormula::sin_2r;   ///< "sin_2r": (sin(2r)+1)(1-t/T); "sin_2pi_r": (sin(2πr)+1)(1-t/T); "half_sin_2pi_r": ((sin(2πr)+1)/2)(1-t/T)
    DfGranularity df_granularity = DfGranularity::iteration;  ///< "iteration": one DF per iteration; "individual": one per snake
    LevyGenerator levy_generator = LevyGenerator::mantegna;   ///< "mantegna": u ~ N(0,σ²), v ~ N(0,1); "uniform": u, v ~ U(0,1) (literal Eq. 22)
    double levy_beta = 1.5;      ///< η of Eqs. (22)-(23)
    double levy_s = 1.0;         ///< s of Eq. (22): 1 as MPA's levy(), whose RL = 0.05·levy Eq. (21) copies; the text's 0.01 is an option
    double levy_weight = 0.05;   ///< RL = 0.05·Levy(D), Eq. (21)
    double brownian_weight = 0.05;  ///< RB = 0.05·Randn(D), Eq. (25)
    UpdateScope update_scope = UpdateScope::all;  ///< "all": every male/female uses Eq. (19)/(24); "leaders_only": only the best male/female move; "leaders_and_so": leaders use Eqs. (19)/(24), the others SO's rules
    // clang-format on

    void check() const {
        SOParams::check();
        if (!(levy_beta > 0.0 && levy_beta < 2.0)) throw std::invalid_argument("levy_beta must be in (0, 2)");
    }

    static const detail::ParamTable<MISOParams>& table() {
        static const detail::ParamTable<MISOParams> t = [] {
            detail::ParamTable<MISOParams> p;
            SOParams::add_entries(p);
            p.add(&MISOParams::use_disturbance, "use_disturbance",
                     "DSO strategy: scale the first half's steps by DF (Eqs. 14-18); 0 or 1", 0, 1, true)
                .add(&MISOParams::use_levy, "use_levy", "LSO strategy: males use Eq. (19) in the second half; 0 or 1",
                     0, 1, true)
                .add(&MISOParams::use_brownian, "use_brownian",
                     "BSO strategy: females use Eq. (24) in the second half; 0 or 1", 0, 1, true)
                .add(&MISOParams::split, "split", "the first half is t < split*T (Algorithm 1: 0.5)", 0.0, 1.0)
                .add_choice(&MISOParams::branch_test, "branch_test",
                            "food-only branch test: 'temp' (Temp > 0.6, as SO and Table 3) or 'q' (Algorithm 1's "
                            "literal Q > 0.6, which makes Eq. (16) unreachable)",
                            {{"temp", BranchTest::temp}, {"q", BranchTest::q}})
                .add_choice(&MISOParams::df_formula, "df_formula",
                            "reading of Eq. (14): (sin(2r)+1)(1-t/T), (sin(2πr)+1)(1-t/T) or ((sin(2πr)+1)/2)(1-t/T)",
                            {{"sin_2r", DfFormula::sin_2r},
                             {"sin_2pi_r", DfFormula::sin_2pi_r},
                             {"half_sin_2pi_r", DfFormula::half_sin_2pi_r}})
                .add_choice(&MISOParams::df_granularity, "df_granularity",
                            "DF drawn once per iteration or once per individual",
                            {{"iteration", DfGranularity::iteration}, {"individual", DfGranularity::individual}})
                .add_choice(&MISOParams::levy_generator, "levy_generator",
                            "Eq. (22)'s u, v: Mantegna normals (AO/MPA codes) or the literal U(0,1)",
                            {{"mantegna", LevyGenerator::mantegna}, {"uniform", LevyGenerator::uniform}})
                .add(&MISOParams::levy_beta, "levy_beta", "Lévy index η of Eqs. (22)-(23)", 0.01, 1.99)
                .add(&MISOParams::levy_s, "levy_s",
                     "scale s of Eq. (22): 1 (MPA's levy(), fits the paper's tables) or the text's 0.01", 0.0, 1e6)
                .add(&MISOParams::levy_weight, "levy_weight", "RL weight of Eq. (21)", 0.0, 1e6)
                .add(&MISOParams::brownian_weight, "brownian_weight", "RB weight of Eq. (25)", 0.0, 1e6)
                .add_choice(&MISOParams::update_scope, "update_scope",
                            "who uses Eqs. (19)/(24) in the second half: every male/female, only the two leaders, "
                            "or the leaders with the others on SO's rules",
                            {{"all", UpdateScope::all},
                             {"leaders_only", UpdateScope::leaders_only},
                             {"leaders_and_so", UpdateScope::leaders_and_so}});
            return p;
        }();
        return t;
    }
};

/// The MISO family: MISO itself and, with strategies switched off, DSO, LSO and BSO.
class MultiStrategySnakeOptimizer final : public Algorithm<MultiStrategySnakeOptimizer, MISOParams> {
public:
    enum class Variant { miso, dso, lso, bso };

    explicit MultiStrategySnakeOptimizer(Variant v = Variant::miso) : Algorithm(defaults_for(v)), m_variant(v) {}

    std::string name() const override {
        switch (m_variant) {
            case Variant::dso: return "DSO";
            case Variant::lso: return "LSO";
            case Variant::bso: return "BSO";
            default: return "MISO";
        }
    }
    std::string summary() const override {
        switch (m_variant) {
            case Variant::dso: return "SO with the sine disturbance factor in the first half (ablation, Eqs. 14-18)";
            case Variant::lso: return "SO with Levy-flight males in the second half (ablation, Eqs. 19-23)";
            case Variant::bso: return "SO with Brownian females in the second half (ablation, Eqs. 24-26)";
            default: return "Multi-strategy improved Snake Optimizer (Li, Cui & Su): SO + DF + Levy + Brownian";
        }
    }

    static MISOParams defaults_for(Variant v) {
        MISOParams p;
        p.use_disturbance = (v == Variant::miso || v == Variant::dso) ? 1 : 0;
        p.use_levy = (v == Variant::miso || v == Variant::lso) ? 1 : 0;
        p.use_brownian = (v == Variant::miso || v == Variant::bso) ? 1 : 0;
        return p;
    }

    /// Disturbance factor of Eq. (14) for a draw r ~ U(0,1).
    static double disturbance_factor(const MISOParams& p, double r, Index t, Index T) {
        constexpr double pi = 3.14159265358979323846;
        const double decay = 1.0 - static_cast<double>(t) / static_cast<double>(T);
        switch (p.df_formula) {
            case MISOParams::DfFormula::sin_2pi_r: return (std::sin(2.0 * pi * r) + 1.0) * decay;
            case MISOParams::DfFormula::half_sin_2pi_r: return 0.5 * (std::sin(2.0 * pi * r) + 1.0) * decay;
            case MISOParams::DfFormula::sin_2r: break;
        }
        return (std::sin(2.0 * r) + 1.0) * decay;  // Eq. (14)
    }

    /// Nonlinear convergence factor of Eq. (20).
    static double convergence_factor(Index t, Index T) {
        constexpr double pi = 3.14159265358979323846;
        const double tau = static_cast<double>(t) / static_cast<double>(T);
        return std::cos(pi / 2.0 * tau) * std::pow(1.0 - tau, 2.0 * tau);  // Eq. (20)
    }

    /// One component of Levy(D), Eq. (22), without the weight of Eq. (21).
    double levy_step(Rng& rng) const {
        if (m_p.levy_generator == Params::LevyGenerator::mantegna)
            return m_p.levy_s * rng.mantegna(m_p.levy_beta, m_sigma);  // Eqs. (22)-(23)
        const double u = rng.uniform();
        const double v = rng.uniform();
        return m_p.levy_s * u * m_sigma / std::pow(std::abs(v), 1.0 / m_p.levy_beta);  // Eq. (22), literal
    }

    /// m_step = RL = levy_weight · Levy(D), Eq. (21): the same draws, in the same order, as D calls
    /// of levy_step, but all of a vector's normals are drawn before any step is formed.
    void levy_vector(Rng& rng) {
        const Index D = m_step.size();
        if (m_p.levy_generator != Params::LevyGenerator::mantegna) {
            for (Index j = 0; j < D; ++j) m_step[j] = m_p.levy_weight * levy_step(rng);
            return;
        }
        for (Index j = 0; j < D; ++j) {
            m_levy_u[j] = rng.normal() * m_sigma;  // Eq. (22): u ~ N(0, σ²), then v ~ N(0, 1)
            m_levy_v[j] = rng.normal();
        }
        for (Index j = 0; j < D; ++j)
            m_step[j] = m_p.levy_weight * (m_p.levy_s * Rng::mantegna_step(m_levy_u[j], m_levy_v[j], m_p.levy_beta));
    }

protected:
    void initialize(Context& ctx) override {
        m_sigma = Rng::mantegna_sigma(m_p.levy_beta);  // Eq. (23)
        m_step.resize(ctx.D);
        m_levy_u.resize(ctx.D);
        m_levy_v.resize(ctx.D);
        evaluated_random_population(ctx, m_X, m_fit);  // Eq. (1)
        m_s.init(ctx, m_X, m_fit);
    }

    void iterate(Context& ctx) override {
        const Index t = ctx.t, T = ctx.T;
        const bool first_half = static_cast<double>(t) < m_p.split * static_cast<double>(T);
        const bool on_q = m_p.branch_test == Params::BranchTest::q;
        if (first_half) {
            if (m_p.use_disturbance != 0) {
                if (m_p.df_granularity == Params::DfGranularity::iteration) {
                    const double df = disturbance_factor(m_p, ctx.rng.uniform(), t, T);  // Eq. (14)
                    m_s.so_moves(ctx, m_p, m_X, m_fit, true, true, on_q, [df] { return df; });  // Eqs. (15)-(18)
                } else {
                    Rng& rng = ctx.rng;
                    m_s.so_moves(ctx, m_p, m_X, m_fit, true, true, on_q,
                                 [&] { return disturbance_factor(m_p, rng.uniform(), t, T); });
                }
            } else {
                m_s.so_moves(ctx, m_p, m_X, m_fit, true, true, on_q, [] { return 1.0; });
            }
        } else {
            const bool levy = m_p.use_levy != 0, brown = m_p.use_brownian != 0;
            const bool everyone = m_p.update_scope == Params::UpdateScope::all;
            const bool leaders_and_so = m_p.update_scope == Params::UpdateScope::leaders_and_so;
            // The sexes without a new strategy keep SO's rules (the LSO/BSO ablations), as do
            // the non-leaders under "leaders_and_so".
            const bool so_males = !levy || leaders_and_so;
            const bool so_females = !brown || leaders_and_so;
            if (so_males || so_females) m_s.so_moves(ctx, m_p, m_X, m_fit, so_males, so_females, on_q, [] { return 1.0; });
            const double cf = convergence_factor(t, T);  // Eq. (20)
            const Index lead_m = detail::SnakeState::best_index(m_fit, 0, m_s.Nm);
            const Index lead_f = detail::SnakeState::best_index(m_fit, m_s.Nm, m_s.Nf);
            if (levy) {
                for (Index i = 0; i < m_s.Nm; ++i) {
                    if (!everyone && i != lead_m) continue;
                    levy_vector(ctx.rng);  // RL, Eq. (21)
                    // Eq. (19): X_food + CF·(RL ⊙ (RL ⊙ X_food − X_i)), the same RL in both factors.
                    m_s.Xnew.col(i) = m_s.food + cf * (m_step.array() * (m_step.array() * m_s.food.array() -
                                                                         m_X.col(i).array())).matrix();
                    m_s.moved[static_cast<std::size_t>(i)] = 1;
                }
            }
            if (brown) {
                for (Index i = m_s.Nm; i < m_s.N; ++i) {
                    if (!everyone && i != lead_f) continue;
                    for (Index j = 0; j < ctx.D; ++j)
                        m_step[j] = m_p.brownian_weight * ctx.rng.normal();  // RB, Eqs. (25)-(26): N(0,1) draws
                    // Eq. (24): X_food + CF·(RB ⊙ (RB ⊙ X_food − X_i)).
                    m_s.Xnew.col(i) = m_s.food + cf * (m_step.array() * (m_step.array() * m_s.food.array() -
                                                                         m_X.col(i).array())).matrix();
                    m_s.moved[static_cast<std::size_t>(i)] = 1;
                }
            }
        }
        m_s.select(ctx, m_X, m_fit);
    }

private:
    Variant m_variant;
    detail::SnakeState m_s;
    Vec m_step;
    Vec m_levy_u, m_levy_v;  ///< scratch: Mantegna's draws of one Levy(D) vector
    double m_sigma = 0.0;
};

}  // namespace miso
