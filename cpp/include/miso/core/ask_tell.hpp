// Ask/tell: drive any registered algorithm from the caller's own evaluation loop.
//
// The algorithm is not rewritten. Its unchanged run (Optimizer::run_into: the one run loop,
// budget, history, diagnostics and polish) executes on a worker thread against a Problem
// whose evaluate/evaluate_batch publish the points and block until the caller tells their
// values. Only one side runs at a time: the constructor and tell() hand control to the worker
// and wait until it needs points again (or has finished), so the run is sequential and a seed
// gives the same bits as Optimizer::run. See docs/ask-tell.md.
#pragma once

#include "miso/core/optimizer.hpp"
#include "miso/core/problem.hpp"
#include "miso/core/result.hpp"

#include <cmath>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace miso {

/// What ask/tell needs to know of a problem without evaluating it.
struct AskTellProblem {
    Vec lower, upper;
    Index n_ineq = 0;                       ///< number of inequality constraints g(x) <= 0 told with f
    std::vector<Index> integer_variables;   ///< rounded in the reported x, as Optimizer::run does
    double feasibility_tolerance = 0.0;     ///< the problem's own tolerance (RunOptions::feasibility_tol < 0)
    std::string name = "ask_tell";

    /// The description of an existing problem (its evaluate is never called).
    static AskTellProblem like(const Problem& p) {
        AskTellProblem d;
        d.lower = p.lower();
        d.upper = p.upper();
        d.n_ineq = p.n_ineq();
        d.integer_variables = p.integer_variables();
        d.feasibility_tolerance = p.feasibility_tolerance();
        d.name = p.name();
        return d;
    }
};

/// The best point told so far (AskTell::best), in the order the run's result uses.
struct AskTellBest {
    Vec x;                   ///< integer variables rounded, as in the Result
    double f = inf;          ///< its objective value
    double violation = 0.0;  ///< its total violation Σ max(0, g_k)
    bool feasible = true;    ///< violation within the run's feasibility tolerance
    Index nfev = 0;          ///< evaluations told so far
};

/// Ask/tell interface to an Optimizer.
///
///     miso::AskTell at(miso::make_optimizer("MISO"), lower, upper, options);
///     while (!at.done()) {
///         const miso::Mat& X = at.ask();          // D x k, one column per point
///         miso::Vec f(X.cols());
///         for (Index j = 0; j < X.cols(); ++j) f[j] = my_simulation(X.col(j));
///         at.tell(X, f);                          // g (n_ineq x k) too on a constrained problem
///     }
///     miso::Result r = at.result();               // the same Result as Optimizer::run
///
/// Errors (std::invalid_argument): tell with the wrong shape, with points other than the asked
/// ones, without a pending ask (twice), after the run is done; result() before done(). An
/// exception thrown by the algorithm surfaces from the tell() (or the constructor) that ran it.
/// The destructor stops a run in progress and joins the worker thread.
class AskTell {
public:
    AskTell(std::unique_ptr<Optimizer> algorithm, AskTellProblem problem, RunOptions options)
        : m_alg(std::move(algorithm)), m_problem(*this, std::move(problem)), m_options(std::move(options)) {
        if (!m_alg) throw std::invalid_argument("AskTell: no algorithm");
        detail::check_bounds(m_problem.lower(), m_problem.upper());
        if (m_problem.n_ineq() < 0)
            throw std::invalid_argument("n_ineq must be >= 0, got " + std::to_string(m_problem.n_ineq()));
        // Validates the options the way run() does, before a thread exists.
        detail::check_run_options(m_problem, m_options, *m_alg);
        m_options.poll = nullptr;  // the caller's loop is the one to interrupt
        make_record();
        m_empty.resize(m_problem.dim(), 0);
        m_thread = std::thread([this] { work(); });
        wait_for_worker();
    }
    /// A box-constrained problem of dimension lower.size() with n_ineq inequality constraints.
    /// The algorithm comes from the caller (by name: miso::make_optimizer of algorithms/all.hpp),
    /// so the core does not depend on the registry.
    AskTell(std::unique_ptr<Optimizer> algorithm, Vec lower, Vec upper, RunOptions options, Index n_ineq = 0)
        : AskTell(std::move(algorithm), make_problem(std::move(lower), std::move(upper), n_ineq),
                  std::move(options)) {}

