// The contract every registered algorithm must keep (runs for every name in the registry).
#include <doctest/doctest.h>
#include <miso/miso.hpp>

#include <atomic>
#include <cmath>
#include <string>
#include <vector>

using namespace miso;

namespace {

/// A shifted sphere with heterogeneous bounds that records whether every point was inside.
class CheckedSphere final : public Problem {
public:
    explicit CheckedSphere(Index d) : m_lower(d), m_upper(d), m_shift(d) {
        for (Index i = 0; i < d; ++i) {
            m_lower[i] = -10.0 - static_cast<double>(i);
            m_upper[i] = 5.0 + 2.0 * static_cast<double>(i);
            m_shift[i] = 0.37 * static_cast<double>(i) - 1.1;
        }
    }
    Index dim() const override { return m_lower.size(); }
    const Vec& lower() const override { return m_lower; }
    const Vec& upper() const override { return m_upper; }
    double evaluate(const Eigen::Ref<const Vec>& x) const override {
        ++calls;
        for (Index i = 0; i < x.size(); ++i)
            if (!(x[i] >= m_lower[i] && x[i] <= m_upper[i])) outside = true;
        return 1.0 + (x - m_shift).squaredNorm();  // > 0, as SO's ratios assume
    }
    bool thread_safe() const override { return false; }
    mutable long calls = 0;
    mutable bool outside = false;

private:
    Vec m_lower, m_upper, m_shift;
};

/// Algorithms whose population size is their own (set from D and shrunk over the budget, as their
/// reference codes do) rather than pop_size: the contract checks it is consistent instead.
bool own_population_size(const std::string& name) { return name == "LSHADE" || name == "jSO"; }

/// NLopt's own methods run NLopt's code: the contract checks how they are run (budget, seeds,
/// history, stops), not how well NLopt searches.
bool runs_nlopt_code(const std::string& name) { return name.rfind("nlopt:", 0) == 0; }

std::vector<std::string> all_names() {
    std::vector<std::string> names;
    for (const auto& a : algorithms()) names.push_back(a.name);
    return names;
}

}  // namespace

