// The one path from an algorithm to the objective.
//
// Every evaluation of every algorithm goes through an Evaluator: it clips the point to the
// box (NLopt's guarantee: the objective is never called outside the bounds), calls the
// problem, applies the run's constraint handling, counts evaluations, keeps the best point
// seen so far, and stops the run (by throwing detail::StopRun) when a criterion is met. So a
// budget is exact, and a stop of any kind still leaves the best point here.
#pragma once

#include "miso/core/constraint_handler.hpp"
#include "miso/core/problem.hpp"
#include "miso/core/status.hpp"
#include "miso/core/types.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace miso {

namespace detail {

/// NaN compares false with everything, so as a threshold or limit it would silently mean "never"
/// (miso::opt's tolerances; the run options' own check is detail::check_run_option).
inline void check_not_nan(const char* option, double v) {
    if (std::isnan(v)) throw std::invalid_argument(std::string(option) + " must not be NaN");
}

}  // namespace detail

/// The Evaluator's share of a run's options, made from RunOptions that check_run_options has
/// checked (detail::evaluator_options).
struct EvaluatorOptions {
    /// Strict budget: no evaluation beyond it (0 = unlimited).
    Index max_evals = 0;
    /// Stop as soon as a feasible point with f <= stopval is found (-inf = off).
    double stopval = -inf;
    /// Wall-clock limit in seconds (<= 0 = off).
    double max_time = 0.0;
    /// The registered constraint handler (core/constraint_handler.hpp) the run uses, with its
    /// parameters; default ConstraintHandling{}, the static penalty.
    ConstraintHandling constraint_handling;
    /// Penalty coefficient and exponent of the static penalty when constraint_handling does not
    /// give them (and the polish's weight of v under every handler).
    double penalty = defaults::penalty;
    double penalty_power = defaults::penalty_power;
    /// A point is feasible when its total violation Σ max(0, g_k) is <= this.
    double feasibility_tol = 0.0;
    /// Set from another thread (or by the objective) to stop the run at the next evaluation.
    const std::atomic<bool>* force_stop = nullptr;
};

class Evaluator {
public:
    using Clock = std::chrono::steady_clock;

    Evaluator(const Problem& problem, EvaluatorOptions options)
        : m_problem(problem), m_opt(options), m_lower(problem.lower()), m_upper(problem.upper()),
          m_dim(problem.dim()), m_n_ineq(problem.n_ineq()), m_g(m_n_ineq), m_start(Clock::now()) {
        m_handler = make_constraint_handler(
            m_opt.constraint_handling,
            ConstraintSettings{m_n_ineq, m_opt.penalty, m_opt.penalty_power, m_opt.feasibility_tol, {}});
        m_observe = m_handler->observes_iterations();
        detail::check_bounds(m_lower, m_upper);
        if (m_lower.size() != m_dim)
            throw std::invalid_argument("problem dim() = " + std::to_string(m_dim) + " but its bounds have " +
                                        std::to_string(m_lower.size()) + " entries");
    }

    const Problem& problem() const { return m_problem; }
    const Vec& lower() const { return m_lower; }
    const Vec& upper() const { return m_upper; }
    Index dim() const { return m_dim; }
    const EvaluatorOptions& options() const { return m_opt; }

    Index nfev() const { return m_nfev; }
    /// Evaluations whose objective value was finite (the run reports failure when there were none).
    Index finite_count() const { return m_nfinite; }
    /// Changes the strict budget (0 = unlimited); the run loop extends it for the polish.
    void set_max_evals(Index n) { m_opt.max_evals = n; }
    /// Evaluations left in a strict budget (a large number when there is none).
    Index remaining() const { return m_opt.max_evals > 0 ? m_opt.max_evals - m_nfev : Index(1) << 60; }
    double elapsed() const { return std::chrono::duration<double>(Clock::now() - m_start).count(); }

    const ConstraintHandler& constraint_handler() const { return *m_handler; }

    /// Shows the handler iteration t of T (t = 0: after initialize) with what was evaluated
    /// since the previous call; the run loop calls it.
    void end_iteration(Index t, Index T) {
        m_handler->iteration(ConstraintIteration{t, T, m_n_ineq, m_obs_f, m_obs_v, m_obs_g});
        m_obs_f.clear();
        m_obs_v.clear();
        m_obs_g.clear();
    }
    /// The population phase is over (the polish follows): the handler sees no more iterations.
    void end_iterations() {
        m_observe = false;
        std::vector<double>().swap(m_obs_f);
        std::vector<double>().swap(m_obs_v);
        std::vector<double>().swap(m_obs_g);
    }

    /// Best point so far in the handler's record order, its raw objective and total violation.
    bool has_best() const { return m_best_x.size() > 0; }
    const Vec& best_x() const { return m_best_x; }
    Fitness best_fitness() const { return m_best_fit; }
    double best_f() const { return m_best_f; }
    double best_violation() const { return m_best_v; }
    bool best_feasible() const { return m_best_v <= m_opt.feasibility_tol; }

    /// Projects x onto the box. NaN coordinates (from 0·inf in an algorithm's formula) go to the
    /// lower bound, so no NaN ever reaches the objective.
    void clip(Eigen::Ref<Vec> x) const {
        for (Index i = 0; i < m_dim; ++i) {
            const double xi = x[i];
            if (!(xi >= m_lower[i]))
                x[i] = m_lower[i];
            else if (xi > m_upper[i])
                x[i] = m_upper[i];
        }
    }
    void clip_columns(Eigen::Ref<Mat> X) const {
        for (Index j = 0; j < X.cols(); ++j) clip(Eigen::Ref<Vec>(X.col(j)));
    }