    AskTell(const AskTell&) = delete;
    AskTell& operator=(const AskTell&) = delete;

    ~AskTell() {
        {
            std::lock_guard<std::mutex> lk(m_mutex);
            m_stop_requested = true;
        }
        m_cv.notify_all();
        if (m_thread.joinable()) m_thread.join();
    }

    Index dim() const { return m_problem.dim(); }
    Index n_ineq() const { return m_problem.n_ineq(); }
    const Optimizer& algorithm() const { return *m_alg; }

    /// True when the run has ended (any stop, or an exception).
    bool done() const {
        std::lock_guard<std::mutex> lk(m_mutex);
        return m_state == State::finished;
    }

    /// The points the algorithm needs next, D x k (0 columns once done). Asking again before
    /// telling returns the same points.
    const Mat& ask() const {
        std::lock_guard<std::mutex> lk(m_mutex);
        return m_state == State::waiting ? m_request : m_empty;
    }

    /// Values of the asked points: f (k) and, on a constrained problem, g (n_ineq x k). Runs the
    /// algorithm until it needs its next points or ends.
    void tell(const Eigen::Ref<const Mat>& X, const Eigen::Ref<const Vec>& f, const Eigen::Ref<const Mat>& g = Mat()) {
        std::unique_lock<std::mutex> lk(m_mutex);
        check_tell_state();
        if (same_points(X, m_told_points) && !same_points(X, m_request))
            throw std::invalid_argument("tell(): these points were already told; tell each ask() once");
        if (X.rows() != m_request.rows() || X.cols() != m_request.cols())
            throw std::invalid_argument("tell(): X has shape " + shape(X) + " but ask() returned " + shape(m_request) +
                                        " (one column per point)");
        for (Index j = 0; j < X.cols(); ++j)
            if (!(X.col(j).array() == m_request.col(j).array()).all())
                throw std::invalid_argument("tell(): point " + std::to_string(j) +
                                            " is not the point ask() returned; tell the values of the asked points, "
                                            "in the asked order");
        tell_locked(lk, f, g);
    }

    /// Ends the run now (status FORCED_STOP unless it had already ended); result() then holds
    /// the best point told so far.
    void stop() {
        {
            std::lock_guard<std::mutex> lk(m_mutex);
            if (m_state == State::finished) return;
            m_stop_requested = true;
        }
        m_cv.notify_all();
        std::unique_lock<std::mutex> lk(m_mutex);
        m_cv.wait(lk, [this] { return m_state == State::finished; });
        lk.unlock();
        if (m_thread.joinable()) m_thread.join();
    }

    /// The run's Result, once done().
    const Result& result() const {
        std::lock_guard<std::mutex> lk(m_mutex);
        if (m_state != State::finished)
            throw std::invalid_argument("result(): the run is not done; keep asking and telling, or call stop()");
        return m_result;
    }

    /// Evaluations told so far.
    Index told() const {
        std::lock_guard<std::mutex> lk(m_mutex);
        return m_told;
    }

    /// The best point told so far, at any time after the first tell (false before it). Ranked by
    /// the record order of the run's constraint handler, the one its Result's best point uses, so
    /// once done() it is the Result's x, f, violation and feasibility.
    bool best(AskTellBest& out) const {
        std::lock_guard<std::mutex> lk(m_mutex);
        if (!m_record || !m_record->has_best()) return false;
        out.x = m_record->best_x();
        for (Index i : m_problem.integer_variables())
            if (i >= 0 && i < out.x.size()) out.x[i] = std::round(out.x[i]);
        out.f = m_record->best_f();
        out.violation = m_record->best_violation();
        out.feasible = m_record->best_feasible();
        out.nfev = m_told;
        return true;
    }

private:
    enum class State { running, waiting, finished };

