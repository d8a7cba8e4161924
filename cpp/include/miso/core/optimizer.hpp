// The Optimizer base class and the one run loop every algorithm shares.
//
// An algorithm implements initialize() and iterate(); run() validates the inputs, seeds the
// run's Rng, drives the iterations, records the history, calls the callback, handles every
// stop, optionally polishes the best point inside the same budget (core/polish.hpp, the only
// core header that sees NLopt), and builds the Result.
#pragma once

#include "miso/core/defaults.hpp"
#include "miso/core/diagnostics.hpp"
#include "miso/core/evaluator.hpp"
#include "miso/core/params.hpp"
#include "miso/core/polish.hpp"
#include "miso/core/problem.hpp"
#include "miso/core/result.hpp"
#include "miso/core/rng.hpp"
#include "miso/core/run_options.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace miso {

/// What a callback sees after each iteration.
struct IterationState {
    Index nit;
    Index nfev;
    double best_f;
    const Vec& best_x;
    const Mat& population;               ///< D x N
    const std::vector<Fitness>& fitness;  ///< N
};

struct RunOptions {
    /// N: number of individuals.
    Index pop_size = defaults::pop_size;
    /// T: number of iterations (the paper's protocol). 0 = derive it from max_evals.
    Index max_iter = defaults::max_iter;
    /// Strict evaluation budget (0 = none). The run stops mid-iteration when it is spent. With
    /// max_iter = 0 the run spends exactly this budget (docs/architecture.md, "Budgets and
    /// stopping"); it must cover the initial population (Optimizer::min_evals).
    Index max_evals = 0;
    /// Stop at the first feasible point with f <= stopval (-inf = off; NaN is refused).
    double stopval = -inf;
    /// Wall-clock limit in seconds (0 = none; negative or NaN is refused).
    double max_time = 0.0;
    std::uint64_t seed = 0;

    /// A registered constraint handler by name, with parameters (core/constraint_handler.hpp):
    /// "penalty", "deb", "epsilon", "adaptive" or one registered with
    /// register_constraint_handler, e.g. ConstraintHandling("epsilon", {{"theta", 0.5}});
    /// default ConstraintHandling{}, the static penalty.
    ConstraintHandling constraint_handling;
    /// Static penalty λ·Σ max(0, g_k)^p (core/defaults.hpp says where λ and p come from): the
    /// penalty handler's parameters when constraint_handling does not give them; λ is also the
    /// polish's weight of the violation under every handler.
    double penalty = defaults::penalty;
    double penalty_power = defaults::penalty_power;
    /// Feasible when the total violation is <= this; < 0 means the problem's own tolerance.
    double feasibility_tol = -1.0;

    bool record_diagnostics = false;  ///< mean fitness, Div(t), I_C, exploration/exploitation
    bool record_positions = false;    ///< the population after every iteration

    /// Local polish of the best point by a derivative-free NLopt method, inside the budget:
    /// polish_fraction of the total budget is reserved for it and the population phase
    /// gets the rest (its iteration schedule shrinks accordingly).
    /// "auto": LN_BOBYQA (LN_SBPLX in 1-D) on a box, LN_COBYLA given the constraints on a
    /// constrained problem; or any derivative-free NLopt name (detail::polish_plan).
    bool polish = false;
    std::string polish_method = defaults::polish_method;
    double polish_fraction = defaults::polish_fraction;

    /// Initial individuals (D x k, k <= N) replacing the first k random ones. They are
    /// clipped and evaluated like the others (so they cost k of the N initial evaluations).
    Mat init;

    /// Called after every iteration; returning true stops the run (status FORCED_STOP).
    std::function<bool(const IterationState&)> callback;
    /// Called after every iteration, and during the polish from its evaluations (at most every
    /// detail::kPollInterval); may throw to abort (e.g. a pending KeyboardInterrupt).
    std::function<void()> poll;
    const std::atomic<bool>* force_stop = nullptr;
};

