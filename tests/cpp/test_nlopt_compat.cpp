// miso::opt against the nlopt::opt 2.7.1 contract: construction, bounds, objectives, stopping
// rules and result codes, exceptions, parameters, the NLopt polish, and reproducibility.
#include <doctest/doctest.h>
#include <miso/miso.hpp>

#include <nlopt.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace {

/// A shifted sphere with an evaluation counter and the best point it was called at.
struct Sphere {
    double shift = 0.5;
    int calls = 0;
    double best_f = std::numeric_limits<double>::infinity();
    std::vector<double> best_x;
    int throw_at = -1;          ///< throw forced_stop at this call (1-based; -1 = never)
    int throw_other_at = -1;    ///< throw std::runtime_error at this call
    miso::opt* stop_opt = nullptr;  ///< call force_stop() on it at call stop_at
    int stop_at = -1;
    bool saw_gradient = false;
    std::vector<double> values;              ///< f of every call, in order
    std::vector<std::vector<double>> points;  ///< x of every call

    /// Index of the best of the first k calls.
    std::size_t best_of_first(std::size_t k) const {
        std::size_t b = 0;
        for (std::size_t i = 1; i < k; ++i)
            if (values[i] < values[b]) b = i;
        return b;
    }

    double value(const double* x, unsigned n) {
        ++calls;
        if (calls == throw_at) throw nlopt::forced_stop();
        if (calls == throw_other_at) throw std::runtime_error("objective failed");
        if (stop_opt && calls == stop_at) stop_opt->force_stop();
        double s = 0.0;
        for (unsigned i = 0; i < n; ++i) s += (x[i] - shift) * (x[i] - shift);
        if (s < best_f) {
            best_f = s;
            best_x.assign(x, x + n);
        }
        values.push_back(s);
        points.emplace_back(x, x + n);
        return s;
    }
};

double sphere_func(unsigned n, const double* x, double* grad, void* data) {
    auto* s = static_cast<Sphere*>(data);
    if (grad) s->saw_gradient = true;
    return s->value(x, n);
}

double sphere_vfunc(const std::vector<double>& x, std::vector<double>& grad, void* data) {
    auto* s = static_cast<Sphere*>(data);
    if (!grad.empty()) s->saw_gradient = true;
    return s->value(x.data(), static_cast<unsigned>(x.size()));
}

/// 1 - Σ(x_i - 0.5)^2: a maximisation problem with maximum 1 at x = 0.5.
double cap_vfunc(const std::vector<double>& x, std::vector<double>& grad, void* data) {
    return 1.0 - sphere_vfunc(x, grad, data);
}

/// Rosenbrock, smooth and badly conditioned: a population method gets close, a local method
/// finishes.
double rosenbrock_func(unsigned n, const double* x, double*, void* data) {
    if (data) ++*static_cast<int*>(data);
    double s = 0.0;
    for (unsigned i = 0; i + 1 < n; ++i) s += 100.0 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1.0 - x[i], 2);
    return s;
}

miso::opt sphere_opt(unsigned n, Sphere& s, const char* name = "MISO") {
    miso::opt o(name, n);
    o.set_lower_bounds(-5.0);
    o.set_upper_bounds(5.0);
    o.set_min_objective(sphere_vfunc, &s);
    return o;
}

}  // namespace

TEST_CASE("opt: construction from an algorithm constant and from a name") {
    miso::opt a(miso::GN_MISO, 3);
    CHECK(a.get_algorithm() == miso::GN_MISO);
    CHECK(a.get_dimension() == 3);
    CHECK(std::string(a.get_algorithm_name()).rfind("MISO", 0) == 0);

    miso::opt b("so", 4);  // names are case-insensitive, as in the registry
    CHECK(b.get_algorithm() == miso::GN_SO);
    CHECK(b.get_dimension() == 4);
    CHECK(std::string(b.get_algorithm_name()).rfind("SO", 0) == 0);

    miso::opt c(std::string("BSO"), 2);
    CHECK(c.get_algorithm() == miso::GN_BSO);

    // Every registered algorithm with a constant is reachable both ways.
    for (const auto& info : miso::algorithms()) {
        if (info.name.rfind("nlopt:", 0) == 0) continue;  // NLopt's own methods: nlopt::opt has their constants
        miso::opt by_name(info.name, 2);
        CHECK(miso::algorithm_registry_name(by_name.get_algorithm()) == info.name);
    }

    try {
        miso::opt bad("NO_SUCH_METHOD", 2);
        FAIL("an unknown name must throw");
    } catch (const std::invalid_argument& e) {
        CHECK(std::string(e.what()) == "wrong algorithm string");
    }
    CHECK_THROWS_AS(miso::algorithm_registry_name(miso::NUM_ALGORITHMS), std::invalid_argument);

    // A default-constructed opt is unusable, as nlopt::opt() is.
    miso::opt empty;
    CHECK_THROWS(empty.get_dimension());
}