    /// The Problem the algorithm runs against: each evaluation is a round trip to the caller.
    class Bridge final : public Problem {
    public:
        Bridge(AskTell& owner, AskTellProblem p) : m_owner(owner), m_p(std::move(p)) {}
        Index dim() const override { return m_p.lower.size(); }
        const Vec& lower() const override { return m_p.lower; }
        const Vec& upper() const override { return m_p.upper; }
        std::string name() const override { return m_p.name; }
        Index n_ineq() const override { return m_p.n_ineq; }
        std::vector<Index> integer_variables() const override { return m_p.integer_variables; }
        double feasibility_tolerance() const override { return m_p.feasibility_tolerance; }
        // Whole populations come in one ask wherever the algorithm evaluates them as a batch.
        bool has_batch_evaluation() const override { return true; }
        bool thread_safe() const override { return false; }

        double evaluate(const Eigen::Ref<const Vec>& x) const override {
            Vec f(1);
            m_owner.round_trip(x, f);
            return f[0];
        }
        void evaluate_batch(const Eigen::Ref<const Mat>& X, Eigen::Ref<Vec> f) const override {
            if (X.cols() > 0) m_owner.round_trip(X, f);
        }
        void constraints(const Eigen::Ref<const Vec>& x, Eigen::Ref<Vec> g) const override {
            m_owner.told_constraints(x, g);
        }

    private:
        AskTell& m_owner;
        AskTellProblem m_p;
    };

    /// The told values as a Problem: what the record Evaluator evaluates to rank them.
    class Told final : public Problem {
    public:
        explicit Told(const Bridge& p) : m_p(p) {}
        Index dim() const override { return m_p.dim(); }
        const Vec& lower() const override { return m_p.lower(); }
        const Vec& upper() const override { return m_p.upper(); }
        Index n_ineq() const override { return m_p.n_ineq(); }
        double feasibility_tolerance() const override { return m_p.feasibility_tolerance(); }
        double evaluate(const Eigen::Ref<const Vec>& x) const override {
            (void)x;
            return f;
        }
        void constraints(const Eigen::Ref<const Vec>& x, Eigen::Ref<Vec> out) const override {
            (void)x;
            out = g;
        }
        double f = inf;
        Vec g;

    private:
        const Bridge& m_p;
    };

    /// A second Evaluator, with the run's constraint handling and tolerance but no stops, keeps
    /// the best told point by the same record() as the run's own Evaluator (which lives inside
    /// the run and cannot be read while it runs).
    void make_record() {
        EvaluatorOptions eo = detail::evaluator_options(m_problem, m_options);
        eo.max_evals = 0;
        eo.stopval = -inf;
        eo.max_time = 0.0;
        eo.force_stop = nullptr;
        m_told_problem = std::make_unique<Told>(m_problem);
        m_record = std::make_unique<Evaluator>(*m_told_problem, eo);
        m_record->end_iterations();  // it ranks; it does not feed the handler's schedule
    }

    void record_told(const Eigen::Ref<const Vec>& f, const Eigen::Ref<const Mat>& g) {
        Vec x;
        for (Index j = 0; j < m_request.cols(); ++j) {
            x = m_request.col(j);
            m_told_problem->f = f[j];
            if (g.size() > 0) m_told_problem->g = g.col(j);
            m_record->evaluate(x);
        }
    }

    static AskTellProblem make_problem(Vec lower, Vec upper, Index n_ineq) {
        AskTellProblem p;
        p.lower = std::move(lower);
        p.upper = std::move(upper);
        p.n_ineq = n_ineq;
        return p;
    }

    static std::string shape(const Eigen::Ref<const Mat>& X) {
        return "(" + std::to_string(X.rows()) + ", " + std::to_string(X.cols()) + ")";
    }

    void work() {
        try {
            m_alg->run_into(m_problem, m_options, m_result);
        } catch (...) {
            m_error = std::current_exception();
        }
        {
            std::lock_guard<std::mutex> lk(m_mutex);
            m_state = State::finished;
        }
        m_cv.notify_all();
    }

