// Constraint handling as an interface (core/constraint_handler.hpp): penalty and Deb's rules
// give the bits they gave as a switch inside the Evaluator, the ε-constraint method and the
// adaptive penalty follow their papers, and a handler registered from this file alone runs
// through make_optimizer(...)->run and miso::opt.
#include <doctest/doctest.h>

#include <miso/miso.hpp>
#include <miso/problems/engineering.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace {

struct Pinned {
    const char* problem;
    const char* algorithm;
    int deb;     ///< 0 penalty, 1 deb
    int polish;  ///< 0 none, 1 LN_BOBYQA (the handler's penalised objective), 2 LN_COBYLA (native constraints)
    double f, violation;
    long long nfev;
};

// Results of N = 20, T = 60, seed 7, recorded before the constraint handling moved out of the
// Evaluator into handlers; every bit must stay.
const Pinned pinned[] = {
    {"spring", "MISO", 0, 0, 0x1.f9b48353a452cp-7, 0x0p+0, 1220},
    {"spring", "MISO", 0, 1, 0x1.9f0b7874b51acp-7, 0x0p+0, 1220},
    {"spring", "MISO", 0, 2, 0x1.9f03ac4f9f9fdp-7, 0x1p-51, 1220},
    {"spring", "MISO", 1, 0, 0x1.a91c7f875cbd9p-7, 0x0p+0, 1220},
    {"spring", "MISO", 1, 1, 0x1.f03f1b3924138p-7, 0x0p+0, 1220},
    {"spring", "MISO", 1, 2, 0x1.9f03ac4e0dc15p-7, 0x1.6223fp-32, 1220},
    {"spring", "GWO", 0, 0, 0x1.d0225481662a3p-7, 0x0p+0, 1200},
    {"spring", "GWO", 0, 1, 0x1.ab584491b3523p-7, 0x0p+0, 1200},
    {"spring", "GWO", 0, 2, 0x1.9f03ac4fc58a8p-7, 0x1.1ap-46, 1200},
    {"spring", "GWO", 1, 0, 0x1.f781eddcff661p-8, 0x1.d6c913767ad24p-2, 1200},
    {"spring", "GWO", 1, 1, 0x1.ae7e4e9a449e3p-7, 0x1.c8a064p-31, 1200},
    {"spring", "GWO", 1, 2, 0x1.9f03ac491dba1p-7, 0x1.eefba4p-31, 1200},
    {"welded_beam", "MISO", 0, 0, 0x1.e65576bdb7539p+0, 0x0p+0, 1220},
    {"welded_beam", "MISO", 0, 1, 0x1.f4976d4fea9f9p+0, 0x0p+0, 1220},
    {"welded_beam", "MISO", 0, 2, 0x1.ab93638f95a37p+0, 0x0p+0, 1220},
    {"welded_beam", "MISO", 1, 0, 0x1.2377f74f3f5efp+1, 0x0p+0, 1220},
    {"welded_beam", "MISO", 1, 1, 0x1.2967f365ba3dep+1, 0x1.9a982p-18, 1220},
    {"welded_beam", "MISO", 1, 2, 0x1.ab93638eba008p+0, 0x1.3a8ef600bp-17, 1220},
    {"welded_beam", "GWO", 0, 0, 0x1.b24dc8e79e5e7p+0, 0x0p+0, 1200},
    {"welded_beam", "GWO", 0, 1, 0x1.b3cee7e944a44p+0, 0x0p+0, 1200},
    {"welded_beam", "GWO", 0, 2, 0x1.ab93638f925a2p+0, 0x1.28p-49, 1192},
    {"welded_beam", "GWO", 1, 0, 0x1.a30a58fc1ea79p+2, 0x1.f9ebc62dc5bfcp-2, 1200},
    {"welded_beam", "GWO", 1, 1, 0x1.80aeaf467fca8p+2, 0x1.070e8cb9678ep-4, 1200},
    {"welded_beam", "GWO", 1, 2, 0x1.18966a9504b72p+1, 0x0p+0, 1200},
    {"speed_reducer", "MISO", 0, 0, 0x1.77478d246723p+11, 0x0p+0, 1220},
    {"speed_reducer", "MISO", 0, 1, 0x1.8086829392a89p+11, 0x0p+0, 1220},
    {"speed_reducer", "MISO", 0, 2, 0x1.76f41887aaf51p+11, 0x0p+0, 1220},
    {"speed_reducer", "MISO", 1, 0, 0x1.7835e46379721p+11, 0x0p+0, 1220},
    {"speed_reducer", "MISO", 1, 1, 0x1.79c25a9b3d5e4p+11, 0x0p+0, 1220},
    {"speed_reducer", "MISO", 1, 2, 0x1.7b29468ce2328p+11, 0x0p+0, 1220},
    {"speed_reducer", "GWO", 0, 0, 0x1.7d7991a3c2bbp+11, 0x0p+0, 1200},
    {"speed_reducer", "GWO", 0, 1, 0x1.78a8ebaa68d33p+11, 0x0p+0, 1200},
    {"speed_reducer", "GWO", 0, 2, 0x1.764d95438d078p+11, 0x0p+0, 1200},
    {"speed_reducer", "GWO", 1, 0, 0x1.0bf1aceeb8b14p+12, 0x1.79fd5318385cp-6, 1200},
    {"speed_reducer", "GWO", 1, 1, 0x1.82da2d9e32e0fp+11, 0x0p+0, 1200},
    {"speed_reducer", "GWO", 1, 2, 0x1.764d953935ebep+11, 0x1.28p-44, 1200},
};

}  // namespace

