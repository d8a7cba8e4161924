// miso::AskTell: for every registered algorithm, driving the run by ask/tell gives exactly the
// Result of Optimizer::run with the same seed; and every misuse is a clear error.
#include <doctest/doctest.h>
#include <miso/miso.hpp>

#include <dirent.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

using namespace miso;

namespace {

/// Threads of this process (Linux: the entries of /proc/self/task); -1 where that is missing.
long thread_count() {
    DIR* d = opendir("/proc/self/task");
    if (!d) return -1;
    long n = 0;
    while (const dirent* e = readdir(d))
        if (e->d_name[0] != '.') ++n;
    closedir(d);
    return n;
}

/// Evaluates each asked point with the problem's own evaluate/constraints, as run() does.
Result drive(AskTell& at, const Problem& p, std::vector<Index>* sizes = nullptr) {
    while (!at.done()) {
        const Mat& X = at.ask();
        REQUIRE(X.cols() > 0);
        if (sizes) sizes->push_back(X.cols());
        Vec f(X.cols());
        Mat g(p.n_ineq(), X.cols());
        for (Index j = 0; j < X.cols(); ++j) {
            f[j] = p.evaluate(X.col(j));
            if (p.n_ineq() > 0) p.constraints(X.col(j), g.col(j));
        }
        at.tell(X, f, g);
    }
    CHECK(at.ask().cols() == 0);
    return at.result();
}

void check_same(const Result& a, const Result& b) {
    CHECK(a.x == b.x);
    CHECK(a.f == b.f);
    CHECK(a.nfev == b.nfev);
    CHECK(a.nit == b.nit);
    CHECK(a.status == b.status);
    CHECK(a.violation == b.violation);
    CHECK(a.feasible == b.feasible);
    CHECK(a.polish_nfev == b.polish_nfev);
    CHECK(a.polish_method == b.polish_method);
    CHECK(a.history.nfev == b.history.nfev);
    CHECK(a.history.best == b.history.best);
    CHECK(a.history.diversity == b.history.diversity);
    CHECK(a.history.mean_fitness == b.history.mean_fitness);
}

struct Case {
    const char* label;
    Index max_iter;
    Index max_evals;
    bool polish;
};

const Case cases[] = {
    {"max_iter", 6, 0, false},
    {"max_evals", 0, 157, false},
    {"max_iter + polish", 6, 0, true},
    {"max_evals + polish", 0, 211, true},
};

}  // namespace

TEST_CASE("ask/tell equals run for every registered algorithm") {
    ClassicProblem rastrigin("rastrigin", 4, Vec::Constant(4, 0.7));
    auto spring = make_engineering("spring", "");
    for (const auto& info : algorithms()) {
        for (const Case& c : cases) {
            for (const Problem* p : {static_cast<const Problem*>(&rastrigin), static_cast<const Problem*>(spring.get())}) {
                CAPTURE(info.name);
                CAPTURE(std::string(c.label));
                CAPTURE(p->name());
                RunOptions o;
                o.pop_size = 12;
                o.max_iter = c.max_iter;
                o.max_evals = c.max_evals;
                o.polish = c.polish;
                o.seed = 20261216;
                o.record_diagnostics = true;
                if (p->n_ineq() > 0) o.constraint_handling = ConstraintHandling::deb;
                const Result direct = info.make()->run(*p, o);
                AskTell at(info.make(), AskTellProblem::like(*p), o);
                AskTellBest best;
                CHECK_FALSE(at.best(best));  // nothing told yet
                const Result told = drive(at, *p);
                check_same(direct, told);
                CHECK(at.told() == direct.nfev);
                // Once done, the best told point is the Result's.
                REQUIRE(at.best(best));
                CHECK(best.x == direct.x);
                CHECK(best.f == direct.f);
                CHECK(best.violation == direct.violation);
                CHECK(best.feasible == direct.feasible);
                CHECK(best.nfev == direct.nfev);
            }
        }
    }
}

TEST_CASE("ask/tell: the penalty handling and stopval-free max_evals on a constrained problem") {
    auto truss = make_engineering("rolling_bearing", "");  // integer variable Z, rounded in x
    for (const auto& info : algorithms()) {
        CAPTURE(info.name);
        RunOptions o;
        o.pop_size = 10;
        o.max_iter = 0;
        // A budget that ends inside a generation and covers the method's real initial population
        // (L-SHADE's, jSO's and ISRES's exceed 123 at D = 10).
        o.max_evals = std::max<Index>(123, info.make()->min_evals(o.pop_size, truss->dim()) + 23);
        o.seed = 7;
        const Result direct = info.make()->run(*truss, o);
        AskTell at(info.make(), AskTellProblem::like(*truss), o);
        check_same(direct, drive(at, *truss));
    }
}

