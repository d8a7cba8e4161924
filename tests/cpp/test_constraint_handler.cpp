// Constraint handling as an interface (core/constraint_handler.hpp): penalty and Deb's rules
// give the bits they gave as a switch inside the Evaluator, the ε-constraint method and the
// adaptive penalty follow their papers, and a handler registered from this file alone runs
// through make_optimizer(...)->run and miso::opt.
#include <doctest/doctest.h>

#include <miso/miso.hpp>
#include <miso/problems/engineering.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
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

namespace {

/// The accepted values as range_text prints them, read back: "[lo, hi]", "(lo, hi]", "[lo, inf)".
struct PrintedRange {
    double lo, hi;
    bool lo_open, hi_open;
    bool contains(double v) const {
        return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    }
};

PrintedRange read_range(const std::string& text) {
    REQUIRE(text.size() >= 5);
    const auto comma = text.find(", ");
    REQUIRE(comma != std::string::npos);
    const auto close = text.find_first_of(")]", comma);
    REQUIRE(close != std::string::npos);
    PrintedRange r{};
    r.lo_open = text[0] == '(';
    r.hi_open = text[close] == ')';
    r.lo = std::stod(text.substr(1, comma - 1));
    r.hi = std::stod(text.substr(comma + 2, close - comma - 2));
    return r;
}

bool handler_accepts(const std::string& handler, const std::string& param, double v) {
    try {
        miso::checked_constraint_handling(miso::ConstraintHandling(handler, {{param, v}}));
        return true;
    } catch (const std::invalid_argument&) {
        return false;
    }
}

}  // namespace

