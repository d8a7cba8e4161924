// SO and MISO specifics: phase schedule, budget, and the distributions of DF, CF, Lévy and
// Brownian steps (statistical tests with fixed seeds).
#include <doctest/doctest.h>
#include <miso/miso.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

using namespace miso;
using Phase = detail::SnakeState::Phase;
using MS = MultiStrategySnakeOptimizer;

namespace {

constexpr double pi = 3.14159265358979323846;

/// Kolmogorov-Smirnov statistic of a sample against a CDF.
double ks_statistic(std::vector<double> x, const std::function<double(double)>& cdf) {
    std::sort(x.begin(), x.end());
    const double n = static_cast<double>(x.size());
    double d = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double F = cdf(x[i]);
        d = std::max({d, std::abs(F - static_cast<double>(i) / n), std::abs(static_cast<double>(i + 1) / n - F)});
    }
    return d;
}
/// Critical value of the KS test at level 0.001 for n samples.
double ks_critical(std::size_t n) { return 1.95 / std::sqrt(static_cast<double>(n)); }

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

}  // namespace

TEST_CASE("SO phase schedule for T = 500") {
    SOParams p;
    int counts[3] = {0, 0, 0};
    Index last_exploration = 0, first_fight = 0;
    for (Index t = 1; t <= 500; ++t) {
        const Phase ph = detail::SnakeState::phase(p, t, 500, false);
        counts[static_cast<int>(ph)]++;
        if (ph == Phase::exploration) last_exploration = t;
        if (ph == Phase::fight_or_mate && first_fight == 0) first_fight = t;
    }
    CHECK(counts[0] == 153);  // t = 1..153
    CHECK(counts[1] == 102);  // t = 154..255
    CHECK(counts[2] == 245);  // t = 256..500
    CHECK(last_exploration == 153);
    CHECK(first_fight == 256);
}

TEST_CASE("MISO first half: which equations are reachable under each branch test") {
    MISOParams p;
    bool fight_under_temp = false, food_under_q = false;
    int explore = 0, food = 0;
    for (Index t = 1; t < 250; ++t) {
        const Phase a = detail::SnakeState::phase(p, t, 500, false);
        const Phase b = detail::SnakeState::phase(p, t, 500, true);
        fight_under_temp |= (a == Phase::fight_or_mate);
        food_under_q |= (b == Phase::food);
        explore += a == Phase::exploration;
        food += a == Phase::food;
    }
    CHECK_FALSE(fight_under_temp);  // Eqs. (17), (18) and eggs unreachable under Temp > 0.6
    CHECK_FALSE(food_under_q);      // Eq. (16) unreachable under the literal Q > 0.6
    CHECK(explore == 153);
    CHECK(food == 96);  // t = 154..249
}

TEST_CASE("budget of the paper's protocol: N(T+1) evaluations") {
    ClassicProblem p("sphere", 30, Vec::Constant(30, 3.0));
    RunOptions o;
    o.seed = 5;
    for (const char* m : {"SO", "MISO", "DSO", "LSO", "BSO"}) {
        CAPTURE(m);
        auto r = make_optimizer(m)->run(p, o);
        CHECK(r.nfev == 15030);
        CHECK(r.nit == 500);
        CHECK(r.history.best.size() == 501);
        CHECK(r.history.nfev.front() == 30);
    }
    // Odd N pairs the extra male with the last female and still costs N(T+1).
    o.pop_size = 31;
    auto r = make_optimizer("SO")->run(p, o);
    CHECK(r.nfev == 31 * 501);
}

TEST_CASE("DF of Eq. (14): range, mean and distribution") {
    MISOParams p;
    const Index T = 500;
    for (Index t : {Index(1), Index(100), Index(249)}) {
        CAPTURE(t);
        const double decay = 1.0 - static_cast<double>(t) / static_cast<double>(T);
        Rng rng(11 + static_cast<std::uint64_t>(t));
        std::vector<double> y;
        double mean = 0.0;
        const int n = 20000;
        for (int k = 0; k < n; ++k) {
            const double df = MS::disturbance_factor(p, rng.uniform(), t, T);
            CHECK(df >= decay);
            CHECK(df <= 2.0 * decay);
            y.push_back(df / decay - 1.0);  // = sin(2U)
            mean += df;
        }
        mean /= n;
        CHECK(mean == doctest::Approx((1.0 + (1.0 - std::cos(2.0)) / 2.0) * decay).epsilon(0.01));
        // sin(2U), U ~ U(0,1): CDF asin(y)/2 below sin 2, asin(y) + 1 - π/2 above.
        auto cdf = [](double v) {
            v = std::clamp(v, 0.0, 1.0);
            return v < std::sin(2.0) ? std::asin(v) / 2.0 : std::asin(v) + 1.0 - pi / 2.0;
        };
        CHECK(ks_statistic(y, cdf) < ks_critical(y.size()));
    }
    // The other readings of Eq. (14).
    MISOParams b = p, c = p;
    b.df_formula = MISOParams::DfFormula::sin_2pi_r;
    c.df_formula = MISOParams::DfFormula::half_sin_2pi_r;
    CHECK(MS::disturbance_factor(b, 0.25, 0, 500) == doctest::Approx(2.0));
    CHECK(MS::disturbance_factor(c, 0.25, 0, 500) == doctest::Approx(1.0));
    CHECK(MS::disturbance_factor(c, 0.75, 0, 500) == doctest::Approx(0.0));
}

