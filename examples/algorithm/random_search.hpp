// RS: random search, the worked example of docs/architecture.md ("Adding an algorithm").
//
// Each iteration redraws a share p_new of the population (never the best individual), uniformly
// in the box or in a box a tenth of the range wide around the best point, and evaluates the
// population as one batch. tests/cpp/test_worked_example.cpp registers it with its tags and runs
// the registry's checks on it.
#pragma once

#include "miso/core/optimizer.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace miso::example {

struct RSParams {
    enum class Draw { uniform, around_best };  // a choice parameter: an enum named as its choices
    double p_new = 1.0;                        ///< share of the population redrawn per iteration
    Draw draw = Draw::uniform;                 ///< "uniform" in the box, or "around_best"

    void check() const {
        if (!(p_new >= 0.0 && p_new <= 1.0))
            throw std::invalid_argument("p_new must be in [0, 1], got " + detail::fmt_double(p_new));
    }

    static const detail::ParamTable<RSParams>& table() {
        static const detail::ParamTable<RSParams> t = [] {
            detail::ParamTable<RSParams> p;
            p.add(&RSParams::p_new, "p_new", "share of the population redrawn per iteration", 0.0, 1.0)
                .add_choice(&RSParams::draw, "draw",
                            "uniform in the box, or around_best: in a box a tenth of the range wide around the best",
                            {{"uniform", Draw::uniform}, {"around_best", Draw::around_best}});
            return p;
        }();
        return t;
    }
};

class RandomSearch final : public Algorithm<RandomSearch, RSParams> {
public:
    using Algorithm::Algorithm;
    std::string name() const override { return "RS"; }
    std::string summary() const override { return "random search (the worked example of an algorithm)"; }

protected:
    void initialize(Context& ctx) override { evaluated_random_population(ctx, m_X, m_fit); }

    void iterate(Context& ctx) override {
        const Index best = static_cast<Index>(std::min_element(m_fit.begin(), m_fit.end()) - m_fit.begin());
        const Vec centre = m_X.col(best);
        for (Index i = 0; i < ctx.N; ++i) {
            if (i == best || !(ctx.rng.uniform() < m_p.p_new)) continue;  // every draw through ctx.rng
            if (m_p.draw == Params::Draw::uniform) {
                ctx.rng.uniform_in_box(m_X.col(i), ctx.lb, ctx.ub);
                continue;
            }
            for (Index j = 0; j < ctx.D; ++j) {
                const double half = 0.05 * (ctx.ub[j] - ctx.lb[j]);
                const double x = centre[j] + half * (2.0 * ctx.rng.uniform() - 1.0);
                m_X(j, i) = std::clamp(x, ctx.lb[j], ctx.ub[j]);
            }
        }
        ctx.ev.evaluate_batch(m_X, m_fit);
    }
};

}  // namespace miso::example