// The constants are API: each keeps its value and its method, wherever that method stands in the
// registry (whose order is not API).
TEST_CASE("opt: each algorithm constant names its intended registry entry") {
    const std::vector<std::pair<miso::algorithm, std::string>> expected = {
        {miso::GN_MISO, "MISO"}, {miso::GN_SO, "SO"},           {miso::GN_DSO, "DSO"},   {miso::GN_LSO, "LSO"},
        {miso::GN_BSO, "BSO"},   {miso::GN_GWO, "GWO"},         {miso::GN_SCA, "SCA"},   {miso::GN_WOA, "WOA"},
        {miso::GN_HHO, "HHO"},   {miso::GN_MFO, "MFO"},         {miso::GN_AVOA, "AVOA"}, {miso::GN_CSA, "CSA"},
        {miso::GN_CPSOGSA, "CPSOGSA"}, {miso::GN_AO, "AO"},     {miso::GN_DBO, "DBO"},   {miso::GN_LSHADE, "LSHADE"},
        {miso::GN_JSO, "jSO"},   {miso::GN_CMAES, "CMAES"}};
    REQUIRE(expected.size() == static_cast<std::size_t>(miso::NUM_ALGORITHMS));
    for (std::size_t i = 0; i < expected.size(); ++i) {
        const auto a = expected[i].first;
        CHECK(static_cast<std::size_t>(a) == i);  // the values are API too
        CHECK(std::string(miso::algorithm_registry_name(a)) == expected[i].second);
        const miso::opt o(a, 2);
        CHECK(o.get_algorithm() == a);
        CHECK(std::string(o.get_algorithm_name()).rfind(expected[i].second + ":", 0) == 0);
    }
    CHECK_THROWS_AS(miso::algorithm_registry_name(static_cast<miso::algorithm>(-1)), std::invalid_argument);
}

TEST_CASE("opt: bounds as vectors and scalars; dimension mismatches and bad boxes") {
    miso::opt o(miso::GN_MISO, 3);
    // Before any bound is set the box is unbounded, as in NLopt.
    CHECK(std::isinf(o.get_lower_bounds()[0]));
    o.set_lower_bounds(-2.0);
    o.set_upper_bounds({1.0, 2.0, 3.0});
    CHECK(o.get_lower_bounds() == std::vector<double>{-2.0, -2.0, -2.0});
    std::vector<double> ub;
    o.get_upper_bounds(ub);
    CHECK(ub == std::vector<double>{1.0, 2.0, 3.0});

    CHECK_THROWS_AS(o.set_lower_bounds(std::vector<double>{0.0, 0.0}), std::invalid_argument);
    CHECK_THROWS_AS(o.set_upper_bounds(std::vector<double>{0.0, 0.0, 0.0, 0.0}), std::invalid_argument);

    Sphere s;
    o.set_min_objective(sphere_vfunc, &s);
    std::vector<double> x{0.0, 0.0, 0.0};
    double f = 0.0;
    std::vector<double> wrong_size{0.0, 0.0};
    CHECK_THROWS_AS(o.optimize(wrong_size, f), std::invalid_argument);

    std::vector<double> outside{0.0, 5.0, 0.0};  // x0 outside [lb, ub]
    CHECK_THROWS_AS(o.optimize(outside, f), std::invalid_argument);

    miso::opt unbounded(miso::GN_MISO, 2);  // global methods need a finite box
    unbounded.set_min_objective(sphere_vfunc, &s);
    std::vector<double> x2{0.0, 0.0};
    CHECK_THROWS_AS(unbounded.optimize(x2, f), std::invalid_argument);

    miso::opt no_objective(miso::GN_MISO, 2);
    no_objective.set_lower_bounds(-1.0);
    no_objective.set_upper_bounds(1.0);
    CHECK_THROWS_AS(no_objective.optimize(x2, f), std::invalid_argument);
    CHECK(s.calls == 0);  // nothing was evaluated by the rejected calls
}

TEST_CASE("opt: func and vfunc objectives give the same run and receive no gradient") {
    Sphere a, b;
    miso::opt oa = sphere_opt(4, a);
    miso::opt ob("MISO", 4);
    ob.set_lower_bounds(-5.0);
    ob.set_upper_bounds(5.0);
    ob.set_min_objective(sphere_func, &b);
    oa.set_maxeval(3000);
    ob.set_maxeval(3000);
    std::vector<double> xa(4, 1.0), xb(4, 1.0);
    double fa = 0.0, fb = 0.0;
    oa.optimize(xa, fa);
    ob.optimize(xb, fb);
    CHECK(xa == xb);
    CHECK(fa == fb);
    CHECK(fa < 1e-4);
    CHECK(!a.saw_gradient);
    CHECK(!b.saw_gradient);
    // The returned value is the objective at the returned point, and the best one evaluated.
    CHECK(fa == a.best_f);
    CHECK(xa == a.best_x);
}