TEST_CASE("CF of Eq. (20)") {
    CHECK(MS::convergence_factor(500, 500) == doctest::Approx(0.0));
    CHECK(MS::convergence_factor(250, 500) == doctest::Approx(std::cos(pi / 4) * 0.5));
    double prev = 1.0;
    for (Index t = 250; t <= 500; ++t) {
        const double cf = MS::convergence_factor(t, 500);
        CHECK(cf >= 0.0);
        CHECK(cf <= 0.3536);
        CHECK(cf <= prev + 1e-15);
        prev = cf;
    }
}

TEST_CASE("Levy steps of Eqs. (21)-(23): sigma, symmetry and scale") {
    CHECK(Rng::mantegna_sigma(1.5) == doctest::Approx(0.696575).epsilon(1e-6));
    MS miso;
    Rng rng(2024);
    std::vector<double> rl;
    int positive = 0;
    const int n = 40000;
    for (int k = 0; k < n; ++k) {
        // levy_step needs the sigma cached by initialize(); use the generator directly.
        const double step = 0.05 * 0.01 * rng.mantegna(1.5, Rng::mantegna_sigma(1.5));
        rl.push_back(std::abs(step));
        positive += step > 0;
    }
    std::sort(rl.begin(), rl.end());
    const double median = rl[n / 2];
    const double p99 = rl[static_cast<std::size_t>(0.99 * n)];
    CHECK(std::abs(positive - n / 2) < 4 * std::sqrt(n / 4.0));
    // Median |RL| ≈ 3.2e-4 and 99th percentile ≈ 5.9e-3 for RL = 0.05·0.01·Mantegna(1.5).
    CHECK(median == doctest::Approx(3.2e-4).epsilon(0.05));
    CHECK(p99 == doctest::Approx(5.9e-3).epsilon(0.12));
    // Mantegna's u is N(0, σ²): the numerator alone, tested through u·σ with |v| = 1 is not
    // observable, so test normal() itself against N(0,1).
    Rng g(77);
    std::vector<double> z;
    for (int k = 0; k < 20000; ++k) z.push_back(g.normal());
    CHECK(ks_statistic(z, normal_cdf) < ks_critical(z.size()));
}

TEST_CASE("Brownian steps of Eqs. (25)-(26) and the uniform generator") {
    Rng rng(31337);
    std::vector<double> rb, u;
    for (int k = 0; k < 20000; ++k) rb.push_back(0.05 * rng.normal());
    for (int k = 0; k < 20000; ++k) u.push_back(rng.uniform());
    CHECK(ks_statistic(rb, [](double x) { return normal_cdf(x / 0.05); }) < ks_critical(rb.size()));
    CHECK(ks_statistic(u, [](double x) { return std::clamp(x, 0.0, 1.0); }) < ks_critical(u.size()));
    for (double v : u) {
        CHECK(v >= 0.0);
        CHECK(v < 1.0);
    }
    Rng r2(1);
    std::vector<int> hits(7, 0);
    for (int k = 0; k < 70000; ++k) hits[static_cast<std::size_t>(r2.randint(7))]++;
    for (int h : hits) CHECK(std::abs(h - 10000) < 500);
}

TEST_CASE("the RNG is a fixed sequence (same numbers with every compiler)") {
    // xoshiro256++ seeded by splitmix64 from 42; the expected words come from an independent
    // implementation of the two published algorithms.
    Rng a(42);
    CHECK(a.bits() == 15021278609987233951ull);
    CHECK(a.bits() == 5881210131331364753ull);
    for (int k = 2; k < 999; ++k) a.bits();
    CHECK(a.bits() == 11812103565718292368ull);
    Rng b(42), c(42);
    for (int k = 0; k < 100; ++k) CHECK(b.normal() == c.normal());
}

TEST_CASE("MISO's second half moves every snake around the food") {
    // With all strategies on, every second-half candidate lies within CF·|RL|·(|RL||food| + |x|) of
    // the food: on a centred problem, after iteration T/2 the population contracts towards it.
    ClassicProblem p("sphere", 10, Vec::Constant(10, 20.0));
    RunOptions o;
    o.seed = 9;
    o.record_diagnostics = true;
    auto r = make_optimizer("MISO")->run(p, o);
    CHECK(r.history.diversity[499] < r.history.diversity[200]);
    CHECK(r.f < 1e-6);
    // The ablations differ from MISO and from SO.
    auto so = make_optimizer("SO")->run(p, o);
    for (const char* m : {"DSO", "LSO", "BSO"}) {
        auto v = make_optimizer(m)->run(p, o);
        CHECK(v.f != r.f);
        CHECK(v.f != so.f);
    }
    // DSO's second half is plain SO and LSO/BSO's first half is plain SO: same seed, same first half.
    auto lso = make_optimizer("LSO")->run(p, o);
    CHECK(lso.history.best[100] == so.history.best[100]);
    auto dso = make_optimizer("DSO")->run(p, o);
    CHECK(dso.history.best[100] == r.history.best[100]);
}