namespace detail {

/// Upper limits of the counts a run accepts: beyond them the products the run loop forms (the
/// nominal budget N(T + 1), a D x N population) would overflow or could not be allocated.
inline constexpr Index kMaxPopSize = 1000000;
inline constexpr Index kMaxPopulationEntries = 100000000;
inline constexpr Index kMaxCount = 1000000000000;  // 10^12, for max_iter and max_evals

/// A run option's spec and the RunOptions member it describes (the member's type is the kind).
struct RunOptionEntry {
    RunOptionSpec spec;
    std::variant<Index RunOptions::*, double RunOptions::*, bool RunOptions::*, std::string RunOptions::*,
                 std::uint64_t RunOptions::*>
        member;
};

/// The run options, described once: every list, check, conversion, flag and docs table of them
/// derives from this one (Python reads it as _core.run_options()). The defaults are RunOptions{}'s.
/// Not here: constraint_handling (a handler, core/constraint_handler.hpp), init, and the callables.
inline const std::vector<RunOptionEntry>& run_option_table() {
    static const std::vector<RunOptionEntry> table = [] {
        std::vector<RunOptionEntry> t;
        auto add = [&t](auto member, std::string name, std::string doc, double lo, double hi, bool lo_open = false,
                        bool hi_open = false) {
            RunOptionEntry e{};
            e.member = member;
            auto& s = e.spec;
            s.name = std::move(name);
            s.doc = std::move(doc);
            s.min_value = lo;
            s.max_value = hi;
            s.min_open = lo_open;
            s.max_open = hi_open;
            const RunOptions defaults;
            using M = decltype(member);
            if constexpr (std::is_same_v<M, Index RunOptions::*>) {
                s.kind = RunOptionKind::count;
                s.integer = true;
                s.default_value = static_cast<double>(defaults.*member);
            } else if constexpr (std::is_same_v<M, double RunOptions::*>) {
                s.kind = RunOptionKind::real;
                s.default_value = defaults.*member;
            } else if constexpr (std::is_same_v<M, bool RunOptions::*>) {
                s.kind = RunOptionKind::flag;
                s.integer = true;
                s.default_value = (defaults.*member) ? 1.0 : 0.0;
            } else if constexpr (std::is_same_v<M, std::string RunOptions::*>) {
                s.kind = RunOptionKind::text;
                s.default_text = defaults.*member;
            } else {
                s.kind = RunOptionKind::seed;
                s.integer = true;
                s.default_value = static_cast<double>(defaults.*member);
            }
            t.push_back(std::move(e));
            return &t.back().spec;
        };
        add(&RunOptions::pop_size, "pop_size", "population size N (each method may need more: min_pop_size)", 1,
            kMaxPopSize);
        add(&RunOptions::max_iter, "max_iter", "iterations T; 0: no limit (then max_evals ends the run)", 0,
            kMaxCount);
        add(&RunOptions::max_evals, "max_evals", "strict evaluation budget; 0: none", 0, kMaxCount);
        add(&RunOptions::stopval, "stopval", "stop at the first feasible point with f <= stopval; -inf: off", -inf,
            inf, false, true);
        add(&RunOptions::max_time, "max_time", "wall-clock limit in seconds; 0: none", 0, inf);
        add(&RunOptions::seed, "seed", "seed of the run's one random generator", 0, 0);
        // λ and p of the static penalty are the penalty handler's parameters: their ranges are written
        // once, in its table (PenaltyHandler::param_specs), and read here.
        for (const ParamSpec& p : PenaltyHandler::param_specs()) {
            auto member = p.name == "penalty" ? &RunOptions::penalty : &RunOptions::penalty_power;
            add(member, p.name, p.doc, p.min_value, p.max_value, p.min_open, std::isinf(p.max_value));
        }
        auto* tol = add(&RunOptions::feasibility_tol, "feasibility_tol",
                        "feasible when the total violation is <= this", 0, inf, false, true);
        tol->unset = -1.0;
        tol->unset_doc = "the problem's own tolerance";
        add(&RunOptions::record_diagnostics, "record_diagnostics",
            "record mean fitness, diversity, I_C and exploration/exploitation per iteration", 0, 1);
        add(&RunOptions::record_positions, "record_positions", "record the population after every iteration", 0,
            1);
        add(&RunOptions::polish, "polish",
            "polish the best point with a derivative-free NLopt method inside the budget", 0, 1);
        add(&RunOptions::polish_method, "polish_method",
            "the polish's NLopt method: auto (LN_BOBYQA, LN_SBPLX in 1-D, LN_COBYLA with constraints) or a "
            "derivative-free NLopt name",
            0, 0);
        add(&RunOptions::polish_fraction, "polish_fraction", "share of the budget reserved for the polish", 0, 1,
            true, true);
        return t;
    }();
    return table;
}

/// The entry of run option `name`; std::invalid_argument listing the options for another name.
inline const RunOptionEntry& run_option(const std::string& name) {
    for (const auto& e : run_option_table())
        if (e.spec.name == name) return e;
    std::string known;
    for (const auto& e : run_option_table()) known += (known.empty() ? "" : ", ") + e.spec.name;
    throw std::invalid_argument("unknown run option '" + name + "'; known options: " + known);
}

inline void check_run_option(const std::string& name, double value) { check_run_option(run_option(name).spec, value); }

/// A numeric option's value as a double (a count, real or flag); NaN for a text or the seed.
inline double run_option_number(const RunOptionEntry& e, const RunOptions& o) {
    return std::visit(
        [&o](auto member) -> double {
            using V = std::decay_t<decltype(o.*member)>;
            if constexpr (std::is_same_v<V, Index> || std::is_same_v<V, double>)
                return static_cast<double>(o.*member);
            else if constexpr (std::is_same_v<V, bool>)
                return (o.*member) ? 1.0 : 0.0;
            else
                return std::numeric_limits<double>::quiet_NaN();
        },
        e.member);
}

/// Every option of the table checked (the values only; check_run_options adds what depends on
/// the problem and the method). A count is written as an integer in the refusal.
inline void check_run_option_values(const RunOptions& o) {
    for (const auto& e : run_option_table()) {
        if (e.spec.kind == RunOptionKind::count) {
            const Index v = o.*std::get<Index RunOptions::*>(e.member);
            if (!run_option_accepts(e.spec, static_cast<double>(v))) refuse_run_option(e.spec, std::to_string(v));
        } else if (e.spec.kind == RunOptionKind::real || e.spec.kind == RunOptionKind::flag) {
            check_run_option(e.spec, run_option_number(e, o));
        }
    }
}

}  // namespace detail