TEST_CASE("opt: maximisation returns the maximum in the user's sign") {
    Sphere s;
    miso::opt o("MISO", 3);
    o.set_lower_bounds(-5.0);
    o.set_upper_bounds(5.0);
    o.set_max_objective(cap_vfunc, &s);
    o.set_maxeval(3000);
    std::vector<double> x(3, -4.0);
    double f = 0.0;
    const nlopt::result r = o.optimize(x, f);
    CHECK(r == nlopt::MAXEVAL_REACHED);
    CHECK(f > 1.0 - 1e-4);
    CHECK(f <= 1.0);
    CHECK(f == doctest::Approx(1.0 - s.best_f).epsilon(1e-15));
    CHECK(o.last_optimum_value() == f);

    // stopval for a maximisation: stop once f >= stopval.
    Sphere s2;
    miso::opt o2 = o;
    o2.set_max_objective(cap_vfunc, &s2);
    o2.set_stopval(0.99);
    std::vector<double> x2(3, -4.0);
    CHECK(o2.optimize(x2, f) == nlopt::STOPVAL_REACHED);
    CHECK(f >= 0.99);
    CHECK(o2.get_numevals() < 3000);
}

TEST_CASE("opt: stopval stops at the first point that reaches it") {
    Sphere s;
    miso::opt o = sphere_opt(5, s);
    o.set_stopval(1e-2);
    CHECK(o.get_stopval() == 1e-2);
    o.set_maxeval(100000);
    std::vector<double> x(5, 4.0);
    double f = 0.0;
    CHECK(o.optimize(x, f) == nlopt::STOPVAL_REACHED);
    CHECK(o.last_optimize_result() == nlopt::STOPVAL_REACHED);
    CHECK(f <= 1e-2);
    CHECK(o.get_numevals() == s.calls);
    CHECK(o.get_numevals() < 100000);
    // The stop is immediate: the last evaluation was the one that reached stopval.
    CHECK(s.best_f == f);
}

TEST_CASE("opt: maxeval is a strict maximum and gives MAXEVAL_REACHED") {
    for (int maxeval : {31, 100, 1000, 1020, 2017}) {
        CAPTURE(maxeval);
        Sphere s;
        miso::opt o = sphere_opt(3, s);
        o.set_maxeval(maxeval);
        CHECK(o.get_maxeval() == maxeval);
        std::vector<double> x(3, 0.0);
        double f = 0.0;
        CHECK(o.optimize(x, f) == nlopt::MAXEVAL_REACHED);
        CHECK(o.get_numevals() == maxeval);
        CHECK(s.calls == maxeval);
    }
    // Without any stopping rule the paper's protocol applies: T = 500, so N(T + 1) evaluations.
    Sphere s;
    miso::opt o = sphere_opt(2, s);
    std::vector<double> x(2, 0.0);
    double f = 0.0;
    CHECK(o.optimize(x, f) == nlopt::SUCCESS);
    CHECK(o.get_numevals() == 30 * 501);
    // set_population and the set_maxiter extension set N and T.
    Sphere s2;
    miso::opt o2 = sphere_opt(2, s2);
    o2.set_population(12);
    CHECK(o2.get_population() == 12);
    o2.set_maxiter(10);
    CHECK(o2.get_maxiter() == 10);
    CHECK(o2.optimize(x, f) == nlopt::SUCCESS);
    CHECK(o2.get_numevals() == 12 * 11);
    CHECK_THROWS_AS(o2.set_maxiter(-1), std::invalid_argument);
    // Too small for a snake population: refused when set, naming the value, as nlopt refuses bad
    // arguments at the setter; the previous population stays.
    CHECK_THROWS_WITH_AS(o2.set_population(1), doctest::Contains("got 1"), std::invalid_argument);
    CHECK(o2.get_population() == 12);
}

TEST_CASE("opt: maxtime gives MAXTIME_REACHED") {
    struct Slow {
        static double f(const std::vector<double>& x, std::vector<double>&, void*) {
            std::this_thread::sleep_for(std::chrono::microseconds(200));
            return x[0] * x[0];
        }
    };
    miso::opt o("MISO", 2);
    o.set_lower_bounds(-1.0);
    o.set_upper_bounds(1.0);
    o.set_min_objective(Slow::f, nullptr);
    o.set_maxtime(0.05);
    CHECK(o.get_maxtime() == 0.05);
    std::vector<double> x(2, 0.5);
    double f = 0.0;
    CHECK(o.optimize(x, f) == nlopt::MAXTIME_REACHED);
    CHECK(o.get_numevals() > 0);
    CHECK(o.get_numevals() < 30 * 501);
    CHECK(f <= 0.25);  // x0 was evaluated first
}