TEST_CASE("contract: determinism, budget, bounds, improvement, stopval") {
    for (const auto& name : all_names()) {
        CAPTURE(name);
        CheckedSphere p(7);
        RunOptions o;
        o.pop_size = 20;
        o.max_iter = 60;
        o.seed = 12345;

        auto a = make_optimizer(name)->run(p, o);
        auto b = make_optimizer(name)->run(p, o);
        SUBCASE("same seed, same result and history") {
            CHECK(a.f == b.f);
            CHECK(a.x == b.x);
            CHECK(a.nfev == b.nfev);
            CHECK(a.history.best == b.history.best);
            CHECK(a.history.nfev == b.history.nfev);
            CHECK(a.seed == 12345u);
        }
        SUBCASE("another seed, another result (the same one for a method that draws no random numbers)") {
            o.seed = 999;
            auto c = make_optimizer(name)->run(p, o);
            if (make_optimizer(name)->randomized())
                CHECK(c.x != a.x);
            else
                CHECK(c.x == a.x);
        }
        SUBCASE("points inside the bounds, nfev counted, best-so-far monotone") {
            CHECK_FALSE(p.outside);
            CHECK(p.calls == a.nfev + b.nfev);
            CHECK(a.history.best.size() == static_cast<std::size_t>(a.nit + 1));
            for (std::size_t t = 1; t < a.history.best.size(); ++t) CHECK(a.history.best[t] <= a.history.best[t - 1]);
            CHECK(a.history.best.back() == a.f);
            CHECK(a.status == Status::success);
        }
        SUBCASE("improves on a shifted sphere") {
            CHECK(a.f < 0.5 * a.history.best.front());
            if (runs_nlopt_code(name)) return;
            RunOptions ol = o;
            ol.max_iter = 400;
            auto longer = make_optimizer(name)->run(p, ol);
            CHECK(longer.f < 1.0 + 1.0);  // within distance 1 of the optimum
        }
        SUBCASE("strict budget") {
            for (Index budget : {Index(1), Index(19), Index(20), Index(77), Index(333)}) {
                CAPTURE(budget);
                RunOptions ob = o;
                ob.max_evals = budget;
                CheckedSphere q(7);
                if (budget < make_optimizer(name)->min_evals(o.pop_size, q.dim())) {
                    // below the initial population: refused (see "max_evals rule")
                    CHECK_THROWS_AS(make_optimizer(name)->run(q, ob), std::invalid_argument);
                    CHECK(q.calls == 0);
                    continue;
                }
                auto r = make_optimizer(name)->run(q, ob);
                CHECK(r.nfev <= budget);
                CHECK(q.calls == r.nfev);
                if (r.status == Status::maxeval_reached) CHECK(r.nfev == budget);
                CHECK(r.x.size() == 7);
                CHECK(std::isfinite(r.f));
                CHECK(r.history.best.back() == r.f);
            }
        }
        SUBCASE("budget only: the schedule follows max_evals and spends it") {
            RunOptions ob = o;
            ob.max_iter = 0;
            ob.max_evals = 2000;
            auto r = make_optimizer(name)->run(p, ob);
            CHECK(r.nfev <= 2000);
            if (r.status == Status::maxeval_reached) CHECK(r.nfev == 2000);
            // Algorithms with a random cost per iteration (HHO) plan with their average cost.
            CHECK(r.nfev >= 1600);
        }
        SUBCASE("stopval") {
            RunOptions os = o;
            os.stopval = 50.0;
            auto r = make_optimizer(name)->run(p, os);
            CHECK(r.status == Status::stopval_reached);
            CHECK(r.f <= 50.0);
            CHECK(r.nfev < a.nfev);
        }
        SUBCASE("callback stops the run") {
            RunOptions oc = o;
            int calls = 0;
            oc.callback = [&](const IterationState& s) {
                ++calls;
                if (own_population_size(name))
                    CHECK(s.population.cols() == static_cast<Index>(s.fitness.size()));
                else
                    CHECK(s.population.cols() == 20);
                return s.nit == 3;
            };
            auto r = make_optimizer(name)->run(p, oc);
            CHECK(calls == 3);
            CHECK(r.nit == 3);
            CHECK(r.status == Status::forced_stop);
        }
        SUBCASE("force_stop flag") {
            std::atomic<bool> flag{true};
            RunOptions of = o;
            of.force_stop = &flag;
            auto r = make_optimizer(name)->run(p, of);
            CHECK(r.status == Status::forced_stop);
            CHECK(r.nfev == 0);
        }
        SUBCASE("an exception from the objective propagates and the best point is kept") {
            long count = 0;
            FunctionProblem thrower(
                [&](const Eigen::Ref<const Vec>& x) {
                    if (++count > 45) throw std::runtime_error("objective failed");
                    return 1.0 + x.squaredNorm();
                },
                Vec::Constant(3, -2.0), Vec::Constant(3, 2.0), "thrower", false);
            Result r;
            CHECK_THROWS_WITH_AS(make_optimizer(name)->run_into(thrower, o, r), "objective failed", std::runtime_error);
            CHECK(r.nfev == 45);
            CHECK(r.x.size() == 3);
            CHECK(std::isfinite(r.f));
        }
        SUBCASE("diagnostics and positions have one entry per recorded iteration") {
            RunOptions od = o;
            od.max_iter = 10;
            od.record_diagnostics = true;
            od.record_positions = true;
            auto r = make_optimizer(name)->run(p, od);
            CHECK(r.history.diversity.size() == 11);
            CHECK(r.history.inertia.size() == 11);
            CHECK(r.history.exploration.size() == 11);
            CHECK(r.history.positions.size() == 11);
            if (own_population_size(name))
                CHECK(r.history.positions[3].cols() ==
                      static_cast<Index>(r.history.population_fitness[3].size()));
            else
                CHECK(r.history.positions[3].cols() == 20);
            double max_expl = 0;
            for (double e : r.history.exploration) max_expl = std::max(max_expl, e);
            CHECK(max_expl == doctest::Approx(100.0));
        }
    }
}