/// The run options' specs (name, kind, range, default, doc), in the table's order.
inline std::vector<RunOptionSpec> run_option_specs() {
    std::vector<RunOptionSpec> out;
    for (const auto& e : detail::run_option_table()) out.push_back(e.spec);
    return out;
}

class Optimizer;

/// Everything an algorithm's initialize/iterate get.
struct Context {
    Evaluator& ev;
    Rng& rng;
    Index N;  ///< population size
    Index D;  ///< dimension
    Index T;  ///< number of iterations of this run
    Index t;  ///< current iteration, 1..T (0 during initialize)
    const Vec& lb;
    const Vec& ub;
    const Mat& init;  ///< user-supplied initial individuals (may have 0 columns)
    /// True when only the budget ends the run (max_iter = 0): iterations go on past the
    /// estimated T with t held at T, so t == T is then not the last iteration.
    bool open_ended = false;
    /// The most evaluations this run's population phase can make: its strict budget, or the
    /// schedule's initial_evals + T * evals_per_iteration when only max_iter bounds it (the
    /// smaller of the two when both do). The sizing rule caps sizes to it (detail::sized).
    Index usable_evals = 0;
    /// RunOptions::poll (may be empty), for an algorithm that waits on a thread of its own: it calls
    /// it while waiting, so a pending interrupt is seen within kPollInterval.
    const std::function<void()>* poll = nullptr;

    /// This iteration is the run's last one by the schedule. Reference codes that do something
    /// special in their final iteration (an unevaluated last move, a final re-evaluation) test
    /// this rather than t == T, which repeats in an open-ended run.
    bool final_iteration() const { return t == T && !open_ended; }
};