TEST_CASE("opt: an objective throwing nlopt::forced_stop stops the run and keeps the best point") {
    for (int throw_at : {2, 20, 250, 1111}) {
        CAPTURE(throw_at);
        Sphere s;
        s.throw_at = throw_at;
        miso::opt o = sphere_opt(3, s);
        o.set_maxeval(5000);
        std::vector<double> x(3, 2.0);
        double f = 123.0;
        CHECK_THROWS_AS(o.optimize(x, f), nlopt::forced_stop);
        CHECK(s.calls == throw_at);
        CHECK(o.last_optimize_result() == nlopt::FORCED_STOP);
        // Every evaluation before the throwing call is kept, also in the middle of a population.
        CHECK(o.get_numevals() == throw_at - 1);
        const std::size_t b = s.best_of_first(static_cast<std::size_t>(throw_at - 1));
        CHECK(x == s.points[b]);
        CHECK(f == s.values[b]);
        CHECK(o.last_optimum_value() == f);
    }

    // The next optimize() starts afresh.
    Sphere s;
    s.throw_at = 100;
    miso::opt o = sphere_opt(3, s);
    o.set_maxeval(5000);
    std::vector<double> x(3, 2.0);
    double f = 0.0;
    CHECK_THROWS_AS(o.optimize(x, f), nlopt::forced_stop);
    s.throw_at = -1;
    std::vector<double> x2(3, 2.0);
    CHECK(o.optimize(x2, f) == nlopt::MAXEVAL_REACHED);
    CHECK(o.get_numevals() == 5000);
    CHECK(o.last_optimize_result() == nlopt::MAXEVAL_REACHED);
}

TEST_CASE("opt: force_stop() called from inside the objective") {
    Sphere s;
    miso::opt o = sphere_opt(3, s);
    s.stop_opt = &o;
    s.stop_at = 77;
    o.set_maxeval(5000);
    std::vector<double> x(3, 2.0);
    double f = 0.0;
    CHECK_THROWS_AS(o.optimize(x, f), nlopt::forced_stop);
    // The call that asked for the stop completes; the run stops before the next one (77 is in
    // the middle of the third population).
    CHECK(s.calls == 77);
    CHECK(o.get_numevals() == 77);
    CHECK(o.get_force_stop() == 1);
    CHECK(o.last_optimize_result() == nlopt::FORCED_STOP);
    CHECK(x == s.best_x);
    CHECK(f == s.best_f);
    // optimize() clears the flag, as NLopt does.
    s.stop_opt = nullptr;
    std::vector<double> x2(3, 2.0);
    CHECK(o.optimize(x2, f) == nlopt::MAXEVAL_REACHED);
    CHECK(o.get_force_stop() == 0);
}

TEST_CASE("opt: other exceptions of the objective are mapped as NLopt maps them") {
    Sphere s;
    s.throw_other_at = 40;
    miso::opt o = sphere_opt(2, s);
    o.set_maxeval(1000);
    std::vector<double> x(2, 1.0);
    double f = 0.0;
    // NLopt turns an unknown exception into std::runtime_error("nlopt failure").
    try {
        o.optimize(x, f);
        FAIL("the objective's exception must propagate");
    } catch (const nlopt::forced_stop&) {
        FAIL("not a forced stop");
    } catch (const std::runtime_error& e) {
        CHECK(std::string(e.what()) == "nlopt failure");
    }
    CHECK(o.last_optimize_result() == nlopt::FAILURE);
    CHECK(x == s.best_x);

    struct Bad {
        static double f(const std::vector<double>&, std::vector<double>&, void*) {
            throw std::invalid_argument("x out of the model's range");
        }
    };
    o.set_min_objective(Bad::f, nullptr);
    CHECK_THROWS_AS(o.optimize(x, f), std::invalid_argument);
    CHECK(o.last_optimize_result() == nlopt::INVALID_ARGS);
}