TEST_CASE("ask/tell: misuse is a clear std::invalid_argument") {
    RunOptions o;
    o.pop_size = 6;
    o.max_iter = 3;
    o.seed = 1;
    const Vec lo = Vec::Constant(3, -1.0), hi = Vec::Constant(3, 2.0);
    AskTell at(make_optimizer("GWO"), lo, hi, o);
    REQUIRE_FALSE(at.done());
    const Mat X = at.ask();
    CHECK(X.rows() == 3);
    CHECK(X.cols() == 6);
    CHECK(at.ask() == X);  // asking again returns the same pending points
    CHECK_THROWS_WITH_AS(at.result(), doctest::Contains("not done"), std::invalid_argument);
    Vec f = X.colwise().squaredNorm().transpose();
    CHECK_THROWS_WITH_AS(at.tell(X, Vec(f.head(5))), doctest::Contains("5 objective values for 6"),
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(at.tell(Mat(X.leftCols(4)), Vec(f.head(4))), doctest::Contains("shape (3, 4)"),
                         std::invalid_argument);
    Mat moved = X;
    moved(1, 2) += 1e-9;
    CHECK_THROWS_WITH_AS(at.tell(moved, f), doctest::Contains("point 2 is not the point"), std::invalid_argument);
    CHECK_THROWS_WITH_AS(at.tell(X, f, Mat::Zero(1, 6)), doctest::Contains("constraint values have shape (1, 6)"),
                         std::invalid_argument);
    at.tell(X, f);
    CHECK_THROWS_WITH_AS(at.tell(X, f), doctest::Contains("already told"), std::invalid_argument);
    while (!at.done()) {
        const Mat& Y = at.ask();
        at.tell(Y, Y.colwise().squaredNorm().transpose());
    }
    CHECK_THROWS_WITH_AS(at.tell(X, f), doctest::Contains("the run is done"), std::invalid_argument);
    FunctionProblem sq([](const Eigen::Ref<const Vec>& x) { return x.squaredNorm(); }, lo, hi);
    const Result direct = make_optimizer("GWO")->run(sq, o);
    CHECK(at.result().nfev == direct.nfev);
    CHECK(at.result().x == direct.x);
    CHECK(at.result().status == Status::success);

    // Bad options fail in the constructor, before any point is asked.
    RunOptions bad = o;
    bad.pop_size = 1;
    CHECK_THROWS_AS(AskTell(make_optimizer("GWO"), lo, hi, bad), std::invalid_argument);
    CHECK_THROWS_AS(AskTell(make_optimizer("nope"), lo, hi, o), std::invalid_argument);
    CHECK_THROWS_AS(AskTell(make_optimizer("GWO"), lo, Vec::Constant(2, 1.0), o), std::invalid_argument);
    AskTell constrained(make_optimizer("GWO"), lo, hi, o, 2);
    const Mat Z = constrained.ask();
    CHECK_THROWS_WITH_AS(constrained.tell(Z, Vec::Zero(Z.cols())), doctest::Contains("expected (2, 6)"),
                         std::invalid_argument);
}

TEST_CASE("ask/tell: stop, abandonment and exceptions of the algorithm") {
    RunOptions o;
    o.pop_size = 8;
    o.max_iter = 50;
    o.seed = 3;
    const Vec lo = Vec::Constant(2, -1.0), hi = Vec::Constant(2, 1.0);
    SUBCASE("stop() keeps the best point told") {
        AskTell at(make_optimizer("MISO"), lo, hi, o);
        const Mat X = at.ask();
        Vec f = X.colwise().squaredNorm().transpose();
        at.tell(X, f);
        at.stop();
        CHECK(at.done());
        const Result& r = at.result();
        CHECK(r.status == Status::forced_stop);
        CHECK(r.nfev == 8);
        Index best = 0;
        f.minCoeff(&best);
        CHECK(r.x == X.col(best));
        at.stop();  // a second stop is harmless
    }
    SUBCASE("an abandoned run is joined by the destructor") {
        const long before = thread_count();
        REQUIRE(before > 0);
        for (int i = 0; i < 20; ++i) {
            AskTell at(make_optimizer("SO"), lo, hi, o);
            const Mat X = at.ask();
            at.tell(X, X.colwise().sum().transpose());
            CHECK(!at.done());
            CHECK(thread_count() == before + 1);  // the run's worker, alive while the run is
        }
        CHECK(thread_count() == before);  // every worker has ended
    }
    SUBCASE("the user callback's exception surfaces from tell") {
        RunOptions oc = o;
        oc.callback = [](const IterationState& s) -> bool {
            if (s.nit == 2) throw std::runtime_error("callback failed at 2");
            return false;
        };
        AskTell at(make_optimizer("WOA"), lo, hi, oc);
        bool thrown = false;
        try {
            while (!at.done()) {
                const Mat& X = at.ask();
                at.tell(X, X.colwise().squaredNorm().transpose());
            }
        } catch (const std::runtime_error& e) {
            thrown = std::string(e.what()) == "callback failed at 2";
        }
        CHECK(thrown);
        CHECK(at.done());
        CHECK(at.result().nit == 2);
    }
    SUBCASE("NaN values rank last, as in run()") {
        FunctionProblem p([](const Eigen::Ref<const Vec>& x) { return x[0] > 0.0 ? std::nan("") : x.squaredNorm(); },
                          lo, hi);
        const Result direct = make_optimizer("SCA")->run(p, o);
        AskTell at(make_optimizer("SCA"), AskTellProblem::like(p), o);
        check_same(direct, drive(at, p));
    }
}