class Optimizer {
public:
    virtual ~Optimizer() = default;

    /// Registry name, e.g. "MISO".
    virtual std::string name() const = 0;
    /// One-line description.
    virtual std::string summary() const = 0;
    virtual std::unique_ptr<Optimizer> clone() const = 0;

    virtual std::vector<ParamSpec> param_specs() const = 0;
    virtual void set_param(const std::string& name, double value) = 0;
    virtual void set_param_choice(const std::string& name, const std::string& choice) = 0;
    virtual double get_param(const std::string& name) const = 0;
    /// The current choice of a choice parameter, by name (get_param gives its index).
    virtual std::string get_param_choice(const std::string& name) const = 0;
    bool has_param(const std::string& name) const {
        for (const auto& s : param_specs())
            if (s.name == name) return true;
        return false;
    }

    /// False for a method that draws no random numbers (NLopt's DIRECT-L): the seed then does not
    /// change its run.
    virtual bool randomized() const { return true; }

    /// Smallest population the algorithm works with.
    virtual Index min_pop_size() const { return 2; }
    /// Evaluations of initialize() and of one iteration for population n; used to turn an
    /// evaluation budget into an iteration schedule (max_iter = 0) and for the polish share.
    virtual Index initial_evals(Index n) const { return n; }
    virtual Index evals_per_iteration(Index n) const { return n; }
    /// The initial population of a run with pop_size n in dimension dim: the evaluations it costs
    /// before the method has done anything but random sampling, and where that number comes from
    /// (the refusal of a smaller budget names it).
    struct InitialPopulation {
        Index size;
        std::string source;
    };
    virtual InitialPopulation initial_population(Index n, Index dim) const {
        (void)dim;
        return {std::max(n, initial_evals(n)), "pop_size " + std::to_string(n)};
    }
    /// Smallest max_evals a run accepts: the evaluations of the initial population (the same rule
    /// for every method, with or without max_iter).
    Index min_evals(Index n, Index dim) const { return initial_population(n, dim).size; }

    /// Runs the algorithm on the problem. Throws std::invalid_argument for bad options;
    /// an exception thrown by the objective propagates after the run has stopped.
    Result run(const Problem& problem, const RunOptions& options) {
        Result r;
        run_into(problem, options, r);
        return r;
    }

    /// Like run(), but fills r as it goes, so that r holds the best point found so far even
    /// when the objective throws (used by miso::opt, whose optimize() keeps it on exceptions).
    void run_into(const Problem& problem, const RunOptions& o, Result& r);

    /// The current population (D x N) and its fitness, e.g. for diagnostics.
    const Mat& population() const { return m_X; }
    const std::vector<Fitness>& fitness() const { return m_fit; }

protected:
    virtual void check_params() const {}
    /// Checks, before any evaluation, the sizes the algorithm will allocate for this run, with the
    /// sizing rule (detail::sized) it allocates them with.
    virtual void check_sizes(const Context& ctx) const { (void)ctx; }
    virtual void initialize(Context& ctx) = 0;
    virtual void iterate(Context& ctx) = 0;
    /// Ends every thread the algorithm started for this run and returns the CPU seconds they used
    /// (Result::worker_cpu_time). The run loop calls it once, when the run ends, however it ends.
    virtual double end_worker_threads() { return 0.0; }

    /// Uniform random population (Eq. 1) with the user's initial individuals first, not yet
    /// evaluated (fitness +inf): for algorithms whose reference evaluates at the top of the loop.
    void draw_population(Context& ctx, Mat& X, std::vector<Fitness>& fit) {
        X.resize(ctx.D, ctx.N);
        for (Index i = 0; i < ctx.N; ++i) ctx.rng.uniform_in_box(X.col(i), ctx.lb, ctx.ub);  // Eq. (1)
        const Index k = std::min<Index>(ctx.init.cols(), ctx.N);
        if (k > 0) X.leftCols(k) = ctx.init.leftCols(k);
        fit.assign(static_cast<std::size_t>(ctx.N), Fitness{});
    }