TEST_CASE("opt: set_param/get_param reach the algorithm's constants") {
    miso::opt o(miso::GN_MISO, 2);
    CHECK(o.has_param("c1"));
    CHECK(o.get_param("c1", -1.0) == 0.5);
    CHECK(o.get_param("c2", -1.0) == 0.05);
    CHECK(o.get_param("c3", -1.0) == 2.0);
    CHECK(o.get_param("levy_beta", -1.0) == 1.5);
    o.set_param("c1", 0.4);
    CHECK(o.get_param("c1", -1.0) == 0.4);
    o.set_param("levy_beta", 1.2);
    CHECK(o.get_param("levy_beta", -1.0) == 1.2);

    // Unknown names: get_param returns the default, as NLopt does; set_param rejects them
    // (NLopt would store them silently; a typo is then an error instead of being ignored).
    CHECK(o.get_param("no_such_param", 3.25) == 3.25);
    CHECK_FALSE(o.has_param("no_such_param"));
    CHECK_THROWS_AS(o.set_param("no_such_param", 1.0), std::invalid_argument);
    CHECK_THROWS_AS(o.set_param("levy_beta", 2.5), std::invalid_argument);  // outside (0, 2)

    // The parameters are enumerable.
    CHECK(o.num_params() > 5);
    CHECK(std::string(o.nth_param(0)) == "c1");
    CHECK(o.nth_param(o.num_params()) == nullptr);

    // Run-level parameters. constraint_handling is an index into the handler registry: every
    // registered handler is selectable, by index or by name, and nothing else.
    const auto handlers = miso::constraint_handler_names();
    REQUIRE(handlers.size() >= 4);
    CHECK(o.get_param("constraint_handling", -1.0) == 0.0);
    CHECK(o.get_constraint_handling() == "penalty");
    for (std::size_t i = 0; i < handlers.size(); ++i) {
        o.set_param("constraint_handling", static_cast<double>(i));
        CHECK(o.get_param("constraint_handling", -1.0) == static_cast<double>(i));
        CHECK(o.get_constraint_handling() == handlers[i]);
        o.set_constraint_handling("penalty");
        o.set_constraint_handling(handlers[i]);
        CHECK(o.get_param("constraint_handling", -1.0) == static_cast<double>(i));
    }
    CHECK_THROWS_WITH_AS(o.set_param("constraint_handling", static_cast<double>(handlers.size())),
                         doctest::Contains("expected one of 0 (penalty), 1 (deb), 2 (epsilon), 3 (adaptive)"),
                         std::invalid_argument);
    CHECK_THROWS_AS(o.set_param("constraint_handling", -1), std::invalid_argument);
    CHECK_THROWS_AS(o.set_param("constraint_handling", 0.5), std::invalid_argument);
    CHECK_THROWS_WITH_AS(o.set_constraint_handling("death"), doctest::Contains("unknown constraint_handling 'death'"),
                         std::invalid_argument);
    o.set_constraint_handling("penalty");

    // A parameter changes the run: same seed, different c1, different result.
    Sphere s1, s2;
    miso::opt a = sphere_opt(3, s1), b = sphere_opt(3, s2);
    a.set_maxeval(600);
    b.set_maxeval(600);
    b.set_param("c1", 0.3);
    std::vector<double> xa(3, 1.0), xb(3, 1.0);
    double fa = 0.0, fb = 0.0;
    a.optimize(xa, fa);
    b.optimize(xb, fb);
    CHECK(xa != xb);

    // ftol/xtol are stored (and ignored by the population methods).
    o.set_ftol_rel(1e-6);
    o.set_xtol_rel(1e-5);
    o.set_xtol_abs(1e-7);
    CHECK(o.get_ftol_rel() == 1e-6);
    CHECK(o.get_xtol_rel() == 1e-5);
    CHECK(o.get_xtol_abs() == std::vector<double>{1e-7, 1e-7});
}

TEST_CASE("opt: inequality and equality constraints") {
    struct C {
        static double f(const std::vector<double>& x, std::vector<double>&, void*) { return x[0] * x[0] + x[1] * x[1]; }
        static double g(unsigned, const double* x, double*, void*) { return 0.6 - x[0]; }   // x0 >= 0.6
        static double h(const std::vector<double>& x, std::vector<double>&, void*) { return x[0] + x[1] - 1.0; }
    };
    // Every handler of the registry (penalty, deb, epsilon, adaptive, ...) solves it through
    // miso::opt, chosen by its index.
    const auto handlers = miso::constraint_handler_names();
    for (std::size_t handling = 0; handling < handlers.size(); ++handling) {
        CAPTURE(handlers[handling]);
        miso::opt o("MISO", 2);
        o.set_lower_bounds(-2.0);
        o.set_upper_bounds(2.0);
        o.set_min_objective(C::f, nullptr);
        o.set_param("constraint_handling", static_cast<double>(handling));
        CHECK(o.get_constraint_handling() == handlers[handling]);
        o.set_maxeval(6000);

        // min x0^2 + x1^2 s.t. x0 >= 0.6: 0.36 at (0.6, 0).
        o.add_inequality_constraint(C::g, nullptr);
        std::vector<double> x{1.0, 1.0};
        double f = 0.0;
        o.optimize(x, f);
        CHECK(f == doctest::Approx(0.36).epsilon(1e-4));
        CHECK(x[0] >= 0.6 - 1e-6);

        // ... and x0 + x1 = 1 within tol = 0.01: then x1 = 0.99 - 0.6 = 0.39, f = 0.5121.
        o.add_equality_constraint(C::h, nullptr, 0.01);
        std::vector<double> x2{1.0, 1.0};
        o.optimize(x2, f);
        MESSAGE("equality + inequality: f = " << f << " at (" << x2[0] << ", " << x2[1] << ")");
        // The ε-constraint method compares slightly infeasible points by f until T_c = 0.2·T, so
        // in the same 6000 evaluations it gets less far along the thin equality band (0.5177
        // measured, 1.1 % above the optimum); the others reach it to 1e-3.
        const double rel = handlers[handling] == "epsilon" ? 2e-2 : 1e-3;
        CHECK(f == doctest::Approx(0.36 + 0.39 * 0.39).epsilon(rel));
        CHECK(std::abs(x2[0] + x2[1] - 1.0) <= 0.01 + 1e-5);

        o.remove_equality_constraints();
        o.remove_inequality_constraints();
        std::vector<double> x3{1.0, 1.0};
        o.optimize(x3, f);
        CHECK(f < 1e-6);
    }
    miso::opt o("MISO", 2);
    CHECK_THROWS_AS(o.add_inequality_constraint(C::g, nullptr, -1.0), std::invalid_argument);
}

