// The worked example of docs/architecture.md ("Adding an algorithm"): examples/algorithm/random_search.hpp
// registered with the tags the page gives it, then run through the registry as every method is (by name,
// with its parameter table, through miso::opt), so the page's example is code that compiles and keeps the
// contract.
#include <doctest/doctest.h>

#include <miso/miso.hpp>

#include "../../examples/algorithm/random_search.hpp"

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace {

struct ShiftedSphere final : miso::Problem {
    mutable long long calls = 0;
    miso::Vec lo = miso::Vec::Constant(4, -5.0), hi = miso::Vec::Constant(4, 5.0);
    miso::Index dim() const override { return 4; }
    const miso::Vec& lower() const override { return lo; }
    const miso::Vec& upper() const override { return hi; }
    double evaluate(const Eigen::Ref<const miso::Vec>& x) const override {
        ++calls;
        for (miso::Index d = 0; d < 4; ++d) CHECK((x[d] >= lo[d] && x[d] <= hi[d]));
        return (x.array() - 1.25).square().sum();
    }
};

}  // namespace

TEST_CASE("worked example: RS registered with its tags runs as every registry method does") {
    // The entry the page adds to algorithms/all.hpp, registered at run time here.
    miso::register_algorithm(miso::make_info([] { return std::make_unique<miso::example::RandomSearch>(); }, {"sota"}));
    const auto all = miso::all_algorithms();
    const auto it = std::find_if(all.begin(), all.end(), [](const miso::AlgorithmInfo& a) { return a.name == "RS"; });
    REQUIRE(it != all.end());
    CHECK(it->tags == std::vector<std::string>{"sota"});
    REQUIRE(it->params.size() == 2);
    CHECK(it->params[0].name == "p_new");
    CHECK(it->params[1].choices == std::vector<std::string>{"uniform", "around_best"});

    for (const char* draw : {"uniform", "around_best"}) {
        CAPTURE(draw);
        ShiftedSphere p;
        miso::RunOptions o;
        o.pop_size = 12;
        o.max_iter = 0;
        o.max_evals = 600;
        o.seed = 11;
        auto opt = miso::make_optimizer("rs");
        opt->set_param_choice("draw", draw);
        CHECK(opt->get_param_choice("draw") == draw);
        const miso::Result r = opt->run(p, o);
        CHECK(r.nfev == 600);
        CHECK(p.calls == 600);
        CHECK(r.f < 8.0);  // 600 points of a 4-D box find a point near (1.25, ..., 1.25)
        auto again = miso::make_optimizer("RS");
        again->set_param_choice("draw", draw);
        const miso::Result r2 = again->run(p, o);
        CHECK(r2.f == r.f);
        CHECK((r2.x.array() == r.x.array()).all());
    }

    miso::opt nl("RS", 4);
    nl.set_lower_bounds(std::vector<double>(4, -5.0));
    nl.set_upper_bounds(std::vector<double>(4, 5.0));
    nl.set_min_objective([](const std::vector<double>& x, std::vector<double>&, void*) { return x[0] * x[0] + x[1] * x[1]; },
                         nullptr);
    nl.set_maxeval(300);
    std::vector<double> x(4, 0.5);
    double f = 0.0;
    nl.optimize(x, f);
    CHECK(nl.get_numevals() == 300);

    auto opt = miso::make_optimizer("RS");
    CHECK_THROWS_WITH_AS(opt->set_param("p_new", 1.5), "invalid value 1.5 for parameter 'p_new' of RS: expected [0, 1]",
                         std::invalid_argument);
    CHECK(miso::unregister_algorithm("RS"));
}