    /// draw_population evaluated as one batch: the usual first step of initialize().
    void evaluated_random_population(Context& ctx, Mat& X, std::vector<Fitness>& fit) {
        draw_population(ctx, X, fit);
        ctx.ev.evaluate_batch(X, fit);
    }

    /// The population the run loop reports (algorithms keep it current).
    Mat m_X;
    std::vector<Fitness> m_fit;

private:
    void record(History& h, const Evaluator& ev, const RunOptions& o) {
        h.nfev.push_back(ev.nfev());
        h.best.push_back(ev.best_f());
        if (o.record_diagnostics) {
            double mean = 0.0;
            for (const auto& fi : m_fit) mean += fi.f;
            h.mean_fitness.push_back(m_fit.empty() ? 0.0 : mean / static_cast<double>(m_fit.size()));
            h.diversity.push_back(dimension_wise_diversity(m_X));
            h.inertia.push_back(moment_of_inertia(m_X));
        }
        if (o.record_positions) {
            h.positions.push_back(m_X);
            std::vector<double> f(m_fit.size());
            for (std::size_t i = 0; i < m_fit.size(); ++i) f[i] = m_fit[i].f;
            h.population_fitness.push_back(std::move(f));
        }
    }

    // The steps of run_into, in order.
    /// The iteration schedule and the Evaluator's options of a run (the polish's share set aside).
    struct RunPlan {
        EvaluatorOptions eo;
        Index T = 0;             ///< iterations of the population phase (an estimate when open-ended)
        Index init_cost = 0;     ///< initial_evals(N)
        Index per_iter = 1;      ///< evals_per_iteration(N), at least 1
        Index total_budget = 0;  ///< population phase + polish, with a polish
        Index usable_evals = 0;  ///< Context::usable_evals
    };
    RunPlan plan_run(const Problem& problem, const RunOptions& o) const;
    void population_phase(Context& ctx, const RunOptions& o, Result& r);
    void polish_phase(Evaluator& ev, const RunOptions& o, Index total_budget, Result& r);
    void record_stop(const detail::StopRun& s, bool in_iteration, const Evaluator& ev, const RunOptions& o,
                     Result& r);
    void finish_result(const Problem& problem, const Evaluator& ev, const RunOptions& o, Result& r);
};