TEST_CASE("opt: the polish really runs NLopt's local method inside the budget") {
    const unsigned n = 6;
    const miso::Index maxeval = 6000;

    // Native API: the polish evaluations are counted and part of the budget.
    miso::FunctionProblem rosen(
        [](const Eigen::Ref<const miso::Vec>& x) {
            return rosenbrock_func(static_cast<unsigned>(x.size()), x.data(), nullptr, nullptr);
        },
        miso::Vec::Constant(n, -2.0), miso::Vec::Constant(n, 2.0), "rosenbrock");
    miso::RunOptions ro;
    ro.seed = 11;
    ro.max_iter = 0;
    ro.max_evals = maxeval;
    const miso::Result plain = miso::make_optimizer("MISO")->run(rosen, ro);
    ro.polish = true;
    ro.polish_method = "LN_BOBYQA";
    const miso::Result polished = miso::make_optimizer("MISO")->run(rosen, ro);
    MESSAGE("rosenbrock D=6, " << maxeval << " evaluations: MISO " << plain.f << ", MISO + BOBYQA " << polished.f
                               << " (polish used " << polished.polish_nfev << ")");
    CHECK(plain.polish_nfev == 0);
    CHECK(polished.polish_nfev > 0);
    CHECK(polished.nfev <= maxeval);
    CHECK(plain.nfev == maxeval);
    CHECK(polished.f <= plain.f);
    // The local phase improved on the population phase's best (history: ..., end of the
    // population phase, after the polish).
    REQUIRE(polished.history.best.size() >= 2);
    CHECK(polished.history.best.back() < polished.history.best[polished.history.best.size() - 2]);
    CHECK(polished.f < 1e-8);

    // Through miso::opt: set_local_optimizer(nlopt::opt(LN_BOBYQA, n)) turns it on.
    int calls_plain = 0, calls_polished = 0;
    miso::opt a(miso::GN_MISO, n), b(miso::GN_MISO, n);
    for (auto* o : {&a, &b}) {
        o->set_lower_bounds(-2.0);
        o->set_upper_bounds(2.0);
        o->set_maxeval(static_cast<int>(maxeval));
        o->set_seed(11);
    }
    a.set_min_objective(rosenbrock_func, &calls_plain);
    b.set_min_objective(rosenbrock_func, &calls_polished);
    b.set_local_optimizer(nlopt::opt(nlopt::LN_BOBYQA, n));
    CHECK(b.get_param("polish", 0.0) == 1.0);
    std::vector<double> xa(n, 0.0), xb(n, 0.0);
    double fa = 0.0, fb = 0.0;
    a.optimize(xa, fa);
    b.optimize(xb, fb);
    CHECK(calls_plain == maxeval);
    CHECK(calls_polished <= maxeval);
    CHECK(b.get_numevals() == calls_polished);
    CHECK(fb <= fa);
    // BOBYQA ends in a minimum of the 6-D Rosenbrock function: the global one (0) or the local one
    // near (-1, 1, 1, 1, 1, 1) (f = 3.97), depending on where the population phase left it.
    CHECK((fb < 1e-8 || std::abs(fb - 3.9738) < 1e-3));

    // Another NLopt method by name, and a bad name is a clear error.
    ro.polish_method = "LN_SBPLX";
    const miso::Result sbplx = miso::make_optimizer("MISO")->run(rosen, ro);
    CHECK(sbplx.polish_nfev > 0);
    CHECK(sbplx.nfev <= maxeval);
    REQUIRE(sbplx.history.best.size() >= 2);
    CHECK(sbplx.history.best.back() < sbplx.history.best[sbplx.history.best.size() - 2]);
    ro.polish_method = "LN_NOT_A_METHOD";
    CHECK_THROWS_AS(miso::make_optimizer("MISO")->run(rosen, ro), std::invalid_argument);
}

