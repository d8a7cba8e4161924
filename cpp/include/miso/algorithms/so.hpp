// SO: the Snake Optimizer.
//
// Hashim, F. A. & Hussien, A. G. (2022). Snake Optimizer: A novel meta-heuristic optimization
// algorithm. Knowledge-Based Systems 242, 108320. doi:10.1016/j.knosys.2022.108320.
// Equations as numbered in section 2 of Li, Cui & Su (the MISO paper), Eqs. (1)-(13).
//
// Follows the authors' reference MATLAB code (SO.m, version 1.0), not the paper's prose, where
// they differ (docs/algorithms/so.md lists each point): the random partner and the sign of the
// exploration move are drawn per dimension; one fight/mate draw per iteration; eggs hatch
// only in mating iterations, with probability 1/2, at a point on the box diagonal (one scalar
// draw) and only replace the worst snake if they are better (greedy); every candidate is
// clipped, evaluated once and kept only if strictly better. Deliberate differences: the
// exploration step uses per-dimension bounds (the file uses dimension 1's: option
// exploration_bounds = "first_dimension"), and odd N pairs the extra male with the last
// female (the file fails for odd N).
//
// Box-bounded, single objective; constraints through the Evaluator. The ratios
// exp(-f_a / f_b) of Eqs. (7), (10), (12) assume f > 0 (true for CEC and engineering costs).
#pragma once

#include "miso/core/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace miso {

struct SOParams {
    enum class EggDraw { scalar, per_dimension };
    enum class ExplorationBounds { per_dimension, first_dimension };
    // clang-format off
    double c1 = 0.5;               ///< food quantity scale of Eq. (5)
    double c2 = 0.05;              ///< exploration step of Eq. (6)
    double c3 = 2.0;               ///< exploitation step of Eqs. (8), (9), (11)
    double q_threshold = 0.25;     ///< Q below this: exploration (no food)
    double temp_threshold = 0.6;   ///< Temp above this: move towards the food only
    double fight_threshold = 0.6;  ///< one U(0,1) draw per iteration above this: fight, else mate
    double egg_probability = 0.5;  ///< chance per mating iteration that eggs hatch, Eq. (13)
    EggDraw egg_draw = EggDraw::scalar;  ///< "scalar": one u for all coordinates (reference); "per_dimension"
    ExplorationBounds exploration_bounds = ExplorationBounds::per_dimension;  ///< Eq. (6)'s Xmin, Xmax: "per_dimension"; "first_dimension" (reference file: lb(1), ub(1))
    // clang-format on

    void check() const {
        if (!(c2 >= 0.0)) throw std::invalid_argument("c2 must be >= 0");
        if (!(c3 >= 0.0)) throw std::invalid_argument("c3 must be >= 0");
    }

    /// SO's entries, for SOParams and for parameter structs derived from it (MISO's).
    template <class P>
    static void add_entries(detail::ParamTable<P>& p) {
        p.add(&P::c1, "c1", "food quantity constant of Eq. (5), Q = c1 exp((t-T)/T)", 0.0, 1e6)
            .add(&P::c2, "c2", "exploration step constant of Eq. (6)", 0.0, 1e6)
            .add(&P::c3, "c3", "exploitation step constant of Eqs. (8), (9), (11)", 0.0, 1e6)
            .add(&P::q_threshold, "q_threshold", "food threshold: Q below it means exploration", 0.0, 1.0)
            .add(&P::temp_threshold, "temp_threshold",
                 "temperature threshold: Temp above it means moving towards the food", 0.0, 1.0)
            .add(&P::fight_threshold, "fight_threshold",
                 "a U(0,1) draw per iteration above it means fight mode, else mating", 0.0, 1.0)
            .add(&P::egg_probability, "egg_probability", "probability per mating iteration that eggs hatch (Eq. 13)",
                 0.0, 1.0)
            .add_choice(&P::egg_draw, "egg_draw",
                        "egg position: one scalar draw on the box diagonal (reference) or per dimension",
                        {{"scalar", EggDraw::scalar}, {"per_dimension", EggDraw::per_dimension}})
            .add_choice(&P::exploration_bounds, "exploration_bounds",
                        "Xmin, Xmax of the exploration step, Eq. (6): each coordinate's own bounds, or the first "
                        "dimension's for every coordinate (reference file)",
                        {{"per_dimension", ExplorationBounds::per_dimension},
                         {"first_dimension", ExplorationBounds::first_dimension}});
    }

    static const detail::ParamTable<SOParams>& table() {
        static const detail::ParamTable<SOParams> t = [] {
            detail::ParamTable<SOParams> p;
            add_entries(p);
            return p;
        }();
        return t;
    }
};