    /// Waits until the worker needs points or has finished; rethrows the run's exception once.
    void wait_for_worker() {
        std::unique_lock<std::mutex> lk(m_mutex);
        m_cv.wait(lk, [this] { return m_state != State::running; });
        if (m_state == State::finished) {
            lk.unlock();
            if (m_thread.joinable()) m_thread.join();
            if (m_error) {
                std::exception_ptr e = m_error;
                m_error = nullptr;
                std::rethrow_exception(e);
            }
        }
    }

    void check_tell_state() const {
        if (m_state == State::finished) throw std::invalid_argument("tell(): the run is done; nothing was asked");
        if (m_state != State::waiting) throw std::invalid_argument("tell(): no pending ask");
    }

    static bool same_points(const Eigen::Ref<const Mat>& A, const Mat& B) {
        return A.rows() == B.rows() && A.cols() == B.cols() && B.cols() > 0 && (A.array() == B.array()).all();
    }

    void tell_locked(std::unique_lock<std::mutex>& lk, const Eigen::Ref<const Vec>& f, const Eigen::Ref<const Mat>& g) {
        const Index k = m_request.cols();
        if (f.size() != k)
            throw std::invalid_argument("tell(): " + std::to_string(f.size()) + " objective values for " +
                                        std::to_string(k) + " asked points");
        const Index m = m_problem.n_ineq();
        if (m > 0 || g.size() > 0) {
            if (g.rows() != m || g.cols() != k)
                throw std::invalid_argument("tell(): constraint values have shape " + shape(g) + ", expected (" +
                                            std::to_string(m) + ", " + std::to_string(k) +
                                            ") (n_ineq x points: one column per point)");
        }
        record_told(f, g);
        m_reply_f = f;
        m_reply_g = g;
        m_told += k;
        m_state = State::running;
        lk.unlock();
        m_cv.notify_all();
        wait_for_worker();
    }

    /// Worker side: publishes X (D x k) and blocks until its values are told.
    void round_trip(const Eigen::Ref<const Mat>& X, Eigen::Ref<Vec> f) {
        std::unique_lock<std::mutex> lk(m_mutex);
        if (m_stop_requested) throw detail::StopRun{Status::forced_stop, "stopped by AskTell::stop()"};
        m_request = X;
        m_cursor = 0;
        m_state = State::waiting;
        lk.unlock();
        m_cv.notify_all();
        lk.lock();
        m_cv.wait(lk, [this] { return m_state == State::running || m_stop_requested; });
        if (m_state != State::running) {
            m_state = State::running;
            throw detail::StopRun{Status::forced_stop, "stopped by AskTell::stop()"};
        }
        f = m_reply_f;
        m_told_points = std::move(m_request);
        m_request.resize(m_told_points.rows(), 0);
    }

    /// Worker side: the told g of x. The Evaluator asks for it right after each point's
    /// objective, in the batch's order; a search covers any other order within the batch.
    void told_constraints(const Eigen::Ref<const Vec>& x, Eigen::Ref<Vec> g) {
        const Index k = m_told_points.cols();
        for (Index s = 0; s < k; ++s) {
            const Index j = (m_cursor + s) % k;
            if ((m_told_points.col(j).array() == x.array()).all()) {
                g = m_reply_g.col(j);
                m_cursor = j + 1;
                return;
            }
        }
        throw std::logic_error("AskTell: constraint values requested for a point that was not told");
    }

    std::unique_ptr<Optimizer> m_alg;
    Bridge m_problem;
    RunOptions m_options;
    std::unique_ptr<Told> m_told_problem;
    std::unique_ptr<Evaluator> m_record;
    Result m_result;
    std::exception_ptr m_error;

    mutable std::mutex m_mutex;
    std::condition_variable m_cv;
    State m_state = State::running;
    bool m_stop_requested = false;
    Mat m_request;
    Mat m_told_points;
    Vec m_reply_f;
    Mat m_reply_g;
    Index m_cursor = 0;
    Index m_told = 0;
    Mat m_empty;
    std::thread m_thread;  // last: started after every member above exists
};

}  // namespace miso