TEST_CASE("opt: same seed, same result — through opt and through the native run loop") {
    const unsigned n = 5;
    Sphere s1, s2, s3;
    miso::opt a = sphere_opt(n, s1), b = sphere_opt(n, s2), c = sphere_opt(n, s3);
    for (auto* o : {&a, &b, &c}) {
        o->set_maxeval(2500);
        o->set_population(25);
    }
    a.set_seed(2024);
    b.set_seed(2024);
    c.set_seed(2025);
    CHECK(a.get_seed() == 2024);
    const std::vector<double> x0{1.0, -2.0, 3.0, -4.0, 0.25};
    std::vector<double> xa = x0, xb = x0, xc = x0;
    double fa = 0.0, fb = 0.0, fc = 0.0;
    a.optimize(xa, fa);
    b.optimize(xb, fb);
    c.optimize(xc, fc);
    CHECK(xa == xb);
    CHECK(fa == fb);
    CHECK(xa != xc);

    // A copy of an opt is an independent optimizer with the same settings.
    Sphere s4;
    miso::opt d = a;
    d.set_min_objective(sphere_vfunc, &s4);
    std::vector<double> xd = x0;
    double fd = 0.0;
    d.optimize(xd, fd);
    CHECK(xd == xa);
    CHECK(fd == fa);

    // The native run with the same options and the same objective (bit for bit: the same
    // summation order); opt puts x0 first in the initial population.
    Sphere s6;
    miso::FunctionProblem p(
        [&s6](const Eigen::Ref<const miso::Vec>& x) { return s6.value(x.data(), static_cast<unsigned>(x.size())); },
        miso::Vec::Constant(n, -5.0), miso::Vec::Constant(n, 5.0));
    miso::RunOptions ro;
    ro.pop_size = 25;
    ro.max_iter = 0;
    ro.max_evals = 2500;
    ro.seed = 2024;
    ro.init = Eigen::Map<const miso::Vec>(x0.data(), n);
    const miso::Result r = miso::make_optimizer("MISO")->run(p, ro);
    REQUIRE(r.x.size() == static_cast<miso::Index>(n));
    for (unsigned i = 0; i < n; ++i) CHECK(r.x[i] == xa[i]);
    CHECK(r.f == fa);
    CHECK(r.nfev == a.get_numevals());
    CHECK(s6.values == s1.values);  // the same points in the same order

    // The optimize(x0) overload returns the point and records the value.
    Sphere s5;
    miso::opt e = sphere_opt(n, s5);
    e.set_maxeval(2500);
    e.set_population(25);
    e.set_seed(2024);
    const std::vector<double> xe = e.optimize(x0);
    CHECK(xe == xa);
    CHECK(e.last_optimum_value() == fa);
    CHECK(e.last_optimize_result() == nlopt::MAXEVAL_REACHED);
}

TEST_CASE("opt: an objective written for nlopt::opt runs unchanged on both") {
    // The same functions and calls, once on NLopt's own optimizer and once on miso::opt.
    auto configure = [](auto& o, Sphere& s) {
        o.set_lower_bounds(std::vector<double>{-5.0, -5.0, -5.0});
        o.set_upper_bounds(5.0);
        o.set_min_objective(sphere_vfunc, &s);
        o.set_population(30);
        o.set_maxeval(3000);
        o.set_stopval(-1.0);  // unreachable: the budget ends both runs
    };
    Sphere sn, sm;
    nlopt::opt native(nlopt::GN_ESCH, 3);
    miso::opt ours(miso::GN_MISO, 3);
    configure(native, sn);
    configure(ours, sm);
    std::vector<double> xn(3, 1.0), xm(3, 1.0);
    double fn = 0.0, fm = 0.0;
    const nlopt::result rn = native.optimize(xn, fn);
    const nlopt::result rm = ours.optimize(xm, fm);
    CHECK(rn == nlopt::MAXEVAL_REACHED);
    CHECK(rm == nlopt::MAXEVAL_REACHED);
    CHECK(native.get_numevals() == 3000);
    CHECK(ours.get_numevals() == 3000);
    CHECK(sn.calls == 3000);
    CHECK(sm.calls == 3000);
    CHECK(fm < 1e-6);
    CHECK(fm == sm.best_f);
}

