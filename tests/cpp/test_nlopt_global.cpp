// NLopt's global methods as registered algorithms: they run NLopt's own code unchanged (the same
// points, in the same order, as a plain nlopt_optimize with the same seed and start), through the
// run's Evaluator, and a seed fixes the run at any thread count.
#include <doctest/doctest.h>
#include <miso/miso.hpp>

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

using namespace miso;

namespace {

const char* const kMethods[] = {"nlopt:GN_CRS2_LM", "nlopt:GN_ISRES", "nlopt:GN_ESCH", "nlopt:GN_DIRECT_L",
                                "nlopt:G_MLSL_LDS"};

double rosen(const double* x, unsigned n) {
    double s = 0.0;
    for (unsigned i = 0; i + 1 < n; ++i) s += 100.0 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1.0 - x[i], 2);
    return s;
}

/// Records every value it returns, in order.
class RecordingRosenbrock final : public Problem {
public:
    /// thread_safe = true lets NLopt's worker thread evaluate it (the run's thread waits meanwhile);
    /// false hands every point to the run's thread.
    explicit RecordingRosenbrock(Index d, bool thread_safe = false, std::size_t throw_at = 0)
        : m_lower(Vec::Constant(d, -2.0)), m_upper(Vec::Constant(d, 3.0)), m_thread_safe(thread_safe),
          m_throw_at(throw_at) {}
    Index dim() const override { return m_lower.size(); }
    const Vec& lower() const override { return m_lower; }
    const Vec& upper() const override { return m_upper; }
    double evaluate(const Eigen::Ref<const Vec>& x) const override {
        const Vec c = x;
        if (m_throw_at > 0 && values.size() + 1 == m_throw_at) throw std::runtime_error("objective failed");
        values.push_back(rosen(c.data(), static_cast<unsigned>(c.size())));
        threads.push_back(std::this_thread::get_id());
        return values.back();
    }
    bool thread_safe() const override { return m_thread_safe; }
    mutable std::vector<double> values;
    mutable std::vector<std::thread::id> threads;

private:
    Vec m_lower, m_upper;
    bool m_thread_safe;
    std::size_t m_throw_at;
};

struct Plain {
    std::vector<double> values;
    double minf = 0.0;
};

double plain_objective(unsigned n, const double* x, double*, void* data) {
    auto* p = static_cast<Plain*>(data);
    p->values.push_back(rosen(x, n));
    return p->values.back();
}

/// What the registered method does before NLopt starts: x0 uniform in the box from the run's Rng,
/// then NLopt's seed from the same Rng.
Plain run_plain(nlopt_algorithm alg, Index d, std::uint64_t seed, int maxeval) {
    Rng rng(seed);
    Vec lo = Vec::Constant(d, -2.0), hi = Vec::Constant(d, 3.0), x0(d);
    rng.uniform_in_box(x0, lo, hi);
    nlopt_srand(static_cast<unsigned long>(rng.bits()));
    Plain p;
    nlopt_opt opt = nlopt_create(alg, static_cast<unsigned>(d));
    nlopt_opt local = nullptr;
    if (alg == NLOPT_G_MLSL_LDS) {
        local = nlopt_create(NLOPT_LN_BOBYQA, static_cast<unsigned>(d));
        nlopt_set_xtol_rel(local, 1e-8);
        nlopt_set_local_optimizer(opt, local);
    }
    nlopt_set_min_objective(opt, plain_objective, &p);
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    nlopt_set_maxeval(opt, maxeval);
    nlopt_optimize(opt, x0.data(), &p.minf);
    if (local) nlopt_destroy(local);
    nlopt_destroy(opt);
    return p;
}

/// Options of a run ended by its evaluation budget alone.
RunOptions evaluation_budget(Index pop_size, Index max_evals, std::uint64_t seed) {
    RunOptions o;
    o.pop_size = pop_size;
    o.max_iter = 0;
    o.max_evals = max_evals;
    o.seed = seed;
    return o;
}

}  // namespace

TEST_CASE("nlopt globals: the same evaluations as NLopt itself, through the Evaluator") {
    for (const bool thread_safe : {false, true})
    for (const std::string name : kMethods) {
        CAPTURE(name);
        CAPTURE(thread_safe);
        const auto alg = nlopt_algorithm_from_string(std::string(name).substr(6).c_str());
        REQUIRE(static_cast<int>(alg) >= 0);
        RecordingRosenbrock problem(4, thread_safe);
        RunOptions o = evaluation_budget(25, 1500, 4242);
        const Result r = make_optimizer(name)->run(problem, o);
        const Plain p = run_plain(alg, 4, 4242, 1500);
        CHECK(r.nfev == 1500);
        // NLopt's maxeval may overshoot by a few evaluations (CRS2 does); the strict budget does not.
        REQUIRE(p.values.size() >= 1500);
        REQUIRE(problem.values.size() == 1500);
        const std::vector<double> first(p.values.begin(), p.values.begin() + 1500);
        CHECK(problem.values == first);
        CHECK(r.f == *std::min_element(first.begin(), first.end()));
        CHECK(r.history.nfev.size() == static_cast<std::size_t>(1500 / 25 + 1));
        CHECK(r.history.nfev[1] == 25);
        // Where the objective ran: NLopt's worker for a thread-safe problem, else the run's thread.
        const auto here = std::this_thread::get_id();
        const auto on_run_thread = std::count(problem.threads.begin(), problem.threads.end(), here);
        CHECK(on_run_thread == (thread_safe ? 0 : 1500));
    }
}

