// An optimizer that lives outside the library, driven by ask/tell inside the one run loop.
//
// ExternalAlgorithm is an Optimizer whose iterate() asks an ExternalSearch for points,
// evaluates them through the run's Evaluator (clipping, budget, stopval, max_time, constraint
// handling, the best point) and tells the search their values. Everything a run reports
// (result fields, curves, time, statuses) therefore comes from Optimizer::run_into, exactly as
// for the built-in methods; the last batch is cut at the budget like theirs. A search is started
// once per run from the run's Rng (one 64-bit seed), the box, the evaluation budget and the
// method's parameter values. Methods of this kind are registered at run time
// (register_algorithm in algorithms/all.hpp); the Python binding makes them from Python
// optimizers (python/miso_cpp/plugins.py, docs/plugins.md).
#pragma once

#include "miso/core/optimizer.hpp"
#include "miso/core/params.hpp"
#include "miso/core/registry.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace miso {

/// What a search is started with.
struct ExternalStart {
    const Vec& lower;
    const Vec& upper;
    std::uint64_t seed;  ///< drawn from the run's Rng
    Index budget;        ///< evaluations the population phase may spend (0 = no evaluation budget)
    const std::vector<ParamSpec>& specs;
    const std::vector<double>& values;  ///< one per spec: the number, or the choice's index
};

/// One run of an outside optimizer.
class ExternalSearch {
public:
    virtual ~ExternalSearch() = default;
    /// The next points, D x k with k >= 1, one column per point.
    virtual Mat ask() = 0;
    /// Values of the points of the last ask (evaluated at their projection onto the box): f is
    /// what the run's constraint handler lets algorithms compare, v the violation it pairs with f
    /// (0 without constraints and under the penalty, which folds it into f).
    virtual void tell(const Mat& X, const Vec& f, const Vec& v) = 0;
    /// True once the search has ended by its own rule (the run then ends with status SUCCESS).
    virtual bool done() { return false; }
};

using ExternalSearchFactory = std::function<std::unique_ptr<ExternalSearch>(const ExternalStart&)>;

class ExternalAlgorithm final : public Optimizer {
public:
    ExternalAlgorithm(std::string name, std::string summary, std::vector<ParamSpec> specs, ExternalSearchFactory make)
        : m_name(std::move(name)), m_summary(std::move(summary)), m_specs(std::move(specs)), m_make(std::move(make)) {
        if (m_name.empty()) throw std::invalid_argument("an external method needs a name");
        if (!m_make) throw std::invalid_argument("external method '" + m_name + "' has no search factory");
        for (const auto& s : m_specs) {
            detail::check_param_value(s, s.default_value, m_name);
            m_values.push_back(s.default_value);
        }
    }

    std::string name() const override { return m_name; }
    std::string summary() const override { return m_summary; }
    std::unique_ptr<Optimizer> clone() const override {
        auto c = std::make_unique<ExternalAlgorithm>(m_name, m_summary, m_specs, m_make);
        c->m_values = m_values;
        return c;
    }

    std::vector<ParamSpec> param_specs() const override { return m_specs; }
    void set_param(const std::string& n, double v) override {
        const std::size_t i = find(n);
        detail::check_param_value(m_specs[i], v, m_name);
        m_values[i] = v;
    }
    void set_param_choice(const std::string& n, const std::string& c) override {
        const std::size_t i = find(n);
        const auto& choices = m_specs[i].choices;
        for (std::size_t k = 0; k < choices.size(); ++k)
            if (choices[k] == c) {
                m_values[i] = static_cast<double>(k);
                return;
            }
        std::string known;
        for (const auto& k : choices) known += (known.empty() ? "" : ", ") + k;
        throw std::invalid_argument("invalid choice '" + c + "' for parameter '" + n + "' of " + m_name +
                                    (choices.empty() ? ": it is not a choice parameter" : "; expected one of: " + known));
    }
    double get_param(const std::string& n) const override { return m_values[find(n)]; }
    std::string get_param_choice(const std::string& n) const override {
        const std::size_t i = find(n);
        if (m_specs[i].choices.empty())
            throw std::invalid_argument("parameter '" + n + "' of " + m_name + " is not a choice parameter");
        return m_specs[i].choices[static_cast<std::size_t>(m_values[i])];
    }

    /// The search chooses its own batches: no initial population, any budget of at least one
    /// evaluation, and pop_size does not reach it.
    Index min_pop_size() const override { return 1; }
    InitialPopulation initial_population(Index, Index) const override { return {1, "its first ask"}; }

protected:
    void initialize(Context& ctx) override {
        const ExternalStart start{ctx.lb, ctx.ub, ctx.rng.bits(), ctx.ev.options().max_evals, m_specs, m_values};
        m_search = m_make(start);
        if (!m_search) throw std::invalid_argument("method " + m_name + ": its factory returned no search");
        round(ctx);
    }
    void iterate(Context& ctx) override { round(ctx); }

private:
    std::size_t find(const std::string& n) const {
        for (std::size_t i = 0; i < m_specs.size(); ++i)
            if (m_specs[i].name == n) return i;
        std::string known;
        for (const auto& s : m_specs) known += (known.empty() ? "" : ", ") + s.name;
        throw std::invalid_argument("unknown parameter '" + n + "' for " + m_name + "; known parameters: " +
                                    (known.empty() ? "(none)" : known));
    }

    /// One ask, its evaluation and the tell.
    void round(Context& ctx) {
        if (m_search->done()) throw detail::StopRun{Status::success, m_name + " reported that it is done"};
        Mat X = m_search->ask();
        if (X.rows() != ctx.D || X.cols() < 1)
            throw std::invalid_argument("ask() of " + m_name + " returned " + std::to_string(X.cols()) +
                                        " points of dimension " + std::to_string(X.rows()) +
                                        "; expected at least one point of dimension " + std::to_string(ctx.D));
        for (Index j = 0; j < X.cols(); ++j)
            if (!X.col(j).allFinite())
                throw std::invalid_argument("ask() of " + m_name + " returned a non-finite coordinate in point " +
                                            std::to_string(j));
        ctx.ev.evaluate_batch(X, m_fit);  // clips X; stops the run mid-batch when the budget is spent
        m_X = std::move(X);
        Vec f(m_X.cols()), v(m_X.cols());
        for (Index j = 0; j < m_X.cols(); ++j) {
            f[j] = m_fit[static_cast<std::size_t>(j)].f;
            v[j] = m_fit[static_cast<std::size_t>(j)].v;
        }
        m_search->tell(m_X, f, v);
    }

    std::string m_name, m_summary;
    std::vector<ParamSpec> m_specs;
    std::vector<double> m_values;
    ExternalSearchFactory m_make;
    // Kept until the algorithm itself is destroyed (not at the end of its run): the search may hold
    // objects that must be released on the thread that owns the algorithm.
    std::unique_ptr<ExternalSearch> m_search;
};

namespace detail {

/// The methods registered at run time, after the built-in table (algorithms/all.hpp).
struct ExternalRegistry {
    std::mutex mutex;
    std::vector<AlgorithmInfo> entries;
};

inline ExternalRegistry& external_registry() {
    static ExternalRegistry r;
    return r;
}

}  // namespace detail
}  // namespace miso