namespace detail {

inline constexpr double matlab_eps = 2.220446049250313e-16;

/// State and moves of the snake population, shared by SO and the MISO family. Males are the
/// columns [0, Nm) of the population, females [Nm, N).
class SnakeState {
public:
    Index N = 0, Nm = 0, Nf = 0;
    Mat Xnew;
    std::vector<Fitness> fit_new;
    Vec best_m, best_f, food;
    Fitness fbest_m, fbest_f;
    std::vector<char> moved;  ///< which columns of Xnew hold a candidate this iteration
    Vec ability;              ///< scratch: A of Eq. (7) for each partner
    std::vector<char> ability_known;  ///< scratch: which entries of `ability` this snake has computed

    void init(Context& ctx, const Mat& X, const std::vector<Fitness>& fit) {
        N = ctx.N;
        Nm = (N + 1) / 2;  // Eq. (2): round(N/2), halves rounded away from zero as in MATLAB
        Nf = N - Nm;       // Eq. (3)
        Xnew.resize(ctx.D, N);
        fit_new.assign(static_cast<std::size_t>(N), Fitness{});
        moved.assign(static_cast<std::size_t>(N), 0);
        update_group_bests(X, fit, true);
    }

    Index female(Index i) const { return Nm + i; }
    /// Mating partner (female index) of male i; with odd N the extra male pairs with the last female.
    Index partner_of_male(Index i) const { return Nm + std::min(i, Nf - 1); }

    static double temperature(Index t, Index T) {
        return std::exp(-static_cast<double>(t) / static_cast<double>(T));  // Eq. (4)
    }
    static double food_quantity(const SOParams& p, Index t, Index T) {
        const double q = p.c1 * std::exp(static_cast<double>(t - T) / static_cast<double>(T));  // Eq. (5)
        return std::min(q, 1.0);
    }

    enum class Phase { exploration, food, fight_or_mate };

    /// Which branch of SO (or of MISO's first half) iteration t of T takes.
    static Phase phase(const SOParams& p, Index t, Index T, bool q_branch_on_q) {
        const double Q = food_quantity(p, t, T);
        if (Q < p.q_threshold) return Phase::exploration;
        const bool hot = q_branch_on_q ? (Q > p.temp_threshold) : (temperature(t, T) > p.temp_threshold);
        return hot ? Phase::food : Phase::fight_or_mate;
    }

    /// The SO candidate moves (Eqs. 6-13) for the chosen sexes. `step_scale` multiplies every
    /// step term: 1 for SO, MISO's disturbance factor DF (Eq. 14) in Eqs. (15)-(18).
    /// `df_draw`, when set, draws a fresh factor per individual (MISO's per-individual option).
    template <class DfDraw>
    void so_moves(Context& ctx, const SOParams& p, const Mat& X, const std::vector<Fitness>& fit, bool males,
                  bool females, bool q_branch_on_q, DfDraw&& df_draw) {
        // MISO's Algorithm 1 literally tests Q > 0.6 here (option); SO tests the temperature.
        switch (phase(p, ctx.t, ctx.T, q_branch_on_q)) {
            case Phase::exploration:
                if (males) explore(ctx, p, X, fit, 0, Nm, df_draw);
                if (females) explore(ctx, p, X, fit, Nm, Nf, df_draw);
                return;
            case Phase::food:
                if (males) to_food(ctx, p, X, 0, Nm, df_draw);
                if (females) to_food(ctx, p, X, Nm, Nf, df_draw);
                return;
            case Phase::fight_or_mate:
                if (ctx.rng.uniform() > p.fight_threshold)
                    fight(ctx, p, X, fit, males, females, df_draw);
                else
                    mate(ctx, p, X, fit, males, females, df_draw);
                return;
        }
    }

    /// Evaluates the candidates in `moved`, keeps each only if strictly better, then updates
    /// the group bests and the food (synchronously, at the end of the iteration).
    void select(Context& ctx, Mat& X, std::vector<Fitness>& fit) {
        Index n_moved = 0;
        for (char m : moved) n_moved += m ? 1 : 0;
        if (n_moved == N) {
            ctx.ev.evaluate_batch(Xnew, fit_new);
        } else {
            for (Index i = 0; i < N; ++i)
                if (moved[static_cast<std::size_t>(i)]) fit_new[static_cast<std::size_t>(i)] = ctx.ev.evaluate(Xnew.col(i));
        }
        for (Index i = 0; i < N; ++i) {
            const auto ui = static_cast<std::size_t>(i);
            if (moved[ui] && fit_new[ui] < fit[ui]) {
                X.col(i) = Xnew.col(i);
                fit[ui] = fit_new[ui];
            }
            moved[ui] = 0;
        }
        update_group_bests(X, fit, false);
    }