TEST_CASE("contract: bad inputs raise std::invalid_argument naming the value") {
    for (const auto& name : all_names()) {
        CAPTURE(name);
        auto opt = make_optimizer(name);
        RunOptions o;
        auto sphere = [](const Eigen::Ref<const Vec>& x) { return x.squaredNorm(); };
        CHECK_THROWS_WITH_AS(FunctionProblem(sphere, Vec::Constant(2, 1.0), Vec::Constant(2, -1.0)),
                             doctest::Contains("lower bound 0 (1) > upper bound (-1)"), std::invalid_argument);
        CHECK_THROWS_WITH_AS(FunctionProblem(sphere, Vec::Constant(2, -1.0), Vec::Constant(3, 1.0)),
                             doctest::Contains("bounds length mismatch"), std::invalid_argument);
        Vec nan_lo = Vec::Constant(2, -1.0);
        nan_lo[1] = std::nan("");
        CHECK_THROWS_WITH_AS(FunctionProblem(sphere, nan_lo, Vec::Constant(2, 1.0)),
                             doctest::Contains("lower bound 1 is not finite"), std::invalid_argument);
        Vec inf_hi = Vec::Constant(2, 1.0);
        inf_hi[0] = inf;
        CHECK_THROWS_WITH_AS(FunctionProblem(sphere, Vec::Constant(2, -1.0), inf_hi),
                             doctest::Contains("upper bound 0 is not finite"), std::invalid_argument);
        CHECK_THROWS_WITH_AS(FunctionProblem(sphere, Vec(), Vec()), doctest::Contains("dimension must be >= 1"),
                             std::invalid_argument);

        FunctionProblem ok(sphere, Vec::Constant(2, -1.0), Vec::Constant(2, 1.0));
        RunOptions small = o;
        small.pop_size = 1;
        CHECK_THROWS_WITH_AS(opt->run(ok, small), doctest::Contains("pop_size 1 is too small"), std::invalid_argument);
        RunOptions neg = o;
        neg.max_evals = -5;
        CHECK_THROWS_WITH_AS(opt->run(ok, neg), doctest::Contains("max_evals must be an integer in [0, 1000000000000], got -5"),
                             std::invalid_argument);
        RunOptions none = o;
        none.max_iter = 0;
        CHECK_THROWS_WITH_AS(opt->run(ok, none), doctest::Contains("no stopping rule"), std::invalid_argument);
        CHECK_THROWS_WITH_AS(opt->set_param("no_such_parameter", 1.0),
                             doctest::Contains("unknown parameter 'no_such_parameter'"), std::invalid_argument);
        RunOptions bad_init = o;
        bad_init.init = Mat::Zero(3, 1);
        CHECK_THROWS_WITH_AS(opt->run(ok, bad_init), doctest::Contains("init has 3 coordinates"),
                             std::invalid_argument);
    }
    CHECK_THROWS_WITH_AS(make_optimizer("NOPE"), doctest::Contains("unknown method 'NOPE'; available: MISO"),
                         std::invalid_argument);
    CHECK(make_optimizer("miso")->name() == "MISO");
    CHECK(make_optimizer("So")->name() == "SO");
}