namespace detail {

/// The memory a run may allocate for one size its options set (a population, an archive, the
/// samples of a generation): 800 MB, the largest population matrix (kMaxPopulationEntries doubles).
inline constexpr double kMaxSizedBytes = 8e8;

/// The sizing rule every population, archive and restart size goes through
/// (docs/architecture.md, "Budgets and stopping"):
///  - a size the budget can never use is capped to what it can use: `requested` members of which
///    at most `usable` (> 0) can ever be evaluated or stored become `usable` (0 = no cap). Callers
///    pass as `usable` a count at which the run's evaluated points are the same as with the
///    requested size, so a run whose size fits keeps its bits and a capped run its points;
///  - the memory of the (capped) size, `doubles_per_member` 8-byte values per member, is checked
///    against kMaxSizedBytes: beyond it, std::invalid_argument naming `option` (`what` says what
///    the size is), thrown before the allocation.
inline Index sized(const std::string& what, const std::string& option, Index requested, Index usable,
                   double doubles_per_member) {
    const Index n = usable > 0 ? std::min(requested, usable) : requested;
    const double bytes = 8.0 * doubles_per_member * static_cast<double>(n);
    if (bytes > kMaxSizedBytes)
        throw std::invalid_argument(what + " of " + std::to_string(n) + " members needs about " +
                                    fmt_double(std::ceil(bytes / 1e6)) + " MB, more than the " +
                                    fmt_double(kMaxSizedBytes / 1e6) + " MB a run allocates for one size; lower " +
                                    option);
    return n;
}

inline void check_run_options(const Problem& problem, const RunOptions& o, const Optimizer& opt) {
    if (problem.dim() < 1) throw std::invalid_argument("dimension must be >= 1, got " + std::to_string(problem.dim()));
    detail::check_bounds(problem.lower(), problem.upper());
    if (problem.lower().size() != problem.dim())
        throw std::invalid_argument("bounds length mismatch: problem has dimension " + std::to_string(problem.dim()) +
                                    " but " + std::to_string(problem.lower().size()) + " bounds");
    check_run_option_values(o);
    if (o.pop_size < opt.min_pop_size())
        throw std::invalid_argument("pop_size " + std::to_string(o.pop_size) + " is too small for " + opt.name() +
                                    ": it needs at least " + std::to_string(opt.min_pop_size()));
    if (o.pop_size * problem.dim() > kMaxPopulationEntries)
        throw std::invalid_argument("pop_size " + std::to_string(o.pop_size) + " times dimension " +
                                    std::to_string(problem.dim()) + " is more than " +
                                    std::to_string(kMaxPopulationEntries) +
                                    " coordinates (a population matrix of 800 MB); use a smaller pop_size");
    if (o.max_iter == 0 && o.max_evals == 0)
        throw std::invalid_argument("no stopping rule: set max_iter or max_evals");
    if (o.max_evals > 0) {
        const auto init = opt.initial_population(o.pop_size, problem.dim());
        if (o.max_evals < init.size)
            throw std::invalid_argument("max_evals " + std::to_string(o.max_evals) + " is smaller than the " +
                                        std::to_string(init.size) + " evaluations of " + opt.name() +
                                        "'s initial population (" + init.source +
                                        "): the budget must cover at least that");
    }
    if (o.polish) polish_plan(o.polish_method, problem.dim(), problem.n_ineq() > 0);  // a bad name fails now
    if (o.init.cols() > 0) {
        if (o.init.rows() != problem.dim())
            throw std::invalid_argument("init has " + std::to_string(o.init.rows()) +
                                        " coordinates per point, expected " + std::to_string(problem.dim()));
        if (o.init.cols() > o.pop_size)
            throw std::invalid_argument("init has " + std::to_string(o.init.cols()) +
                                        " points, more than pop_size " + std::to_string(o.pop_size));
        if (!o.init.allFinite()) throw std::invalid_argument("init contains non-finite values");
    }
}

}  // namespace detail

namespace detail {

/// The Evaluator's options of a run of `problem` with `o` (its budget, stops and constraint handling).
inline EvaluatorOptions evaluator_options(const Problem& problem, const RunOptions& o) {
    EvaluatorOptions eo;
    eo.max_evals = o.max_evals;
    eo.stopval = o.stopval;
    eo.max_time = o.max_time;
    eo.constraint_handling = o.constraint_handling;
    eo.penalty = o.penalty;
    eo.penalty_power = o.penalty_power;
    eo.feasibility_tol = o.feasibility_tol >= 0.0 ? o.feasibility_tol : problem.feasibility_tolerance();
    eo.force_stop = o.force_stop;
    return eo;
}

}  // namespace detail

inline Optimizer::RunPlan Optimizer::plan_run(const Problem& problem, const RunOptions& o) const {
    RunPlan p;
    const Index N = o.pop_size;
    p.init_cost = initial_evals(N);
    p.per_iter = std::max<Index>(1, evals_per_iteration(N));
    // With only a budget, T is the schedule's estimate of the iterations the budget buys; the
    // run goes on past it (t held at T) until the budget is spent, so the budget, not T, ends it.
    // At least 2: the algorithms whose iteration 1 is the sweep of the initial population (made in
    // initialize) would otherwise repeat that empty iteration for ever with t held at T = 1.
    p.T = o.max_iter > 0 ? o.max_iter : std::max<Index>(2, (o.max_evals - p.init_cost + p.per_iter - 1) / p.per_iter);

    p.eo = detail::evaluator_options(problem, o);

    if (o.polish) {
        p.total_budget = o.max_evals > 0 ? o.max_evals : p.init_cost + p.T * p.per_iter;
        const auto reserve = static_cast<Index>(static_cast<double>(p.total_budget) * o.polish_fraction);
        const Index global_budget = std::max<Index>(p.init_cost, p.total_budget - reserve);
        p.eo.max_evals = global_budget;
        p.T = std::max<Index>(2, (global_budget - p.init_cost + p.per_iter - 1) / p.per_iter);
        if (o.max_iter > 0) p.T = std::min(p.T, o.max_iter);
    }

    const Index nominal = o.max_iter == 0 ? 0 : p.init_cost + p.T * p.per_iter;
    const Index budget = p.eo.max_evals;
    p.usable_evals = budget > 0 && nominal > 0 ? std::min(budget, nominal) : std::max(budget, nominal);
    return p;
}