TEST_CASE("handler parameters: the tables, and every value accepted exactly when in its printed range") {
    const auto handlers = miso::constraint_handlers();
    REQUIRE(handlers.size() >= 4);
    auto find = [&](const std::string& n) -> const miso::ConstraintHandlerInfo& {
        for (const auto& h : handlers)
            if (h.name == n) return h;
        FAIL("no handler " << n);
        return handlers[0];
    };
    std::vector<std::string> names;
    for (const auto& p : find("epsilon").params) names.push_back(p.name);
    CHECK(names == std::vector<std::string>{"theta", "cp", "tc"});
    CHECK(find("epsilon").params[0].default_value == miso::EpsilonOptions{}.theta);
    CHECK(miso::detail::range_text(find("epsilon").params[0]) == "(0, 1]");
    CHECK(find("penalty").params[0].name == "penalty");
    CHECK(find("penalty").params[0].default_value == miso::defaults::penalty);
    CHECK(find("penalty").params[1].default_value == miso::defaults::penalty_power);
    CHECK(find("deb").params.empty());
    CHECK(miso::constraint_handler_names()[0] == handlers[0].name);

    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    int checked = 0;
    for (const auto& h : handlers)
        for (const auto& p : h.params) {
            const auto range = read_range(miso::detail::range_text(p));
            std::vector<double> probes = {nan, inf, -inf, 0.0, -1.0, 1.0, 0.5, 1e300, -1e300, p.default_value};
            for (double edge : {range.lo, range.hi})
                if (std::isfinite(edge))
                    for (double v : {edge, std::nextafter(edge, -inf), std::nextafter(edge, inf)}) probes.push_back(v);
            for (double v : probes) {
                INFO(h.name << "." << p.name << " = " << v << " printed " << miso::detail::range_text(p));
                CHECK(handler_accepts(h.name, p.name, v) == range.contains(v));
                ++checked;
            }
        }
    CHECK(checked > 50);

    CHECK_THROWS_WITH_AS(miso::checked_constraint_handling(miso::ConstraintHandling("epsilon", {{"thetta", 0.5}})),
                         "unknown parameter 'thetta' for constraint handler 'epsilon'; known parameters: theta, cp, tc",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(miso::checked_constraint_handling(miso::ConstraintHandling("deb", {{"theta", 0.5}})),
                         "unknown parameter 'theta' for constraint handler 'deb'; known parameters: (none)",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(miso::checked_constraint_handling(miso::ConstraintHandling("epsilon", {{"theta", nan}})),
                         "invalid value nan for parameter 'theta' of constraint handler 'epsilon': expected (0, 1]",
                         std::invalid_argument);
    CHECK_THROWS_AS(miso::checked_constraint_handling(miso::ConstraintHandling("epsilon", {{"cp", 1}, {"cp", 2}})),
                    std::invalid_argument);
    CHECK(miso::to_string(miso::ConstraintHandling("epsilon", {{"theta", 0.5}, {"cp", 3}})) ==
          "epsilon:theta=0.5,cp=3");

    // The values a run uses: given ones, defaults, and the run's penalty for the penalty handler.
    miso::ConstraintSettings s;
    s.penalty = 123.0;
    const auto v = miso::constraint_handler_values(miso::ConstraintHandling("epsilon", {{"cp", 2}}), s);
    CHECK(v == miso::ConstraintParams{{"theta", 0.2}, {"cp", 2.0}, {"tc", 0.2}});
    CHECK(miso::constraint_handler_values(miso::ConstraintHandling("penalty"), s) ==
          miso::ConstraintParams{{"penalty", 123.0}, {"penalty_power", 2.0}});
    CHECK(miso::constraint_handler_values(miso::ConstraintHandling("penalty", {{"penalty", 5.0}}), s)[0].second == 5.0);
}

TEST_CASE("handler parameters change the run; their defaults given explicitly do not") {
    const auto p = miso::make_engineering("speed_reducer");
    auto run = [&](const miso::ConstraintHandling& h, double penalty = miso::defaults::penalty) {
        miso::RunOptions o;
        o.pop_size = 20;
        o.max_iter = 60;
        o.seed = 7;
        o.constraint_handling = h;
        o.penalty = penalty;
        return miso::make_optimizer("MISO")->run(*p, o);
    };
    const auto eps = run(miso::ConstraintHandling::epsilon);
    const auto eps_same = run(miso::ConstraintHandling("epsilon", {{"theta", 0.2}, {"cp", 5.0}, {"tc", 0.2}}));
    CHECK(eps.f == eps_same.f);
    CHECK(eps.x == eps_same.x);
    const auto eps_wide = run(miso::ConstraintHandling("epsilon", {{"theta", 1.0}, {"tc", 0.9}}));
    CHECK(eps_wide.f != eps.f);

    const auto pen = run(miso::ConstraintHandling::penalty);
    CHECK(run(miso::ConstraintHandling("penalty", {{"penalty", miso::defaults::penalty}})).f == pen.f);
    // RunOptions::penalty is the handler's penalty when the handler does not give it; given, it wins.
    const auto weak = run(miso::ConstraintHandling("penalty", {{"penalty", 1e-3}}));
    CHECK(weak.f != pen.f);
    CHECK(run(miso::ConstraintHandling::penalty, 1e-3).f == weak.f);
    CHECK(run(miso::ConstraintHandling("penalty", {{"penalty", 1e-3}}), 1e9).f == weak.f);

    // Refused before the first evaluation.
    miso::RunOptions o;
    o.constraint_handling = miso::ConstraintHandling("epsilon", {{"theta", 1.5}});
    CHECK_THROWS_WITH_AS(miso::make_optimizer("MISO")->run(*p, o), doctest::Contains("'theta'"),
                         std::invalid_argument);
}

namespace {

/// A handler with a parameter, defined in this test file only: f + weight·v.
class WeightedToy final : public miso::ConstraintHandler {
public:
    explicit WeightedToy(const miso::ConstraintSettings& s) : ConstraintHandler(s), m_weight(s.param("weight")) {}
    miso::Fitness fitness(double f, const miso::Vec& g, double v) const override {
        (void)g;
        return miso::Fitness{f + m_weight * v, 0.0};
    }

private:
    double m_weight;
};

}  // namespace

TEST_CASE("a handler registered from outside declares parameters; miso::opt sets them") {
    miso::register_constraint_handler(miso::ConstraintHandlerInfo{
        "toy_weighted", "f + weight*v",
        {miso::ParamSpec{"weight", "the weight of v", 10.0, 0.0, 1e12, false, {}, true}},
        miso::detail::handler_factory<WeightedToy>()});
    const auto handlers = miso::constraint_handlers();
    const auto it = std::find_if(handlers.begin(), handlers.end(),
                                 [](const miso::ConstraintHandlerInfo& h) { return h.name == "toy_weighted"; });
    REQUIRE(it != handlers.end());
    CHECK(miso::detail::range_text(it->params.at(0)) == "(0, 1000000000000]");
    CHECK_THROWS_WITH_AS(miso::register_constraint_handler(miso::ConstraintHandlerInfo{
                             "toy_bad_default", "", {miso::ParamSpec{"w", "", -1.0, 0.0, 1.0, false, {}, false}},
                             miso::detail::handler_factory<WeightedToy>()}),
                         doctest::Contains("outside its range"), std::invalid_argument);

    const auto p = miso::make_engineering("spring");
    miso::RunOptions o;
    o.pop_size = 20;
    o.max_iter = 30;
    o.seed = 3;
    o.constraint_handling = miso::ConstraintHandling("toy_weighted", {{"weight", 1e6}});
    const auto heavy = miso::make_optimizer("GWO")->run(*p, o);
    o.constraint_handling = miso::ConstraintHandling("toy_weighted", {{"weight", 1e-6}});
    const auto light = miso::make_optimizer("GWO")->run(*p, o);
    CHECK(heavy.f != light.f);
    CHECK(light.violation > heavy.violation);
    o.constraint_handling = miso::ConstraintHandling("toy_weighted", {{"weight", 0.0}});
    CHECK_THROWS_WITH_AS(miso::make_optimizer("GWO")->run(*p, o),
                         "invalid value 0 for parameter 'weight' of constraint handler 'toy_weighted': expected "
                         "(0, 1000000000000]",
                         std::invalid_argument);

    miso::opt nl("MISO", 2);
    CHECK(nl.get_constraint_handling_param("penalty") == miso::defaults::penalty);
    nl.set_param("penalty", 7.0);
    CHECK(nl.get_constraint_handling_param("penalty") == 7.0);
    nl.set_constraint_handling("epsilon", {{"theta", 0.5}});
    CHECK(nl.get_constraint_handling() == "epsilon");
    CHECK(nl.get_constraint_handling_param("theta") == 0.5);
    CHECK(nl.get_constraint_handling_param("cp") == miso::EpsilonOptions{}.cp);
    CHECK_THROWS_AS(nl.get_constraint_handling_param("weight"), std::invalid_argument);
    CHECK_THROWS_WITH_AS(nl.set_constraint_handling("epsilon", {{"theta", 0.0}}),
                         doctest::Contains("parameter 'theta' of constraint handler 'epsilon'"), std::invalid_argument);
    CHECK(nl.get_constraint_handling_param("theta") == 0.5);  // a refused setting leaves the previous one
    nl.set_constraint_handling("toy_weighted", {{"weight", 2.0}});
    CHECK(nl.get_constraint_handling_param("weight") == 2.0);
}