    /// Index of the best snake of a group in the current population.
    static Index best_index(const std::vector<Fitness>& fit, Index first, Index count) {
        Index b = first;
        for (Index i = first + 1; i < first + count; ++i)
            if (fit[static_cast<std::size_t>(i)] < fit[static_cast<std::size_t>(b)]) b = i;
        return b;
    }

private:
    /// Exploration, Eq. (6) (Eq. (15) with DF), for the group [first, first + count): partner,
    /// sign and step drawn per dimension. The reference file scales every coordinate's step by
    /// dimension 1's range; this matters only when the bounds differ between coordinates
    /// (docs/algorithms/so.md).
    template <class DfDraw>
    void explore(Context& ctx, const SOParams& p, const Mat& X, const std::vector<Fitness>& fit, Index first,
                 Index count, DfDraw& df_draw) {
        Rng& rng = ctx.rng;
        const Vec& lb = ctx.lb;
        const Vec& ub = ctx.ub;
        const bool own_bounds = p.exploration_bounds == SOParams::ExplorationBounds::per_dimension;
        ability.resize(count);
        ability_known.resize(static_cast<std::size_t>(count));
        for (Index i = first; i < first + count; ++i) {
            const double df = df_draw();
            const double fi = fit[static_cast<std::size_t>(i)].f;
            // Eq. (7) once per (snake, partner), for the partners actually drawn: at most
            // min(D, count) exps per snake instead of count (count >> D at large N).
            std::fill(ability_known.begin(), ability_known.end(), char(0));
            for (Index j = 0; j < ctx.D; ++j) {
                const Index k = rng.randint(count);
                const Index r = first + k;
                const double s = rng.sign();
                if (!ability_known[static_cast<std::size_t>(k)]) {
                    ability[k] = std::exp(-fit[static_cast<std::size_t>(r)].f / (fi + matlab_eps));  // Eq. (7)
                    ability_known[static_cast<std::size_t>(k)] = 1;
                }
                const double A = ability[k];
                const double u = rng.uniform();
                const Index jb = own_bounds ? j : 0;
                Xnew(j, i) = X(j, r) + s * df * p.c2 * A * (lb[jb] + u * (ub[jb] - lb[jb]));  // Eq. (6)/(15)
            }
            moved[static_cast<std::size_t>(i)] = 1;
        }
    }

    /// Food present and hot: move around the food, Eq. (8) (Eq. (16) with DF).
    template <class DfDraw>
    void to_food(Context& ctx, const SOParams& p, const Mat& X, Index first, Index count, DfDraw& df_draw) {
        Rng& rng = ctx.rng;
        const double temp = temperature(ctx.t, ctx.T);
        for (Index i = first; i < first + count; ++i) {
            const double df = df_draw();
            const double s = rng.sign();
            for (Index j = 0; j < ctx.D; ++j) {
                const double u = rng.uniform();
                Xnew(j, i) = food[j] + s * df * p.c3 * temp * u * (food[j] - X(j, i));  // Eq. (8)/(16)
            }
            moved[static_cast<std::size_t>(i)] = 1;
        }
    }

    /// Fight mode, Eqs. (9)-(10) (Eq. (17) with DF): each sex fights towards the other's best.
    template <class DfDraw>
    void fight(Context& ctx, const SOParams& p, const Mat& X, const std::vector<Fitness>& fit, bool males,
               bool females, DfDraw& df_draw) {
        const double Q = food_quantity(p, ctx.t, ctx.T);
        Rng& rng = ctx.rng;
        auto fight_group = [&](Index first, Index count, const Vec& rival, const Fitness& frival) {
            for (Index i = first; i < first + count; ++i) {
                const double df = df_draw();
                const double F = std::exp(-frival.f / (fit[static_cast<std::size_t>(i)].f + matlab_eps));  // Eq. (10)
                for (Index j = 0; j < ctx.D; ++j) {
                    const double u = rng.uniform();
                    // Eq. (9) prints X_f(t+1) on the right-hand side of the female update: a typo for X_f(t).
                    Xnew(j, i) = X(j, i) + df * p.c3 * F * u * (Q * rival[j] - X(j, i));  // Eq. (9)/(17)
                }
                moved[static_cast<std::size_t>(i)] = 1;
            }
        };
        if (males) fight_group(0, Nm, best_f, fbest_f);
        if (females) fight_group(Nm, Nf, best_m, fbest_m);
    }