TEST_CASE("polish_method: 'auto' picks BOBYQA, SBPLX in 1-D, COBYLA with constraints; bad names fail first") {
    int calls = 0;
    miso::FunctionProblem box(
        [&calls](const Eigen::Ref<const miso::Vec>& x) {
            ++calls;
            return x.squaredNorm();
        },
        miso::Vec::Constant(3, -1.0), miso::Vec::Constant(3, 1.0));
    miso::FunctionProblem line([](const Eigen::Ref<const miso::Vec>& x) { return x.squaredNorm(); },
                               miso::Vec::Constant(1, -1.0), miso::Vec::Constant(1, 1.0));
    // min x0 + x1 subject to 1 - x0 x1 <= 0 on [0.1, 4]^2: the optimum (1, 1) lies on the constraint.
    miso::FunctionProblem disc([](const Eigen::Ref<const miso::Vec>& x) { return x[0] + x[1]; },
                               miso::Vec::Constant(2, 0.1), miso::Vec::Constant(2, 4.0));
    disc.with_constraints(1, [](const Eigen::Ref<const miso::Vec>& x, Eigen::Ref<miso::Vec> g) {
        g[0] = 1.0 - x[0] * x[1];
    });
    miso::RunOptions ro;
    ro.seed = 3;
    ro.max_iter = 50;
    ro.polish = true;
    CHECK(miso::make_optimizer("SO")->run(box, ro).polish_method == "LN_BOBYQA");
    CHECK(miso::make_optimizer("SO")->run(line, ro).polish_method == "LN_SBPLX");
    const auto c = miso::make_optimizer("SO")->run(disc, ro);
    CHECK(c.polish_method == "LN_COBYLA");
    // COBYLA stops on the constraint up to rounding (a violation of a few 1e-16).
    CHECK(c.violation <= 1e-12);
    CHECK(c.f == doctest::Approx(2.0).epsilon(1e-9));
    CHECK(c.nfev <= 30 * 51);
    // A method that cannot take constraints minimises the penalised fitness instead.
    ro.polish_method = "LN_NELDERMEAD";
    CHECK(miso::make_optimizer("SO")->run(disc, ro).polish_method == "LN_NELDERMEAD");

    // Gradient-based and two-level NLopt methods are refused before the first evaluation.
    for (const char* bad : {"LD_MMA", "LD_SLSQP", "GD_STOGO", "LN_AUGLAG", "AUGLAG", "G_MLSL_LDS", "LN_NOPE"}) {
        CAPTURE(bad);
        ro.polish_method = bad;
        calls = 0;
        CHECK_THROWS_WITH_AS(miso::make_optimizer("SO")->run(box, ro), doctest::Contains(bad), std::invalid_argument);
        CHECK(calls == 0);
    }
    ro.polish = false;  // the method is only checked when the polish is on
    CHECK_NOTHROW(miso::make_optimizer("SO")->run(box, ro));
}

TEST_CASE("opt: a run that found nothing is NLopt's FAILURE, never MAXEVAL_REACHED with opt_f = NaN") {
    struct Nan {
        static double f(unsigned, const double*, double*, void* data) {
            ++*static_cast<int*>(data);
            return std::nan("");
        }
    };
    for (const char* name : {"MISO", "GWO", "HHO"}) {
        CAPTURE(name);
        int calls = 0;
        miso::opt o(name, 3);
        o.set_lower_bounds(-1.0);
        o.set_upper_bounds(1.0);
        o.set_min_objective(Nan::f, &calls);
        o.set_maxeval(300);
        std::vector<double> x(3, 0.5);
        double f = 0.0;
        CHECK_THROWS_WITH_AS(o.optimize(x, f), doctest::Contains("no finite objective value was seen"),
                             std::runtime_error);
        CHECK(o.last_optimize_result() == nlopt::FAILURE);
        CHECK(calls == 300);
        CHECK(o.get_numevals() == 300);
    }
    // Time up before the first evaluation: FAILURE, not an optimum of -nan.
    Sphere s;
    miso::opt o = sphere_opt(2, s);
    o.set_maxtime(1e-300);
    std::vector<double> x(2, 0.25);
    double f = 7.0;
    CHECK_THROWS_WITH_AS(o.optimize(x, f), doctest::Contains("no point was evaluated"), std::runtime_error);
    CHECK(o.last_optimize_result() == nlopt::FAILURE);
    CHECK(o.get_numevals() == 0);
    CHECK(f == 7.0);  // untouched: there is no optimum to report
}

TEST_CASE("opt: set_stopval(NaN) and a maxeval below the population are refused") {
    Sphere s;
    miso::opt o = sphere_opt(2, s);
    CHECK_THROWS_WITH_AS(o.set_stopval(std::nan("")), "stopval must not be NaN", std::invalid_argument);
    o.set_stopval(-HUGE_VAL);  // -inf: off, as in NLopt
    o.set_maxeval(5);
    std::vector<double> x(2, 0.25);
    double f = 0.0;
    CHECK_THROWS_WITH_AS(o.optimize(x, f), doctest::Contains("max_evals 5 is smaller than the 30 evaluations"),
                         std::invalid_argument);
    CHECK(o.last_optimize_result() == nlopt::INVALID_ARGS);
    CHECK(s.calls == 0);
}