    /// Clips x in place, evaluates it and returns what the algorithm compares.
    Fitness evaluate(Eigen::Ref<Vec> x) {
        check_before();
        clip(x);
        const double f = m_problem.evaluate(x);
        return record(x, f);
    }

    /// Clips the columns of X in place and evaluates them as one batch into out[0..cols).
    /// If the budget runs out part-way, the columns that fit are evaluated (and recorded) and
    /// the run stops.
    void evaluate_batch(Eigen::Ref<Mat> X, Fitness* out) {
        check_before();
        const Index n = X.cols();
        if (!m_problem.has_batch_evaluation()) {
            for (Index j = 0; j < n; ++j) out[j] = evaluate(X.col(j));
            return;
        }
        const Index allowed = std::min<Index>(n, remaining());
        clip_columns(X.leftCols(allowed));  // as point by point: a column the budget refuses stays as it was
        m_fbuf.resize(allowed);
        m_problem.evaluate_batch(X.leftCols(allowed), m_fbuf);
        m_defer_stopval = true;
        for (Index j = 0; j < allowed; ++j) out[j] = record(X.col(j), m_fbuf[j]);
        m_defer_stopval = false;
        if (m_stopval_hit) throw detail::StopRun{Status::stopval_reached, "stopval reached"};
        if (allowed < n) throw budget_exhausted();
    }
    void evaluate_batch(Eigen::Ref<Mat> X, std::vector<Fitness>& out) {
        out.resize(static_cast<std::size_t>(X.cols()));
        evaluate_batch(X, out.data());
    }

    /// Raw objective and constraint values g (n_ineq entries) of the latest single evaluation;
    /// the polish hands them to an NLopt method that takes constraints itself.
    double last_objective() const { return m_last_f; }
    /// What a polish without native constraints minimises at the latest single evaluation.
    double last_polish_objective() const {
        return m_handler->polish_objective(m_last_f_seen, m_g, m_last_v, m_last_key);
    }
    const Vec& last_constraints() const { return m_g; }

    /// Total violation Σ max(0, g_k) of x (no evaluation counted; used for reporting).
    double violation_of(const Eigen::Ref<const Vec>& x) {
        if (m_n_ineq == 0) return 0.0;
        m_problem.constraints(x, m_g);
        return total_violation(m_g);
    }

    /// Throws StopRun if a stopping criterion other than the iteration count is met now.
    void check_before() const {
        if (m_opt.force_stop && m_opt.force_stop->load(std::memory_order_relaxed))
            throw detail::StopRun{Status::forced_stop, "forced stop"};
        if (m_opt.max_evals > 0 && m_nfev >= m_opt.max_evals) throw budget_exhausted();
        if (m_opt.max_time > 0.0 && elapsed() >= m_opt.max_time)
            throw detail::StopRun{Status::maxtime_reached, "maximum time reached"};
    }

private:
    static detail::StopRun budget_exhausted() {
        return detail::StopRun{Status::maxeval_reached, "maximum number of evaluations reached"};
    }

    static double total_violation(const Vec& g) {
        double v = 0.0;
        for (Index k = 0; k < g.size(); ++k) {
            const double gk = g[k];
            if (gk > 0.0) v += gk;
            else if (std::isnan(gk)) return inf;
        }
        return v;
    }

    Fitness record(const Eigen::Ref<const Vec>& x, double f) {
        ++m_nfev;
        if (std::isfinite(f)) ++m_nfinite;
        m_last_f = f;
        double v = 0.0;
        if (m_n_ineq > 0) {
            m_problem.constraints(x, m_g);
            v = total_violation(m_g);
        }
        // NaN objectives rank last instead of poisoning comparisons: every handler sees them with an
        // infinite violation too (under Deb's rules a feasible point would otherwise beat every
        // infeasible one); the violation reported stays the measured one.
        const bool nan_f = std::isnan(f);
        const double f_seen = nan_f ? inf : f;
        const double v_seen = nan_f ? inf : v;
        const Fitness fit = m_handler->fitness(f_seen, m_g, v_seen);
        const Fitness key = m_handler->record_key(f_seen, m_g, v_seen, fit);
        m_last_f_seen = f_seen;
        m_last_v = v_seen;
        m_last_key = key;
        if (m_observe) observe(f_seen, v_seen);
        if (!has_best() || key < m_best_fit) {
            m_best_x = x;
            m_best_fit = key;
            m_best_f = f;
            m_best_v = v;
        }
        if (f <= m_opt.stopval && v <= m_opt.feasibility_tol) {
            m_stopval_hit = true;
            if (!m_defer_stopval) throw detail::StopRun{Status::stopval_reached, "stopval reached"};
        }
        return fit;
    }

    void observe(double f_seen, double v) {
        m_obs_f.push_back(f_seen);
        m_obs_v.push_back(v);
        for (Index k = 0; k < m_n_ineq; ++k) m_obs_g.push_back(m_g[k] > 0.0 ? m_g[k] : 0.0);
    }

    const Problem& m_problem;
    EvaluatorOptions m_opt;
    std::unique_ptr<ConstraintHandler> m_handler;
    bool m_observe = false;
    std::vector<double> m_obs_f, m_obs_v, m_obs_g;  ///< evaluations since the last end_iteration()
    Vec m_lower, m_upper;
    Index m_dim;
    Index m_n_ineq;
    Vec m_g;
    Vec m_fbuf;
    Clock::time_point m_start;
    Index m_nfev = 0;
    Index m_nfinite = 0;
    Vec m_best_x;
    Fitness m_best_fit;
    double m_best_f = inf;
    double m_best_v = 0.0;
    double m_last_f = inf;
    double m_last_f_seen = inf;
    double m_last_v = 0.0;
    Fitness m_last_key;
    bool m_stopval_hit = false;
    bool m_defer_stopval = false;
};

}  // namespace miso