/// initialize, then the iterations until T (or, open-ended, until the budget or another stop).
inline void Optimizer::population_phase(Context& ctx, const RunOptions& o, Result& r) {
    Evaluator& ev = ctx.ev;
    const Index T = ctx.T;
    bool in_iteration = false;
    try {
        initialize(ctx);
        ev.end_iteration(0, T);
        record(r.history, ev, o);
        int idle = 0;  // consecutive iterations past T that evaluated nothing
        for (Index t = 1;; ++t) {
            if (t > T && !ctx.open_ended) break;
            // A budget already spent (or another stop) ends the run here, without counting
            // an iteration that could evaluate nothing.
            ev.check_before();
            ctx.t = std::min(t, T);
            in_iteration = true;
            r.nit = t;
            const Index nfev_before = ev.nfev();
            iterate(ctx);
            in_iteration = false;
            ev.end_iteration(t, T);
            record(r.history, ev, o);
            if (o.poll) o.poll();
            if (o.callback) {
                IterationState st{t, ev.nfev(), ev.best_f(), ev.best_x(), m_X, m_fit};
                if (o.callback(st)) throw detail::StopRun{Status::forced_stop, "stopped by the callback"};
            }
            // An algorithm whose iterations stop evaluating would otherwise never spend the budget.
            idle = (t >= T && ev.nfev() == nfev_before) ? idle + 1 : 0;
            if (idle >= 2) {
                r.message = name() + "'s iterations past the estimated schedule evaluate nothing; stopped after " +
                            std::to_string(t) + " iterations with " + std::to_string(ev.remaining()) +
                            " evaluations of the budget left";
                break;
            }
        }
    } catch (const detail::StopRun& s) {
        record_stop(s, in_iteration, ev, o, r);
    }
}

/// The polish gets what the population phase left of the whole budget.
inline void Optimizer::polish_phase(Evaluator& ev, const RunOptions& o, Index total_budget, Result& r) {
    ev.set_max_evals(total_budget);
    try {
        r.status = (o.max_evals > 0 && total_budget - ev.nfev() <= 0) ? Status::maxeval_reached : Status::success;
        detail::polish_best(ev, o.polish_method, o.poll, r);
        if (r.status == Status::success && o.max_evals > 0 && ev.nfev() >= o.max_evals)
            r.status = Status::maxeval_reached;
    } catch (const detail::StopRun& s) {
        record_stop(s, false, ev, o, r);
    }
    if (r.history.nfev.empty() || r.history.nfev.back() != ev.nfev()) {
        r.history.nfev.push_back(ev.nfev());
        r.history.best.push_back(ev.best_f());
    }
}

inline void Optimizer::record_stop(const detail::StopRun& s, bool in_iteration, const Evaluator& ev,
                                   const RunOptions& o, Result& r) {
    r.status = s.status;
    r.message = s.message;
    if (r.history.nfev.empty()) {
        // Stopped inside initialize(): the population is incomplete, so only the best so far.
        r.history.nfev.push_back(ev.nfev());
        r.history.best.push_back(ev.best_f());
    } else if (in_iteration && r.history.nfev.back() != ev.nfev()) {
        record(r.history, ev, o);
    }
}