TEST_CASE("contract: initial individuals are used and polish stays in the budget") {
    for (const auto& name : all_names()) {
        CAPTURE(name);
        CheckedSphere p(4);
        RunOptions o;
        o.pop_size = 10;
        o.max_iter = 20;
        o.seed = 7;
        // The optimum itself as an initial individual: the result can only be the optimum.
        o.init = Mat(4, 1);
        for (Index i = 0; i < 4; ++i) o.init(i, 0) = 0.37 * static_cast<double>(i) - 1.1;
        auto r = make_optimizer(name)->run(p, o);
        CHECK(r.f == doctest::Approx(1.0).epsilon(1e-15));

        RunOptions op;
        op.pop_size = 10;
        op.max_evals = 1000;
        op.max_iter = 0;
        op.polish = true;
        op.seed = 3;
        CheckedSphere q(4);
        auto rp = make_optimizer(name)->run(q, op);
        CHECK(rp.nfev <= 1000);
        CHECK(rp.polish_nfev > 0);
        CHECK(q.calls == rp.nfev);
        CHECK_FALSE(q.outside);
        CHECK(rp.f < 1.0 + 1e-6);
    }
}

TEST_CASE("contract: max_evals rule: with max_iter = 0 a run spends exactly its budget") {
    for (const auto& name : all_names()) {
        CAPTURE(name);
        const Index need = make_optimizer(name)->min_evals(20, 5);  // the method's real initial population
        for (Index budget : {need, need + 1, need + 57, Index(997), Index(2000), Index(5003)}) {
            CAPTURE(budget);
            CheckedSphere p(5);
            RunOptions o;
            o.pop_size = 20;
            o.max_iter = 0;
            o.max_evals = budget;
            o.seed = 4;
            const auto r = make_optimizer(name)->run(p, o);
            CHECK(r.nfev == budget);
            CHECK(p.calls == budget);
            CHECK(r.status == Status::maxeval_reached);
            CHECK(r.history.nfev.back() == budget);
            CHECK(r.history.nfev.size() == static_cast<std::size_t>(r.nit + 1));
            CHECK(std::isfinite(r.f));
        }
        // With the polish, the population phase and the polish share the budget and never exceed it.
        CheckedSphere q(5);
        RunOptions op;
        op.pop_size = 20;
        op.max_iter = 0;
        op.max_evals = 997;
        op.polish = true;
        const auto rp = make_optimizer(name)->run(q, op);
        CHECK(rp.nfev <= 997);
        CHECK(q.calls == rp.nfev);
        CHECK(rp.polish_nfev > 0);
    }
}

TEST_CASE("contract: max_evals below the initial population is refused, with or without max_iter") {
    for (const auto& name : all_names()) {
        CAPTURE(name);
        auto opt = make_optimizer(name);
        for (Index max_iter : {Index(0), Index(10)}) {
            for (Index budget : {Index(1), Index(3), Index(19)}) {
                CAPTURE(max_iter);
                CAPTURE(budget);
                CheckedSphere p(3);
                RunOptions o;
                o.pop_size = 20;
                o.max_iter = max_iter;
                o.max_evals = budget;
                CHECK(opt->min_evals(20, 3) >= 20);
                CHECK_THROWS_WITH_AS(opt->run(p, o),
                                     doctest::Contains(("max_evals " + std::to_string(budget) + " is smaller than the " +
                                                        std::to_string(opt->min_evals(20, 3)) + " evaluations")
                                                           .c_str()),
                                     std::invalid_argument);
                CHECK(p.calls == 0);
            }
        }
        CheckedSphere p(3);
        RunOptions o;
        o.pop_size = 20;
        o.max_iter = 0;
        o.max_evals = opt->min_evals(20, 3);
        const auto r = opt->run(p, o);
        CHECK(r.nfev == o.max_evals);
    }
}

