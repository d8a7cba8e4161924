// The problem interface every objective is seen through.
#pragma once

#include "miso/core/types.hpp"

#include <cmath>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace miso {

/// A box-bounded single-objective problem, optionally with inequality constraints g(x) <= 0.
///
/// Implementations must be callable from several threads at once when `thread_safe()` is true
/// (the default): `evaluate` and `constraints` are const and must not mutate shared state.
/// Problems never count evaluations or clip points: the Evaluator does both.
class Problem {
public:
    virtual ~Problem() = default;

    virtual Index dim() const = 0;
    virtual const Vec& lower() const = 0;
    virtual const Vec& upper() const = 0;

    /// Objective value at x (x.size() == dim(), x inside the bounds).
    virtual double evaluate(const Eigen::Ref<const Vec>& x) const = 0;

    /// Objective of every column of X (dim() x n) into f (size n). Override for speed; the
    /// result must equal column-by-column `evaluate` (to rounding).
    virtual void evaluate_batch(const Eigen::Ref<const Mat>& X, Eigen::Ref<Vec> f) const {
        for (Index j = 0; j < X.cols(); ++j) f[j] = evaluate(X.col(j));
    }

    /// True when evaluate_batch is a real population evaluator (vectorised, one foreign call...).
    /// The Evaluator then evaluates populations with one evaluate_batch call; otherwise it calls
    /// evaluate point by point, so that an exception thrown part-way through a population still
    /// leaves every point evaluated before it counted and recorded.
    virtual bool has_batch_evaluation() const { return false; }

    /// Number of inequality constraints g_k(x) <= 0.
    virtual Index n_ineq() const { return 0; }
    /// Values of the inequality constraints at x into g (size n_ineq()).
    virtual void constraints(const Eigen::Ref<const Vec>& x, Eigen::Ref<Vec> g) const {
        (void)x;
        (void)g;
    }
    /// Indices of variables that take integer values (rounded by the problem itself inside
    /// evaluate/constraints; algorithms keep searching a continuous box).
    virtual std::vector<Index> integer_variables() const { return {}; }

    /// Total violation Σ max(0, g_k) up to which a point counts as feasible (e.g. to absorb the
    /// rounding of published optima); the run's feasibility_tol overrides it.
    virtual double feasibility_tolerance() const { return 0.0; }

    virtual std::string name() const { return "problem"; }
    /// Known optimal value (F* of a benchmark, best-known value of an engineering problem).
    virtual std::optional<double> optimum() const { return std::nullopt; }
    /// A known optimal point, when there is one.
    virtual std::optional<Vec> optimum_x() const { return std::nullopt; }
    /// False for objectives that must not be called concurrently (e.g. Python callables).
    virtual bool thread_safe() const { return true; }
};

namespace detail {

inline std::string fmt_double(double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
}

/// How check_bounds writes a number in its messages: fmt_double in C++; the Python binding
/// passes Python's repr, so that Python users read their own numbers (1.0, not 1).
using NumberFormat = std::string (*)(double);

/// Throws std::invalid_argument naming the first bad bound. The one bounds check of the library:
/// every problem, the Evaluator, the run loop and Python's minimize/Optimizer (through the
/// binding's check_bounds) use it.
inline void check_bounds(const Vec& lower, const Vec& upper, NumberFormat fmt = fmt_double) {
    if (lower.size() == 0) throw std::invalid_argument("dimension must be >= 1, got 0");
    if (lower.size() != upper.size())
        throw std::invalid_argument("bounds length mismatch: lower has " + std::to_string(lower.size()) +
                                    " entries, upper has " + std::to_string(upper.size()));
    for (Index i = 0; i < lower.size(); ++i) {
        if (!std::isfinite(lower[i]))
            throw std::invalid_argument("lower bound " + std::to_string(i) + " is not finite: " + fmt(lower[i]));
        if (!std::isfinite(upper[i]))
            throw std::invalid_argument("upper bound " + std::to_string(i) + " is not finite: " + fmt(upper[i]));
        if (lower[i] > upper[i])
            throw std::invalid_argument("lower bound " + std::to_string(i) + " (" + fmt(lower[i]) +
                                        ") > upper bound (" + fmt(upper[i]) + ")");
        // Every method draws points as lower + u * (upper - lower), and NLopt refuses such a box
        // (INVALID_ARGS): a range that overflows would give +inf and NaN coordinates.
        if (!std::isfinite(upper[i] - lower[i]))
            throw std::invalid_argument("bounds " + std::to_string(i) + " [" + fmt(lower[i]) + ", " + fmt(upper[i]) +
                                        "]: the range upper - lower overflows to inf; use a box whose width is a "
                                        "finite double");
    }
}

}  // namespace detail

/// A problem made of a callable and a box; the usual way to wrap user code.
class FunctionProblem final : public Problem {
public:
    using Objective = std::function<double(const Eigen::Ref<const Vec>&)>;
    using BatchObjective = std::function<void(const Eigen::Ref<const Mat>&, Eigen::Ref<Vec>)>;
    using Constraints = std::function<void(const Eigen::Ref<const Vec>&, Eigen::Ref<Vec>)>;

    FunctionProblem(Objective f, Vec lower, Vec upper, std::string name = "function", bool thread_safe = true)
        : m_f(std::move(f)), m_lower(std::move(lower)), m_upper(std::move(upper)), m_name(std::move(name)),
          m_thread_safe(thread_safe) {
        detail::check_bounds(m_lower, m_upper);
        if (!m_f) throw std::invalid_argument("objective function is empty");
    }

    /// Adds a population evaluator used by evaluate_batch.
    FunctionProblem& with_batch(BatchObjective fb) {
        m_fb = std::move(fb);
        return *this;
    }
    /// Adds n inequality constraints g(x) <= 0.
    FunctionProblem& with_constraints(Index n, Constraints g) {
        m_n_ineq = n;
        m_g = std::move(g);
        return *this;
    }

    Index dim() const override { return m_lower.size(); }
    const Vec& lower() const override { return m_lower; }
    const Vec& upper() const override { return m_upper; }
    double evaluate(const Eigen::Ref<const Vec>& x) const override { return m_f(x); }
    void evaluate_batch(const Eigen::Ref<const Mat>& X, Eigen::Ref<Vec> f) const override {
        if (m_fb)
            m_fb(X, f);
        else
            Problem::evaluate_batch(X, f);
    }
    bool has_batch_evaluation() const override { return static_cast<bool>(m_fb); }
    Index n_ineq() const override { return m_n_ineq; }
    void constraints(const Eigen::Ref<const Vec>& x, Eigen::Ref<Vec> g) const override {
        if (m_g) m_g(x, g);
    }
    std::string name() const override { return m_name; }
    bool thread_safe() const override { return m_thread_safe; }

private:
    Objective m_f;
    BatchObjective m_fb;
    Constraints m_g;
    Index m_n_ineq = 0;
    Vec m_lower, m_upper;
    std::string m_name;
    bool m_thread_safe;
};

}  // namespace miso