TEST_CASE("penalty and deb: the bits recorded before the handler interface") {
    for (const auto& c : pinned) {
        const auto p = miso::make_engineering(c.problem);
        miso::RunOptions o;
        o.pop_size = 20;
        o.max_iter = 60;
        o.seed = 7;
        o.constraint_handling = c.deb ? miso::ConstraintHandling::deb : miso::ConstraintHandling::penalty;
        o.polish = c.polish > 0;
        o.polish_method = c.polish == 1 ? "LN_BOBYQA" : "LN_COBYLA";
        const auto r = miso::make_optimizer(c.algorithm)->run(*p, o);
        INFO(c.problem << " " << c.algorithm << " deb=" << c.deb << " polish=" << c.polish);
        CHECK(r.f == c.f);
        CHECK(r.violation == c.violation);
        CHECK(r.nfev == c.nfev);
    }
}

TEST_CASE("the registry: built-in names, unknown names, duplicate names") {
    const auto names = miso::constraint_handler_names();
    REQUIRE(names.size() >= 4);
    CHECK(names[0] == "penalty");
    CHECK(names[1] == "deb");
    CHECK(names[2] == "epsilon");
    CHECK(names[3] == "adaptive");
    CHECK(miso::constraint_handling_from_string("epsilon") == miso::ConstraintHandling::epsilon);
    CHECK_THROWS_WITH_AS(miso::constraint_handling_from_string("lagrange"),
                         doctest::Contains("unknown constraint_handling 'lagrange'"), std::invalid_argument);
    CHECK_THROWS_AS(miso::register_constraint_handler("deb", miso::detail::handler_factory<miso::DebHandler>()),
                    std::invalid_argument);
    CHECK_THROWS_AS(miso::register_constraint_handler("", miso::detail::handler_factory<miso::DebHandler>()),
                    std::invalid_argument);
    CHECK_THROWS_AS(miso::register_constraint_handler("empty_factory", nullptr), std::invalid_argument);

    // An unknown name fails before the first evaluation.
    const auto p = miso::make_engineering("spring");
    miso::RunOptions o;
    o.constraint_handling = "lagrange";
    CHECK_THROWS_WITH_AS(miso::make_optimizer("MISO")->run(*p, o), doctest::Contains("'lagrange'"),
                         std::invalid_argument);
}

namespace {

/// A toy handler defined in this test file only: a linear (exact) penalty f + 1e6·v that also
/// counts what it is shown, to check the interface's contract.
struct ToyCounts {
    long long fitness_calls = 0;
    std::vector<miso::Index> ts;
    std::vector<miso::Index> Ts;
    std::vector<miso::Index> sizes;
};
ToyCounts toy_counts;

class LinearPenaltyToy final : public miso::ConstraintHandler {
public:
    using ConstraintHandler::ConstraintHandler;
    miso::Fitness fitness(double f, const miso::Vec& g, double v) const override {
        (void)g;
        ++toy_counts.fitness_calls;
        return miso::Fitness{f + 1e6 * v, 0.0};
    }
    bool observes_iterations() const override { return true; }
    void iteration(const miso::ConstraintIteration& it) override {
        toy_counts.ts.push_back(it.t);
        toy_counts.Ts.push_back(it.T);
        toy_counts.sizes.push_back(it.size());
        CHECK(it.v.size() == it.f.size());
        CHECK(it.g_plus.size() == it.f.size() * static_cast<std::size_t>(it.n_ineq));
    }
    bool polish_native_constraints() const override { return false; }
};

}  // namespace