TEST_CASE("contract: a run that saw no finite objective value is a failure, never a success") {
    for (const auto& name : all_names()) {
        CAPTURE(name);
        for (double value : {std::nan(""), inf}) {
            CAPTURE(value);
            FunctionProblem bad([value](const Eigen::Ref<const Vec>&) { return value; }, Vec::Constant(3, -1.0),
                                Vec::Constant(3, 1.0), "no finite value", false);
            RunOptions o;
            o.pop_size = 10;
            o.max_iter = 5;
            const auto r = make_optimizer(name)->run(bad, o);
            CHECK(r.status == Status::failure);
            CHECK(r.message.find("no finite objective value was seen") != std::string::npos);
            CHECK(r.nfev > 0);
            RunOptions ob = o;
            ob.max_iter = 0;
            ob.max_evals = 100;
            ob.polish = true;
            const auto rb = make_optimizer(name)->run(bad, ob);
            CHECK(rb.status == Status::failure);
            CHECK(rb.message.find("no finite objective value was seen") != std::string::npos);
        }
        // A finite value seen once is enough: the best point is that one and the run succeeds.
        long calls = 0;
        FunctionProblem mostly_nan(
            [&calls](const Eigen::Ref<const Vec>& x) { return ++calls == 7 ? 1.0 + x.squaredNorm() : std::nan(""); },
            Vec::Constant(3, -1.0), Vec::Constant(3, 1.0), "mostly NaN", false);
        RunOptions o;
        o.pop_size = 10;
        o.max_iter = 5;
        const auto r = make_optimizer(name)->run(mostly_nan, o);
        CHECK(r.status == Status::success);
        CHECK(std::isfinite(r.f));
        // Time up before the first evaluation: nothing found, so no success and no value.
        FunctionProblem sphere([](const Eigen::Ref<const Vec>& x) { return x.squaredNorm(); }, Vec::Constant(3, -1.0),
                               Vec::Constant(3, 1.0));
        RunOptions ot = o;
        ot.max_time = 1e-300;
        const auto rt = make_optimizer(name)->run(sphere, ot);
        CHECK(rt.nfev == 0);
        CHECK(rt.status == Status::failure);
        CHECK(rt.message.find("no point was evaluated") != std::string::npos);
        CHECK(rt.x.size() == 0);
    }
}

TEST_CASE("contract: run options of the wrong kind are refused before any evaluation") {
    for (const auto& name : all_names()) {
        CAPTURE(name);
        auto opt = make_optimizer(name);
        CheckedSphere p(3);
        RunOptions o;
        auto refused = [&](RunOptions bad, const std::string& what) {
            CHECK_THROWS_WITH_AS(opt->run(p, bad), doctest::Contains(what.c_str()), std::invalid_argument);
        };
        RunOptions a = o;
        a.stopval = std::nan("");
        refused(a, "stopval must be a real number in [-inf, inf), got nan");
        a = o;
        a.max_time = -1.0;
        refused(a, "max_time must be a real number in [0, inf], got ");
        a = o;
        a.max_time = std::nan("");
        refused(a, "max_time must be a real number in [0, inf], got ");
        a = o;
        a.pop_size = Index(1) << 40;
        refused(a, "pop_size must be an integer in [1, ");
        a = o;
        a.max_iter = Index(1) << 60;
        refused(a, "max_iter must be an integer in [0, ");
        a = o;
        a.max_evals = Index(1) << 60;
        refused(a, "max_evals must be an integer in [0, ");
        CHECK(p.calls == 0);
        for (const auto& spec : opt->param_specs()) {
            CAPTURE(spec.name);
            CHECK_THROWS_WITH_AS(opt->set_param(spec.name, inf), doctest::Contains("invalid value inf"),
                                 std::invalid_argument);
            CHECK_THROWS_WITH_AS(opt->set_param(spec.name, std::nan("")), doctest::Contains("invalid value"),
                                 std::invalid_argument);
        }
    }
}

