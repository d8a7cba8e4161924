// An outside optimizer in the one run loop (core/external.hpp): registered at run time, run by
// name, its last batch cut at the budget, its parameters checked from its specs, its name unique.
#include <doctest/doctest.h>

#include <miso/miso.hpp>

#include <memory>
#include <string>
#include <vector>

namespace {

/// Asks `batch` uniform points of the box per iteration (the parameter), some outside the box.
class WideSearch final : public miso::ExternalSearch {
public:
    WideSearch(const miso::ExternalStart& s) : m_rng(s.seed), m_lo(s.lower), m_hi(s.upper), m_batch(s.values[0]) {}
    miso::Mat ask() override {
        miso::Mat X(m_lo.size(), static_cast<miso::Index>(m_batch));
        for (miso::Index j = 0; j < X.cols(); ++j)
            for (miso::Index d = 0; d < X.rows(); ++d) X(d, j) = m_rng.uniform(2 * m_lo[d] - m_hi[d], 2 * m_hi[d] - m_lo[d]);
        return X;
    }
    void tell(const miso::Mat& X, const miso::Vec& f, const miso::Vec&) override {
        told += X.cols();
        CHECK(f.size() == X.cols());
    }
    int told = 0;

private:
    miso::Rng m_rng;
    miso::Vec m_lo, m_hi;
    double m_batch;
};

miso::AlgorithmInfo wide_info(const std::string& name) {
    std::vector<miso::ParamSpec> specs{{"batch", "points per ask", 64.0, 1.0, 1000.0, true, {}}};
    miso::AlgorithmInfo info;
    info.name = name;
    info.summary = "uniform points of a box three times as wide";
    info.params = specs;
    info.make = [name, specs] {
        return std::make_unique<miso::ExternalAlgorithm>(
            name, "wide", specs, [](const miso::ExternalStart& s) { return std::make_unique<WideSearch>(s); });
    };
    return info;
}

struct Counting final : miso::Problem {
    mutable long long calls = 0;
    miso::Vec lo = miso::Vec::Constant(3, -1.0), hi = miso::Vec::Constant(3, 2.0);
    miso::Index dim() const override { return 3; }
    const miso::Vec& lower() const override { return lo; }
    const miso::Vec& upper() const override { return hi; }
    std::string name() const override { return "counting"; }
    double evaluate(const Eigen::Ref<const miso::Vec>& x) const override {
        ++calls;
        for (miso::Index d = 0; d < 3; ++d) CHECK((x[d] >= lo[d] && x[d] <= hi[d]));
        return x.squaredNorm();
    }
};

}  // namespace

TEST_CASE("external: registered, run by name, the budget exact, the same seed the same bits") {
    miso::register_algorithm(wide_info("test:wide"));
    bool listed = false;
    for (const auto& a : miso::all_algorithms()) listed = listed || a.name == "test:wide";
    CHECK(listed);
    for (long long budget : {1LL, 63LL, 64LL, 100LL, 257LL}) {
        Counting p;
        miso::RunOptions o;
        o.max_iter = 0;
        o.max_evals = budget;
        o.seed = 5;
        auto opt = miso::make_optimizer("TEST:WIDE");
        const miso::Result r = opt->run(p, o);
        CHECK(r.nfev == budget);
        CHECK(p.calls == budget);
        CHECK(r.status == miso::Status::maxeval_reached);
        const miso::Result again = miso::make_optimizer("test:wide")->run(p, o);
        CHECK(again.f == r.f);
        CHECK((again.x.array() == r.x.array()).all());
    }
    auto opt = miso::make_optimizer("test:wide");
    CHECK_THROWS_WITH_AS(opt->set_param("batch", 0.0),
                         "invalid value 0 for parameter 'batch' of test:wide: expected [1, 1000] (integer)",
                         std::invalid_argument);
    opt->set_param("batch", 5.0);
    Counting p;
    miso::RunOptions o;
    o.max_iter = 4;
    const miso::Result r = opt->run(p, o);
    CHECK(r.nfev == 25);  // the first ask is the initial iteration
    CHECK(r.nit == 4);

    CHECK_THROWS_AS(miso::register_algorithm(wide_info("Test:Wide")), std::invalid_argument);
    CHECK_THROWS_WITH_AS(miso::register_algorithm(wide_info("miso")),
                         "method name 'miso' is taken by the built-in method MISO", std::invalid_argument);
    CHECK(miso::unregister_algorithm("test:wide"));
    CHECK_FALSE(miso::unregister_algorithm("test:wide"));
    CHECK_THROWS_AS(miso::make_optimizer("test:wide"), std::invalid_argument);
}