TEST_CASE("a handler registered from outside the library runs through make_optimizer(...)->run") {
    miso::register_constraint_handler("toy_linear", [](const miso::ConstraintSettings& s) {
        return std::unique_ptr<miso::ConstraintHandler>(std::make_unique<LinearPenaltyToy>(s));
    });
    const auto names = miso::constraint_handler_names();
    CHECK(std::find(names.begin(), names.end(), "toy_linear") != names.end());

    const auto p = miso::make_engineering("spring");
    miso::RunOptions o;
    o.pop_size = 20;
    o.max_iter = 40;
    o.seed = 3;
    o.constraint_handling = "toy_linear";
    toy_counts = {};
    const auto r = miso::make_optimizer("MISO")->run(*p, o);
    CHECK(r.nfev == 20 * 41);
    CHECK(toy_counts.fitness_calls == r.nfev);
    REQUIRE(toy_counts.ts.size() == 41);
    for (miso::Index t = 0; t <= 40; ++t) {
        CHECK(toy_counts.ts[static_cast<std::size_t>(t)] == t);
        CHECK(toy_counts.Ts[static_cast<std::size_t>(t)] == 40);
        CHECK(toy_counts.sizes[static_cast<std::size_t>(t)] == 20);  // MISO: N evaluations per iteration
    }
    CHECK(r.violation < 1e-6);  // the exact penalty's minimum is feasible
    CHECK(r.f < 0.02);

    // The polish asks the handler: it refuses native constraints, so COBYLA minimises the
    // handler's polish objective (the record key f + λ·v) and the handler sees every point.
    o.polish = true;
    o.polish_method = "LN_COBYLA";
    toy_counts = {};
    const auto rp = miso::make_optimizer("MISO")->run(*p, o);
    CHECK(rp.polish_nfev > 0);
    CHECK(toy_counts.fitness_calls == rp.nfev);
    CHECK(rp.violation < 1e-6);
    CHECK(rp.f <= r.f);

    // miso::opt selects it the same way as the built-in ones, by name or by registry index.
    struct Disk {
        static double f(const std::vector<double>& x, std::vector<double>&, void*) { return x[0] * x[0] + x[1] * x[1]; }
        static double g(unsigned, const double* x, double*, void*) { return 0.6 - x[0]; }  // x0 >= 0.6
    };
    miso::opt nl("MISO", 2);
    nl.set_lower_bounds(-2.0);
    nl.set_upper_bounds(2.0);
    nl.set_min_objective(Disk::f, nullptr);
    nl.add_inequality_constraint(Disk::g, nullptr);
    nl.set_maxeval(3000);
    nl.set_constraint_handling("toy_linear");
    const auto index = static_cast<double>(std::find(names.begin(), names.end(), "toy_linear") - names.begin());
    CHECK(nl.get_param("constraint_handling", -1.0) == index);
    toy_counts = {};
    std::vector<double> x{1.0, 1.0};
    double fx = 0.0;
    nl.optimize(x, fx);
    CHECK(toy_counts.fitness_calls == nl.get_numevals());
    CHECK(fx == doctest::Approx(0.36).epsilon(1e-3));
    nl.set_param("constraint_handling", 0);
    CHECK(nl.get_constraint_handling() == "penalty");
    nl.set_param("constraint_handling", index);
    CHECK(nl.get_constraint_handling() == "toy_linear");
}

