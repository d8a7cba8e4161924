// Limits every entry point keeps (Optimizer::run via make_optimizer, AskTell, miso::opt):
// sizes are bounded by what the budget and the memory limit allow (the sizing rule), a budget
// covers the method's real initial population, a bad box or value is refused early and names
// itself, and a stop reaches NLopt's long steps.
#include <doctest/doctest.h>
#include <miso/core/ask_tell.hpp>
#include <miso/miso.hpp>
#include <miso/nlopt/opt.hpp>

#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

using namespace miso;

namespace {

struct Sphere final : public Problem {
    explicit Sphere(Index d, double half_width = 5.0)
        : lo(Vec::Constant(d, -half_width)), hi(Vec::Constant(d, half_width)) {}
    Index dim() const override { return lo.size(); }
    const Vec& lower() const override { return lo; }
    const Vec& upper() const override { return hi; }
    double evaluate(const Eigen::Ref<const Vec>& x) const override {
        ++calls;
        if (record) points.push_back(x);
        return x.squaredNorm();
    }
    bool thread_safe() const override { return false; }
    Vec lo, hi;
    bool record = false;
    mutable long calls = 0;
    mutable std::vector<Vec> points;
};

/// The message of the std::invalid_argument that f throws ("" when it throws nothing).
template <class F>
std::string refusal(F f) {
    try {
        f();
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

double nlopt_objective(unsigned n, const double* x, double*, void* calls) {
    ++*static_cast<long*>(calls);
    double s = 0.0;
    for (unsigned i = 0; i < n; ++i) s += x[i] * x[i];
    return s;
}

/// miso::opt on the sphere in [-5, 5]^n with maxeval; returns the refusal's message.
std::string opt_refusal(const std::string& method, unsigned n, int maxeval, long& calls,
                        const std::vector<std::pair<const char*, double>>& params = {}) {
    return refusal([&] {
        miso::opt o(method, n);
        o.set_min_objective(nlopt_objective, &calls);
        o.set_lower_bounds(-5.0);
        o.set_upper_bounds(5.0);
        o.set_maxeval(maxeval);
        for (const auto& p : params) o.set_param(p.first, p.second);
        std::vector<double> x(n, 1.0);
        double f = 0.0;
        o.optimize(x, f);
    });
}

struct InitCase {
    std::string method;
    Index dim;
    Index n_init;        // the real initial population
    std::string source;  // where the message says it comes from
    std::vector<std::pair<const char*, double>> params;
};

}  // namespace

TEST_CASE("limits: max_evals below the real initial population is refused on every entry point, naming it") {
    const std::vector<InitCase> cases = {
        {"LSHADE", 10, 180, "N_init = round(r_Ninit * D) = round(18 * 10)", {}},
        {"LSHADE", 3, 54, "N_init = round(r_Ninit * D) = round(18 * 3)", {}},
        {"LSHADE", 4, 20, "N_init = round(r_Ninit * D) = round(5 * 4)", {{"r_Ninit", 5.0}}},
        {"jSO", 10, 182, "N_init = round(r_Ninit * ln(D) * sqrt(D)) with r_Ninit = 25, D = 10", {}},
        {"jSO", 20, 335, "N_init = round(r_Ninit * ln(D) * sqrt(D)) with r_Ninit = 25, D = 20", {}},
        {"CMAES", 30, 14, "lambda0 = 4 + floor(3 ln D) = 14 at D = 30", {}},
        {"nlopt:GN_ISRES", 10, 220, "NLopt's default population 20 (D + 1) = 220", {}},
        {"nlopt:GN_CRS2_LM", 5, 60, "NLopt's default population 10 (D + 1) = 60", {}},
        {"nlopt:GN_ESCH", 4, 40, "NLopt's default population 40", {}},
        {"nlopt:GN_ESCH", 4, 500, "population 500", {{"population", 500.0}}},
        {"nlopt:GN_DIRECT_L", 10, 21, "DIRECT-L's first sampling, 2 D + 1 = 21", {}},
    };
    for (const auto& c : cases) {
        CAPTURE(c.method);
        CAPTURE(c.dim);
        auto opt = make_optimizer(c.method);
        for (const auto& p : c.params) opt->set_param(p.first, p.second);
        const Index pop = 10;
        CHECK(opt->min_evals(pop, c.dim) == c.n_init);
        const std::string expected = "max_evals " + std::to_string(c.n_init - 1) + " is smaller than the " +
                                     std::to_string(c.n_init) + " evaluations of " + opt->name() +
                                     "'s initial population (";

        // Optimizer::run
        Sphere p(c.dim);
        RunOptions o;
        o.pop_size = pop;
        o.max_iter = 0;
        o.max_evals = c.n_init - 1;
        const std::string m1 = refusal([&] { opt->run(p, o); });
        CHECK(m1.find(expected) != std::string::npos);
        CHECK(m1.find(c.source) != std::string::npos);
        CHECK(p.calls == 0);
        CHECK(m1.find("(pop_size 10)") == std::string::npos);

        // AskTell
        const std::string m2 = refusal([&] { AskTell at(opt->clone(), AskTellProblem::like(p), o); });
        CHECK(m2 == m1);

        // miso::opt (its population is the run's pop_size: 30 by default)
        long calls = 0;
        const Index need = opt->min_evals(defaults::pop_size, c.dim);
        const std::string m3 =
            opt_refusal(c.method, static_cast<unsigned>(c.dim), static_cast<int>(need - 1), calls, c.params);
        CHECK(m3.find("max_evals " + std::to_string(need - 1) + " is smaller than the " + std::to_string(need) +
                      " evaluations of " + opt->name() + "'s initial population (") != std::string::npos);
        if (need == c.n_init) CHECK(m3.find(c.source) != std::string::npos);
        CHECK(calls == 0);

        // The real initial population is enough: the run is the method's, within its budget.
        o.max_evals = std::max(c.n_init, pop);
        const Result r = opt->run(p, o);
        CHECK(r.nfev <= o.max_evals);
        CHECK(r.nfev >= c.n_init);
    }
}

TEST_CASE("limits: the sizing rule caps what the budget cannot use and refuses memory beyond the limit") {
    SUBCASE("the rule itself") {
        CHECK(detail::sized("x", "opt", 100, 0, 10.0) == 100);
        CHECK(detail::sized("x", "opt", 100, 40, 10.0) == 40);
        CHECK(detail::sized("x", "opt", 30, 40, 10.0) == 30);
        const auto limit = static_cast<Index>(detail::kMaxSizedBytes / 8.0);
        CHECK(detail::sized("x", "opt", limit, 0, 1.0) == limit);
        const std::string m = refusal([&] { detail::sized("the thing", "its_option", limit + 1, 0, 1.0); });
        CHECK(m.find("the thing of " + std::to_string(limit + 1) + " members") != std::string::npos);
        CHECK(m.find("lower its_option") != std::string::npos);
        // Capped first, then checked: a size the budget caps fits.
        CHECK(detail::sized("x", "opt", 10 * limit, 1000, 1.0) == 1000);
    }
    SUBCASE("NLopt's population: refused below the budget, capped under max_iter, memory refused early") {
        for (const char* method : {"nlopt:GN_ESCH", "nlopt:GN_CRS2_LM", "nlopt:GN_ISRES"}) {
            CAPTURE(method);
            // population 10^7 with 100 evaluations: refused before any evaluation, naming population.
            auto opt = make_optimizer(method);
            opt->set_param("population", 1e7);
            Sphere p(10);
            RunOptions o;
            o.pop_size = 10;
            o.max_iter = 0;
            o.max_evals = 100;
            const std::string m = refusal([&] { opt->run(p, o); });
            CHECK(m.find("(population 10000000)") != std::string::npos);
            CHECK(refusal([&] { AskTell at(opt->clone(), AskTellProblem::like(p), o); }) == m);
            long calls = 0;
            CHECK(opt_refusal(method, 10, 100, calls, {{"population", 1e7}}).find("(population 10000000)") !=
                  std::string::npos);
            CHECK(calls == 0);

            // Under max_iter alone the run can make pop_size * T evaluations: a population of 10^7 is
            // capped there (no 10^7-point allocation), and it evaluates the first points of the
            // population it asked for, as a run whose budget covers that population does.
            o.max_evals = 0;
            o.max_iter = 12;
            o.seed = 5;
            const Result big = opt->run(p, o);
            CHECK(big.nfev == 120);
            Sphere a(10), b(10);
            a.record = b.record = true;
            auto first = make_optimizer(method);
            first->set_param("population", 200.0);
            first->run(a, o);  // capped at 120
            o.max_iter = 20;   // 200 evaluations: not capped
            first->run(b, o);
            REQUIRE(a.points.size() == 120);
            REQUIRE(b.points.size() == 200);
            for (std::size_t i = 0; i < a.points.size(); ++i) CHECK(a.points[i] == b.points[i]);

            // A population the budget could use but whose memory is beyond the limit: refused early.
            auto huge = make_optimizer(method);
            huge->set_param("population", 5e6);
            Sphere wide(100);
            RunOptions ow;
            ow.pop_size = 30;
            ow.max_iter = 1000000;
            const std::string mm = refusal([&] { huge->run(wide, ow); });
            CHECK(mm.find("'s population of 5000000 members needs about") != std::string::npos);
            CHECK(mm.find("lower population") != std::string::npos);
            CHECK(wide.calls == 0);
            CHECK(refusal([&] { AskTell at(huge->clone(), AskTellProblem::like(wide), ow); }) == mm);
        }
    }
    SUBCASE("L-SHADE and jSO: the archive is capped at the budget, more than a run can fill") {
        for (const char* method : {"LSHADE", "jSO"}) {
            CAPTURE(method);
            auto opt = make_optimizer(method);
            opt->set_param("r_arc", 1000.0);
            Sphere p(10);
            RunOptions o;
            o.pop_size = 10;
            o.max_iter = 0;
            o.max_evals = 1000;
            o.seed = 3;
            const Index n_init = opt->min_evals(10, 10);
            opt->run(p, o);
            const Index cap = o.max_evals;  // uncapped: round(1000 N_init)
            if (auto* l = dynamic_cast<LSHADE*>(opt.get())) {
                CHECK(l->initial_size() == n_init);
                CHECK(l->archive_capacity() <= cap);
                CHECK(l->archive_size() <= l->archive_capacity());
            } else if (auto* j = dynamic_cast<JSO*>(opt.get())) {
                CHECK(j->initial_size() == n_init);
                CHECK(j->archive_capacity() <= cap);
                CHECK(j->archive_size() <= j->archive_capacity());
            } else {
                FAIL("not an L-SHADE-family method");
            }
            // N_init's memory beyond the limit is refused before the run, naming r_Ninit.
            auto big = make_optimizer(method);
            big->set_param("r_Ninit", 1e4);
            Sphere wide(5000);
            RunOptions ow;
            ow.max_iter = 10;
            const std::string m = refusal([&] { big->run(wide, ow); });
            CHECK(m.find("lower r_Ninit") != std::string::npos);
            CHECK(wide.calls == 0);
        }
    }
    SUBCASE("CMA-ES: an IPOP restart never allocates more samples than the budget can evaluate") {
        // A flat objective ends every CMA-ES run at once (tolfun), so lambda grows by incpopsize at
        // every restart: 10, 1000, then 10^5, of which only the budget's rest can be evaluated.
        FunctionProblem flat([](const Eigen::Ref<const Vec>&) { return 1.0; }, Vec::Constant(10, -1.0),
                             Vec::Constant(10, 1.0), "flat");
        CMAES cma;
        cma.set_param("incpopsize", 100.0);
        RunOptions o;
        o.pop_size = 10;
        o.max_iter = 0;
        o.max_evals = 20000;
        const Result r = cma.run(flat, o);
        CHECK(r.nfev == 20000);
        REQUIRE(cma.runs().size() == 3);
        CHECK(cma.runs()[0].lambda == 10);
        CHECK(cma.runs()[1].lambda == 1000);
        const Index left = o.max_evals - cma.runs()[2].start_nfev;
        CHECK(cma.runs()[2].lambda == left + 1);
        CHECK(cma.runs()[2].lambda < 100000);
    }
}

TEST_CASE("limits: a box whose width overflows is refused early on every entry point, naming the bounds") {
    for (double w : {1e308, std::numeric_limits<double>::max(), 9e307}) {
        CAPTURE(w);
        const Vec lo = Vec::Constant(3, -w), hi = Vec::Constant(3, w);
        const std::string m0 = refusal([&] { detail::check_bounds(lo, hi); });
        CHECK(m0.find("bounds 0 [") != std::string::npos);
        CHECK(m0.find("overflows") != std::string::npos);
        CHECK(refusal([&] {
                  FunctionProblem f([](const Eigen::Ref<const Vec>&) { return 0.0; }, lo, hi);
              }) == m0);
        for (const char* method : {"nlopt:GN_ESCH", "MISO", "CMAES"}) {
            CAPTURE(method);
            RunOptions o;
            o.max_iter = 5;
            CHECK(refusal([&] { AskTell at(make_optimizer(method), lo, hi, o); }) == m0);
            long calls = 0;
            const std::string m = refusal([&] {
                miso::opt op(method, 3);
                op.set_min_objective(nlopt_objective, &calls);
                op.set_lower_bounds(-w);
                op.set_upper_bounds(w);
                std::vector<double> x(3, 0.0);
                double f = 0.0;
                op.optimize(x, f);
            });
            CHECK(m.find("overflows") != std::string::npos);
            CHECK(calls == 0);
        }
    }
    // A wide box whose width is still a finite double is accepted.
    CHECK(refusal([] { detail::check_bounds(Vec::Constant(2, -4e307), Vec::Constant(2, 4e307)); }).empty());
}

TEST_CASE("limits: every parameter table accepts exactly the range its refusal prints") {
    for (const auto& a : algorithms()) {
        CAPTURE(a.name);
        auto opt = make_optimizer(a.name);
        for (const auto& s : opt->param_specs()) {
            CAPTURE(s.name);
            CHECK(detail::accepts(s, s.default_value));
            const std::string range = detail::range_text(s);
            // The printed interval, read back: open at an infinite bound, closed otherwise.
            const std::string interval = range.substr(0, range.find(" (integer)"));
            const bool open_lo = interval.front() == '(';
            const bool open_hi = interval.back() == ')';
            CHECK(open_lo == !std::isfinite(s.min_value));
            CHECK(open_hi == !std::isfinite(s.max_value));
            std::vector<double> probes = {s.min_value, s.max_value, std::nextafter(s.min_value, -inf),
                                          std::nextafter(s.max_value, inf), inf, -inf, std::nan(""),
                                          s.default_value};
            for (double v : probes) {
                CAPTURE(v);
                const bool printed_in = std::isfinite(v) && (open_lo ? v > s.min_value : v >= s.min_value) &&
                                        (open_hi ? v < s.max_value : v <= s.max_value) &&
                                        (!s.integer || v == std::floor(v));
                auto fresh = make_optimizer(a.name);
                const std::string m = refusal([&] { fresh->set_param(s.name, v); });
                CHECK(m.empty() == printed_in);
                if (!m.empty()) CHECK(m.find("expected " + range) != std::string::npos);
            }
        }
    }
    CMAES cma;
    const std::string m = refusal([&] { cma.set_param("tolfun", inf); });
    CHECK(m.find("expected [0, inf)") != std::string::npos);
    CHECK(refusal([&] { cma.set_param("tolfun", 1e300); }).empty());
}

TEST_CASE("limits: every run option accepts exactly the range its refusal prints, and its default") {
    using miso::RunOptionKind;
    const double nan = std::nan("");
    const double inf = std::numeric_limits<double>::infinity();
    miso::detail::check_run_option_values(miso::RunOptions{});  // the defaults are inside the ranges
    for (const auto& s : miso::run_option_specs()) {
        CAPTURE(s.name);
        CHECK(!s.doc.empty());
        if (s.kind != RunOptionKind::real && s.kind != RunOptionKind::count) continue;
        const std::string range = miso::detail::run_option_range_text(s);
        for (double v : {s.min_value, s.max_value, nan, -inf, inf, s.min_value - 1, s.max_value + 1, 0.5, -1.0}) {
            CAPTURE(v);
            const bool low = v > s.min_value || (v == s.min_value && !s.min_open);
            const bool high = v < s.max_value || (v == s.max_value && !s.max_open);
            const bool integral = s.kind != RunOptionKind::count || v == std::floor(v);
            const bool accepted = !std::isnan(v) && ((low && high && integral) || v == s.unset);
            CHECK(miso::detail::run_option_accepts(s, v) == accepted);
            if (!accepted)
                CHECK(refusal([&] { miso::detail::check_run_option(s, v); }).find(s.name + " must be " + range + ", got ") == 0);
        }
        CHECK(range.find(s.min_open ? "(" : "[") != std::string::npos);
    }
}

TEST_CASE("limits: every miso::opt setter validates its value when it is set") {
    const double nan = std::nan("");
    miso::opt o("MISO", 3);
    CHECK(refusal([&] { o.set_maxtime(nan); }) == "maxtime must not be NaN");
    CHECK(refusal([&] { o.set_stopval(nan); }) == "stopval must not be NaN");
    CHECK(refusal([&] { o.set_ftol_rel(nan); }) == "ftol_rel must not be NaN");
    CHECK(refusal([&] { o.set_ftol_abs(nan); }) == "ftol_abs must not be NaN");
    CHECK(refusal([&] { o.set_xtol_rel(nan); }) == "xtol_rel must not be NaN");
    CHECK(refusal([&] { o.set_xtol_abs(nan); }) == "xtol_abs must not be NaN");
    CHECK(refusal([&] { o.set_xtol_abs(std::vector<double>{0.0, nan, 0.0}); }) == "xtol_abs must not be NaN");
    // The run options' one check (detail::check_run_option), with the messages minimize, Optimizer
    // and the grid give for the same values (tests/python/test_run_options.py).
    CHECK(refusal([&] { o.set_param("penalty", -1.0); }) == "penalty must be a real number in [0, inf), got -1");
    CHECK(refusal([&] { o.set_param("penalty", inf); }) == "penalty must be a real number in [0, inf), got inf");
    CHECK(refusal([&] { o.set_param("penalty_power", 0.0); }) ==
          "penalty_power must be a real number in (0, inf), got 0");
    CHECK(refusal([&] { o.set_param("polish_fraction", 1.0); }) ==
          "polish_fraction must be a real number in (0, 1), got 1");
    CHECK(refusal([&] { o.set_param("polish_fraction", nan); }).find("polish_fraction must be a real number in (0, 1)") ==
          0);
    CHECK(refusal([&] { o.set_param("polish", 2.0); }).find("invalid value 2 for polish") == 0);
    CHECK(refusal([&] { o.set_population(1); }).find("population must be 0 (the default) or in [") == 0);
    CHECK(refusal([&] { o.set_population(2000000); }).find("population must be 0 (the default) or in [") == 0);
    // NLopt's own meanings stay: a limit or tolerance <= 0 is "off", infinities are values.
    CHECK(refusal([&] { o.set_maxtime(-1.0); }).empty());
    CHECK(refusal([&] { o.set_ftol_rel(-1.0); }).empty());
    CHECK(refusal([&] { o.set_stopval(-inf); }).empty());
    CHECK(refusal([&] { o.set_maxeval(-5); }).empty());
    CHECK(refusal([&] { o.set_population(0); }).empty());
    CHECK(refusal([&] { o.set_population(50); }).empty());
    CHECK(o.get_population() == 50u);
    // The refused values left the settings as they were.
    CHECK(o.get_maxtime() == -1.0);
    CHECK(o.get_param("penalty", 0.0) == defaults::penalty);
}

TEST_CASE("limits: a stop reaches NLopt while it works between two points") {
    // ESCH draws its parents and offspring (here 2.5 x 5 x 10^4 points of 50 coordinates) before it
    // asks for its first point; the run's poll must be called meanwhile, and what it throws must end
    // the run before NLopt's first iteration is evaluated.
    for (bool thread_safe : {false, true}) {
        CAPTURE(thread_safe);
        std::atomic<long> calls{0};
        FunctionProblem p(
            [&calls](const Eigen::Ref<const Vec>& x) {
                ++calls;
                return x.squaredNorm();
            },
            Vec::Constant(50, -1.0), Vec::Constant(50, 1.0), "sphere", thread_safe);
        auto opt = make_optimizer("nlopt:GN_ESCH");
        opt->set_param("population", 5e4);
        RunOptions o;
        o.pop_size = 30;
        o.max_iter = 100000;
        long polls = 0;
        o.poll = [&polls] {
            if (++polls == 1) throw std::runtime_error("interrupted");
        };
        bool interrupted = false;
        try {
            opt->run(p, o);
        } catch (const std::runtime_error& e) {
            interrupted = std::string(e.what()) == "interrupted";
        }
        CHECK(interrupted);
        CHECK(polls == 1);
        CHECK(calls.load() < o.pop_size);  // stopped inside NLopt's first step, not after an iteration
    }
}

TEST_CASE("limits: through AskTell a budget of the real initial population and a few more is spent exactly") {
    // The threaded ask/tell path of the methods whose initial population is not pop_size, with the
    // best told point kept beside the run (AskTell::best).
    for (const char* method : {"LSHADE", "jSO", "CMAES", "nlopt:GN_ISRES", "nlopt:GN_CRS2_LM", "nlopt:GN_ESCH"}) {
        CAPTURE(method);
        Sphere p(4);
        RunOptions o;
        o.pop_size = 10;
        o.max_iter = 0;
        o.seed = 9;
        auto opt = make_optimizer(method);
        o.max_evals = opt->min_evals(o.pop_size, p.dim()) + 7;
        AskTell at(opt->clone(), AskTellProblem::like(p), o);
        AskTellBest best;
        CHECK_FALSE(at.best(best));
        while (!at.done()) {
            const Mat X = at.ask();
            Vec f(X.cols());
            for (Index j = 0; j < X.cols(); ++j) f[j] = p.evaluate(X.col(j));
            at.tell(X, f);
        }
        const Result& told = at.result();
        CHECK(told.nfev == o.max_evals);
        CHECK(p.calls == o.max_evals);
        REQUIRE(at.best(best));
        CHECK(best.f == told.f);
        CHECK(best.nfev == told.nfev);
        Sphere q(4);
        const Result direct = opt->run(q, o);
        CHECK(direct.f == told.f);
        CHECK(q.calls == p.calls);
    }
}