/// The best point, counts and time into r, however the run ended.
inline void Optimizer::finish_result(const Problem& problem, const Evaluator& ev, const RunOptions& o, Result& r) {
    if (ev.has_best()) {
        r.x = ev.best_x();
        // Integer variables are rounded inside the problem; report the point it evaluated.
        for (Index i : problem.integer_variables())
            if (i >= 0 && i < r.x.size()) r.x[i] = std::round(r.x[i]);
        r.f = ev.best_f();
        r.violation = ev.best_violation();
        r.feasible = ev.best_feasible();
    }
    r.nfev = ev.nfev();
    r.elapsed = ev.elapsed();
    r.worker_cpu_time = end_worker_threads();
    if (o.record_diagnostics)
        exploration_exploitation(r.history.diversity, r.history.exploration, r.history.exploitation);
}

inline void Optimizer::run_into(const Problem& problem, const RunOptions& o, Result& r) {
    detail::check_run_options(problem, o, *this);
    check_params();
    const RunPlan plan = plan_run(problem, o);

    Evaluator ev(problem, plan.eo);
    Rng rng(o.seed);
    Context ctx{ev, rng, o.pop_size, problem.dim(), plan.T, 0, ev.lower(), ev.upper(), o.init};
    ctx.open_ended = o.max_iter == 0;
    ctx.usable_evals = plan.usable_evals;
    if (o.poll) ctx.poll = &o.poll;
    check_sizes(ctx);

    r = Result{};
    r.algorithm = name();
    r.seed = o.seed;
    r.status = Status::success;
    r.message = "maximum number of iterations reached";

    try {
        population_phase(ctx, o, r);
        ev.end_iterations();
        if (o.polish && (r.status == Status::success || r.status == Status::maxeval_reached))
            polish_phase(ev, o, plan.total_budget, r);
    } catch (...) {
        finish_result(problem, ev, o, r);
        throw;
    }
    finish_result(problem, ev, o, r);
    // A run whose best objective value is NaN or +inf found nothing: whatever stopped it, it
    // is not a success (docs/architecture.md, "Results that are not a success"). Stops that
    // are already failures (a forced stop, a failed polish) keep their own status.
    if (static_cast<int>(r.status) > 0 && !(r.f < inf)) {
        const std::string why = ev.nfev() == 0 ? "no point was evaluated"
                                : ev.finite_count() == 0
                                    ? "no finite objective value was seen in " + std::to_string(ev.nfev()) +
                                          " evaluations (every value was NaN or +inf)"
                                    : "the best point's objective value is " + detail::fmt_double(r.f);
        r.message = why + " (" + r.message + ")";
        r.status = Status::failure;
    }
}

/// The common base of concrete algorithms: a params struct P (public fields with defaults:
/// doubles, and enum classes for choice parameters; `static const detail::ParamTable<P>&
/// table()`, `void check() const`) and the Optimizer plumbing that goes with it.
template <class Derived, class P>
class Algorithm : public Optimizer {
public:
    using Params = P;
    explicit Algorithm(P p = P{}) : m_p(p), m_defaults(p) {}

    std::unique_ptr<Optimizer> clone() const override {
        return std::make_unique<Derived>(static_cast<const Derived&>(*this));
    }
    /// The parameters with this algorithm's own defaults: a variant constructed with other
    /// values than P{} (DSO, LSO, BSO from MISO's struct) reports those, not the struct's.
    std::vector<ParamSpec> param_specs() const override { return P::table().specs(m_defaults); }
    void set_param(const std::string& n, double v) override { P::table().set(m_p, n, v, name()); }
    void set_param_choice(const std::string& n, const std::string& c) override {
        P::table().set_choice(m_p, n, c, name());
    }
    double get_param(const std::string& n) const override { return P::table().get(m_p, n, name()); }
    std::string get_param_choice(const std::string& n) const override {
        return P::table().get_choice(m_p, n, name());
    }

    const P& params() const { return m_p; }
    P& params() { return m_p; }

protected:
    void check_params() const override { m_p.check(); }
    P m_p;

private:
    P m_defaults;  ///< the values the algorithm was constructed with (param_specs' defaults)
};

}  // namespace miso