TEST_CASE("MISO options are reachable by name") {
    auto m = make_optimizer("MISO");
    CHECK(m->get_param_choice("branch_test") == "temp");
    m->set_param_choice("branch_test", "q");
    CHECK(m->get_param("branch_test") == 1.0);
    CHECK(m->get_param_choice("branch_test") == "q");
    CHECK_THROWS_WITH_AS(m->get_param_choice("levy_beta"), doctest::Contains("not a choice parameter"),
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(m->set_param_choice("branch_test", "bogus"), doctest::Contains("expected one of: temp, q"),
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(m->set_param("levy_beta", 3.0), doctest::Contains("invalid value 3 for parameter 'levy_beta'"),
                         std::invalid_argument);
    ClassicProblem p("rastrigin", 5);
    RunOptions o;
    o.max_iter = 100;
    for (const char* opt : {"df_formula", "df_granularity", "levy_generator", "update_scope", "egg_draw"}) {
        CAPTURE(opt);
        auto a = make_optimizer("MISO");
        a->set_param(opt, 1.0);
        auto ra = a->run(p, o);
        CHECK(std::isfinite(ra.f));
        CHECK(ra.nfev <= 30 * 101);
    }
}

TEST_CASE("exploration_bounds: the reference file's dimension-1 step versus each coordinate's own") {
    // Iteration 1 is exploration (Eq. 6): a candidate's coordinate j is a same-sex partner's
    // coordinate j plus at most c2 * (the bound range used). With x1 in [0, 1000], the
    // reference file's lb(1), ub(1) = 0, 1 cap that step at 0.05; per-dimension bounds at 50.
    FunctionProblem p([](const Eigen::Ref<const Vec>& x) { return 1.0 + x[0] + std::abs(x[1] - 500.0); },
                      (Vec(2) << 0.0, 0.0).finished(), (Vec(2) << 1.0, 1000.0).finished());
    RunOptions o;
    o.max_iter = 500;  // t = 1 of T = 500 explores; the budget stops the run after it
    o.max_evals = 60;
    o.seed = 11;
    o.record_positions = true;
    auto far_moves = [&](const char* choice) {
        auto so = make_optimizer("SO");
        so->set_param_choice("exploration_bounds", choice);
        const auto r = so->run(p, o);
        REQUIRE(r.history.positions.size() == 2);
        const Mat& X0 = r.history.positions[0];
        const Mat& X1 = r.history.positions[1];
        const Index N = X0.cols(), Nm = (N + 1) / 2;
        int moved = 0, far = 0;
        for (Index i = 0; i < N; ++i) {
            if (X1(1, i) == X0(1, i)) continue;
            ++moved;
            const Index first = i < Nm ? 0 : Nm, count = i < Nm ? Nm : N - Nm;
            double nearest = 1e300;
            for (Index k = first; k < first + count; ++k) nearest = std::min(nearest, std::abs(X1(1, i) - X0(1, k)));
            if (nearest > 0.05 + 1e-12) ++far;
        }
        REQUIRE(moved > 3);
        return far;
    };
    CHECK(far_moves("first_dimension") == 0);
    CHECK(far_moves("per_dimension") > 0);

    // With the same bounds in every coordinate the two readings are the same algorithm.
    ClassicProblem q("rastrigin", 4);
    RunOptions o2;
    o2.max_iter = 60;
    o2.seed = 5;
    for (const char* name : {"SO", "MISO"}) {
        CAPTURE(name);
        auto a = make_optimizer(name);
        auto b = make_optimizer(name);
        b->set_param_choice("exploration_bounds", "first_dimension");
        const auto ra = a->run(q, o2);
        const auto rb = b->run(q, o2);
        CHECK(ra.f == rb.f);
        CHECK(ra.x == rb.x);
    }
}

TEST_CASE("inverse_cbrt: x^(-1/3) to 1e-15 over the range Mantegna's v² can take") {
    double worst = 0.0;
    for (double e = -40.0; e <= 40.0; e += 0.001) {
        const double x = std::pow(10.0, e);
        const double ref = 1.0 / std::cbrt(x);
        worst = std::max(worst, std::abs(detail::inverse_cbrt(x) - ref) / ref);
    }
    CHECK(worst < 1e-15);
    CHECK(detail::inverse_cbrt(8.0) == doctest::Approx(0.5).epsilon(1e-15));
    CHECK(detail::inverse_cbrt(0.001) == doctest::Approx(10.0).epsilon(1e-15));
    // The step itself: u / |v|^(2/3) against the library's cube root on the same draws.
    Rng a(9), b(9);
    const double sigma = Rng::mantegna_sigma(1.5);
    for (int k = 0; k < 10000; ++k) {
        const double u = b.normal() * sigma, v = b.normal();
        const double step = a.mantegna(1.5, sigma);
        CHECK(step == doctest::Approx(u / std::cbrt(v * v)).epsilon(1e-14));
    }
}