TEST_CASE("epsilon: the level schedule of Takahama & Sakai and ε level comparisons") {
    miso::ConstraintSettings s;
    s.n_ineq = 1;
    s.feasibility_tol = 1e-12;
    miso::EpsilonConstraintHandler h(s);
    const miso::Vec g = miso::Vec::Constant(1, 0.3);
    // Before ε(0) is known the level is 0: Deb's rules.
    CHECK(h.fitness(1.0, g, 0.3) == miso::Fitness{1.0, 0.3});

    // Initial population of 10: violations 0.0, 0.1, ..., 0.9 shuffled; θ·N = 2, so ε(0) is the
    // second smallest violation, 0.1.
    const std::vector<double> f(10, 1.0);
    const std::vector<double> v = {0.5, 0.9, 0.1, 0.0, 0.7, 0.3, 0.2, 0.8, 0.6, 0.4};
    const std::vector<double> gp = v;
    h.iteration(miso::ConstraintIteration{0, 100, 1, f, v, gp});
    CHECK(h.epsilon0() == 0.1);
    CHECK(h.epsilon() == 0.1);
    const std::vector<double> none;
    h.iteration(miso::ConstraintIteration{10, 100, 1, none, none, none});
    // T_c = 0.2·100 = 20: ε(10) = 0.1·(1 - 10/20)^5.
    CHECK(h.epsilon() == doctest::Approx(0.1 * std::pow(0.5, 5.0)));
    CHECK(h.epsilon0() == 0.1);  // ε(0) is fixed at t = 0

    // ε level comparison: both within ε compare by f; otherwise by v.
    const double e = h.epsilon();
    const miso::Fitness a = h.fitness(2.0, g, 0.5 * e), b = h.fitness(1.0, g, 0.9 * e), c = h.fitness(0.5, g, 2 * e);
    CHECK(b < a);  // both ε-feasible: f decides
    CHECK(a < c);  // c is not: it loses to any ε-feasible point despite its smaller f
    CHECK(h.fitness(0.5, g, 3 * e) > c);
    // The record order is Deb's, whatever ε is.
    CHECK(h.record_key(2.0, g, 0.5 * e, a) == miso::Fitness{2.0, 0.5 * e});

    h.iteration(miso::ConstraintIteration{20, 100, 1, none, none, none});
    CHECK(h.epsilon() == 0.0);  // from T_c on
    CHECK(h.level(0.1, 19, 100) > 0.0);
    CHECK(h.level(0.1, 25, 100) == 0.0);

    CHECK_THROWS_AS(miso::EpsilonConstraintHandler(s, miso::EpsilonOptions{0.0, 5.0, 0.2}), std::invalid_argument);
    CHECK_THROWS_AS(miso::EpsilonConstraintHandler(s, miso::EpsilonOptions{0.2, -1.0, 0.2}), std::invalid_argument);
    CHECK_THROWS_AS(miso::EpsilonConstraintHandler(s, miso::EpsilonOptions{0.2, 5.0, 0.0}), std::invalid_argument);
}

TEST_CASE("adaptive: the coefficients of Lemonge & Barbosa's APM") {
    miso::ConstraintSettings s;
    s.n_ineq = 2;
    miso::AdaptivePenaltyHandler h(s);
    const miso::Vec g = (miso::Vec(2) << 0.5, -1.0).finished();
    // No coefficients yet: infeasible points rank by Deb's rules.
    CHECK(h.fitness(3.0, g, 0.5) == miso::Fitness{3.0, 0.5});
    // Population: f = 1, 2, 3, 6 (<f> = 3); violations of g1: 0, 1, 0, 1 (<v1> = 0.5),
    // of g2: 0, 0, 2, 0 (<v2> = 0.5). k_j = |<f>|·<v_j>/Σ<v_l>² = 3·0.5/0.5 = 3.
    const std::vector<double> f = {1, 2, 3, 6};
    const std::vector<double> v = {0, 1, 2, 1};
    const std::vector<double> gp = {0, 0, 1, 0, 0, 2, 1, 0};
    h.iteration(miso::ConstraintIteration{0, 10, 2, f, v, gp});
    CHECK(h.average_objective() == 3.0);
    REQUIRE(h.coefficients().size() == 2);
    CHECK(h.coefficients()[0] == doctest::Approx(3.0));
    CHECK(h.coefficients()[1] == doctest::Approx(3.0));
    // Infeasible with f below <f>: F = <f> + Σ k_j v_j = 3 + 3·0.5.
    CHECK(h.fitness(1.0, g, 0.5).f == doctest::Approx(4.5));
    CHECK(h.fitness(1.0, g, 0.5).v == 0.0);
    // Infeasible with f above <f>: F = f + Σ k_j v_j.
    CHECK(h.fitness(5.0, g, 0.5).f == doctest::Approx(6.5));
    // Feasible: f itself.
    const miso::Vec gf = (miso::Vec(2) << -0.5, -1.0).finished();
    CHECK(h.fitness(1.0, gf, 0.0) == miso::Fitness{1.0, 0.0});
}

TEST_CASE("epsilon and adaptive run MISO to feasible points on the engineering problems") {
    for (const char* handling : {"epsilon", "adaptive"}) {
        for (const auto& name : miso::engineering_problem_names()) {
            const auto p = miso::make_engineering(name);
            miso::RunOptions o;
            o.pop_size = 30;
            o.max_iter = 200;
            o.seed = 1;
            o.constraint_handling = handling;
            o.feasibility_tol = p->feasibility_tolerance();
            const auto r = miso::make_optimizer("MISO")->run(*p, o);
            INFO(std::string(handling) << " " << name << " f " << r.f << " violation " << r.violation);
            CHECK(r.nfev == 30 * 201);
            CHECK(r.feasible);
            CHECK(r.violation == doctest::Approx(p->total_violation(r.x)));
            CHECK((r.f - *p->optimum()) / std::abs(*p->optimum()) < 0.5);
            // Same seed, same bits.
            const auto r2 = miso::make_optimizer("MISO")->run(*p, o);
            CHECK(r2.f == r.f);
        }
    }
}