    /// Mating mode, Eqs. (11)-(12) (Eq. (18) with DF), from the pre-update positions, then egg
    /// hatching, Eq. (13): one coin per mating iteration; the worst snake's candidate becomes a
    /// random point (greedy selection decides whether it replaces the snake).
    template <class DfDraw>
    void mate(Context& ctx, const SOParams& p, const Mat& X, const std::vector<Fitness>& fit, bool males,
              bool females, DfDraw& df_draw) {
        const double Q = food_quantity(p, ctx.t, ctx.T);
        Rng& rng = ctx.rng;
        // Snake w moves relative to its partner k, with M = exp(-f_k / (f_w + eps)) of Eq. (12).
        auto mate_one = [&](Index w, Index k, double M) {
            const double df = df_draw();
            for (Index j = 0; j < ctx.D; ++j) {
                const double u = rng.uniform();
                Xnew(j, w) = X(j, w) + df * p.c3 * u * M * (Q * X(j, k) - X(j, w));  // Eq. (11)/(18)
            }
            moved[static_cast<std::size_t>(w)] = 1;
        };
        if (males)
            for (Index i = 0; i < Nm; ++i) {
                const Index k = partner_of_male(i);
                mate_one(i, k, std::exp(-fit[static_cast<std::size_t>(k)].f /
                                        (fit[static_cast<std::size_t>(i)].f + matlab_eps)));  // Eq. (12)
            }
        if (females)
            for (Index i = 0; i < Nf; ++i) {
                const Index w = female(i);
                mate_one(w, i, std::exp(-fit[static_cast<std::size_t>(i)].f /
                                        (fit[static_cast<std::size_t>(w)].f + matlab_eps)));  // Eq. (12)
            }
        if (rng.uniform() < p.egg_probability) {
            if (males) hatch(ctx, p, fit, 0, Nm);
            if (females) hatch(ctx, p, fit, Nm, Nf);
        }
    }

    void hatch(Context& ctx, const SOParams& p, const std::vector<Fitness>& fit, Index first, Index count) {
        Index worst = first;
        for (Index i = first + 1; i < first + count; ++i)
            if (fit[static_cast<std::size_t>(i)] > fit[static_cast<std::size_t>(worst)]) worst = i;
        if (p.egg_draw == SOParams::EggDraw::scalar) {
            const double u = ctx.rng.uniform();
            for (Index j = 0; j < ctx.D; ++j) Xnew(j, worst) = ctx.lb[j] + u * (ctx.ub[j] - ctx.lb[j]);  // Eq. (13)
        } else {
            for (Index j = 0; j < ctx.D; ++j) {
                const double u = ctx.rng.uniform();
                Xnew(j, worst) = ctx.lb[j] + u * (ctx.ub[j] - ctx.lb[j]);  // Eq. (13), per dimension
            }
        }
        moved[static_cast<std::size_t>(worst)] = 1;
    }

    void update_group_bests(const Mat& X, const std::vector<Fitness>& fit, bool first) {
        const Index bm = best_index(fit, 0, Nm);
        if (first || fit[static_cast<std::size_t>(bm)] < fbest_m) {
            fbest_m = fit[static_cast<std::size_t>(bm)];
            best_m = X.col(bm);
        }
        if (Nf > 0) {
            const Index bf = best_index(fit, Nm, Nf);
            if (first || fit[static_cast<std::size_t>(bf)] < fbest_f) {
                fbest_f = fit[static_cast<std::size_t>(bf)];
                best_f = X.col(bf);
            }
        }
        // The reference gives a tie to the female.
        food = (fbest_m < fbest_f) ? best_m : best_f;
    }
};

}  // namespace detail

class SnakeOptimizer final : public Algorithm<SnakeOptimizer, SOParams> {
public:
    using Algorithm::Algorithm;
    std::string name() const override { return "SO"; }
    std::string summary() const override {
        return "Snake Optimizer (Hashim & Hussien 2022), faithful to the authors' reference code";
    }

protected:
    void initialize(Context& ctx) override {
        evaluated_random_population(ctx, m_X, m_fit);  // Eq. (1)
        m_s.init(ctx, m_X, m_fit);
    }
    void iterate(Context& ctx) override {
        m_s.so_moves(ctx, m_p, m_X, m_fit, true, true, false, [] { return 1.0; });
        m_s.select(ctx, m_X, m_fit);
    }

private:
    detail::SnakeState m_s;
};

}  // namespace miso