TEST_CASE("nlopt globals: stops and an objective's exception on the worker thread end the run cleanly") {
    for (const std::string name : kMethods) {
        CAPTURE(name);
        RunOptions o = evaluation_budget(10, 400, 3);
        auto opt = make_optimizer(name);
        RecordingRosenbrock failing(3, true, 137);
        CHECK_THROWS_WITH_AS(opt->run(failing, o), "objective failed", std::runtime_error);
        CHECK(failing.values.size() == 136);
        // stopval reached part-way through an iteration: the run stops at that evaluation.
        RecordingRosenbrock handed(3, false), direct(3, true);
        o.stopval = 50.0;
        const Result a = opt->run(handed, o);
        const Result b = opt->clone()->run(direct, o);
        CHECK(a.status == b.status);
        CHECK(a.nfev == b.nfev);
        CHECK(handed.values == direct.values);
        // The optimizer that saw the exception is reusable: no NLopt thread was left waiting.
        o.stopval = -HUGE_VAL;
        RecordingRosenbrock again(3, true);
        CHECK(opt->run(again, o).nfev == 400);
    }
}

TEST_CASE("nlopt globals: a seed gives the same run on any thread, concurrently") {
    for (const std::string name : kMethods) {
        CAPTURE(name);
        RunOptions o;
        o.pop_size = 20;
        o.max_iter = 30;
        o.seed = 99;
        ClassicProblem sphere("rastrigin", 5);
        const Result alone = make_optimizer(name)->run(sphere, o);
        Result a, b;
        std::thread ta([&] { a = make_optimizer(name)->run(sphere, o); });
        std::thread tb([&] { b = make_optimizer(name)->run(sphere, o); });
        ta.join();
        tb.join();
        CHECK(a.f == alone.f);
        CHECK(b.f == alone.f);
        CHECK(a.x == alone.x);
        CHECK(a.history.best == alone.history.best);
    }
}

TEST_CASE("nlopt globals: parameters reach NLopt, and a copy is an independent optimizer") {
    auto crs = make_optimizer("nlopt:GN_CRS2_LM");
    CHECK(crs->get_param("population") == 0.0);
    CHECK_THROWS_WITH_AS(crs->set_param("population", 2.5), doctest::Contains("population"), std::invalid_argument);
    RecordingRosenbrock p1(3), p2(3);
    RunOptions o = evaluation_budget(10, 300, 5);
    crs->run(p1, o);
    crs->set_param("population", 60);  // NLopt's default is 10 (n + 1) = 40
    auto copy = crs->clone();
    copy->run(p2, o);
    CHECK(p1.values != p2.values);  // another population size, another search

    auto mlsl = make_optimizer("nlopt:G_MLSL_LDS");
    mlsl->set_param_choice("local", "LN_NELDERMEAD");
    CHECK(mlsl->get_param("local") == 2.0);
    RecordingRosenbrock p3(3);
    const Result r = mlsl->run(p3, o);
    CHECK(r.nfev == 300);
    CHECK(std::isfinite(r.f));
}

TEST_CASE("nlopt globals: a run stopped by the callback or the objective leaves no NLopt thread behind") {
    for (const std::string name : kMethods) {
        CAPTURE(name);
        RunOptions o;
        o.pop_size = 10;
        o.max_iter = 50;
        o.seed = 1;
        o.callback = [](const IterationState& s) { return s.nit == 2; };
        ClassicProblem sphere("sphere", 3);
        auto opt = make_optimizer(name);
        const Result r = opt->run(sphere, o);
        CHECK(r.status == Status::forced_stop);
        CHECK(r.nfev == 20);
        // The optimizer is reused: the previous NLopt must have been ended, not left waiting.
        o.callback = nullptr;
        o.max_iter = 5;
        const Result again = opt->run(sphere, o);
        CHECK(again.nfev == 50);
    }
}

TEST_CASE("nlopt globals: the worker thread's CPU time is reported, the caller's thread does not hold it") {
    // A C++ problem is evaluated on NLopt's worker thread, so the run's own thread mostly waits:
    // without Result::worker_cpu_time, a CPU account of the run would miss its evaluations.
    RecordingRosenbrock problem(10, /*thread_safe=*/true);
    RunOptions o = evaluation_budget(30, 20000, 3);
    for (const char* name : kMethods) {
        CAPTURE(name);
        const Result r = make_optimizer(name)->run(problem, o);
        CHECK(r.nfev == o.max_evals);
        CHECK(r.worker_cpu_time > 0.0);
        CHECK(problem.threads.back() != std::this_thread::get_id());
    }
    CHECK(make_optimizer("MISO")->run(problem, o).worker_cpu_time == 0.0);
}