TEST_CASE("polish on a large problem: bounded memory, and what ran is reported") {
    const Index D = detail::kPolishMaxQuadraticDim + 200;
    FunctionProblem sphere([](const Eigen::Ref<const Vec>& x) { return 1.0 + (x.array() - 0.25).square().sum(); },
                           Vec::Constant(D, -1.0), Vec::Constant(D, 1.0), "large sphere", false);
    RunOptions o;
    o.pop_size = 4;
    o.max_iter = 0;
    o.max_evals = 4000;
    o.polish = true;
    o.polish_fraction = 0.5;
    for (const auto& name : {std::string("MISO"), std::string("GWO")}) {
        CAPTURE(name);
        // "auto" is LN_SBPLX above the limit (memory linear in D); its evaluations are counted.
        const auto r = make_optimizer(name)->run(sphere, o);
        CHECK(r.polish_method == "LN_SBPLX");
        CHECK(r.polish_nfev > 0);
        CHECK(r.nfev <= 4000);
        CHECK(r.status == Status::maxeval_reached);
        CHECK(r.message.find("LN_SBPLX") != std::string::npos);
        // A method whose memory grows with D^2 is refused before the run, naming the limit.
        RunOptions ob = o;
        ob.polish_method = "LN_BOBYQA";
        CHECK_THROWS_WITH_AS(make_optimizer(name)->run(sphere, ob),
                             doctest::Contains(("above D = " + std::to_string(detail::kPolishMaxQuadraticDim)).c_str()),
                             std::invalid_argument);
    }
    // At and below the limit, "auto" is still BOBYQA.
    CHECK(detail::polish_plan("auto", detail::kPolishMaxQuadraticDim, false).name == "LN_BOBYQA");
    CHECK(detail::polish_plan("auto", detail::kPolishMaxQuadraticDim + 1, false).name == "LN_SBPLX");
    CHECK(detail::polish_plan("auto", detail::kPolishMaxQuadraticDim + 1, true).name == "LN_SBPLX");
}

TEST_CASE("polish: a failure of NLopt is reported, never a silent success") {
    // NLopt's GN_AGS refuses more than 10 dimensions (INVALID_ARGS) without evaluating anything.
    FunctionProblem sphere([](const Eigen::Ref<const Vec>& x) { return 1.0 + x.squaredNorm(); }, Vec::Constant(12, -1.0),
                           Vec::Constant(12, 1.0), "sphere 12", false);
    for (const auto& name : all_names()) {
        CAPTURE(name);
        RunOptions o;
        o.pop_size = 10;
        o.max_iter = 0;
        o.max_evals = 400;
        o.polish = true;
        o.polish_method = "GN_AGS";
        const auto r = make_optimizer(name)->run(sphere, o);
        CHECK(r.status == Status::invalid_args);
        CHECK(r.polish_method == "GN_AGS");
        CHECK(r.polish_nfev == 0);
        CHECK(r.message.find("GN_AGS") != std::string::npos);
        CHECK(r.message.find("INVALID_ARGS after 0 evaluations") != std::string::npos);
        CHECK(r.x.size() == 12);
        CHECK(std::isfinite(r.f));
    }
}

TEST_CASE("contract: a choice parameter is set by name or by index and reports its name") {
    for (const auto& name : all_names()) {
        CAPTURE(name);
        auto opt = make_optimizer(name);
        for (const auto& s : opt->param_specs()) {
            if (s.choices.empty()) {
                CHECK_THROWS_AS(opt->get_param_choice(s.name), std::invalid_argument);
                continue;
            }
            CAPTURE(s.name);
            // The spec's default is an index of its choices, and the fresh object is at it.
            CHECK(opt->get_param(s.name) == s.default_value);
            CHECK(opt->get_param_choice(s.name) == s.choices[static_cast<std::size_t>(s.default_value)]);
            for (std::size_t i = 0; i < s.choices.size(); ++i) {
                opt->set_param_choice(s.name, s.choices[i]);
                CHECK(opt->get_param(s.name) == static_cast<double>(i));
                CHECK(opt->get_param_choice(s.name) == s.choices[i]);
            }
            for (std::size_t i = s.choices.size(); i-- > 0;) {
                opt->set_param(s.name, static_cast<double>(i));
                CHECK(opt->get_param_choice(s.name) == s.choices[i]);
            }
            CHECK_THROWS_AS(opt->set_param(s.name, static_cast<double>(s.choices.size())), std::invalid_argument);
            CHECK_THROWS_AS(opt->set_param(s.name, 0.5), std::invalid_argument);
            CHECK_THROWS_AS(opt->set_param_choice(s.name, "no_such_choice"), std::invalid_argument);
        }
    }
}
