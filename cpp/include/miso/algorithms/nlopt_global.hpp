// NLopt's global derivative-free methods as registered algorithms: "nlopt:GN_CRS2_LM",
// "nlopt:GN_ISRES", "nlopt:GN_ESCH", "nlopt:GN_DIRECT_L" and "nlopt:G_MLSL_LDS" (with a
// derivative-free local method).
//
// They run NLopt 2.7's own code, unchanged, but every point it asks for is evaluated by the run's
// Evaluator, so they share the strict budget, the clipping, the constraint handling, the history,
// the callbacks and the results store with every other method, and compare at equal evaluations.
//
// NLopt owns its loop (nlopt_optimize returns only at the end), while the run loop drives
// iterations. So NLopt runs on a worker thread, and one iteration of the run loop is pop_size
// evaluations that NLopt asked for, in its order (history, callbacks and diagnostics then have the
// usual shape; the population reported is the last pop_size points evaluated). Only one of the two
// threads runs at any time. How a value reaches NLopt depends on the problem:
//  - thread_safe() problems (every C++ problem): the run's thread grants the worker an iteration's
//    evaluations and waits; the worker evaluates them through the run's Evaluator itself. A hand-off
//    per point costs two thread wake-ups, about ten times a CEC evaluation at D = 10.
//  - other problems (a Python objective): the worker hands each point to the run's thread and waits
//    for its value, so the objective is called on the run's thread as always.
// Both give the same points in the same order. NLopt's own random numbers come from nlopt_srand,
// seeded from the run's Rng on the worker thread (NLopt's generator state is thread-local), so a seed
// gives the same run at any thread count.
//
// Decisions (docs/algorithms/nlopt-globals.md):
//  - NLopt is given no stopping criterion: the run's budget, iterations or other stops end it.
//    Should it return on its own, it restarts from a new uniform point with a new seed.
//  - Constrained problems: NLopt minimises the scalar the algorithm's fitness stands for: f (already
//    penalised under the penalty handling), or f + penalty * v under Deb's rules.
//  - Initial individuals (RunOptions::init) are evaluated first, as the first points of iteration
//    1; NLopt then starts from the best of them (from a uniform point without any).
#pragma once

#include "miso/core/optimizer.hpp"

#include <nlopt.h>

#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <time.h>
#include <vector>

namespace miso {

/// The parameters of the population-based NLopt methods (CRS2, ISRES, ESCH).
struct NloptPopulationParams {
    double population = 0.0;  ///< NLopt's population size; 0 = NLopt's default for the method

    void check() const {}

    static const detail::ParamTable<NloptPopulationParams>& table() {
        static const detail::ParamTable<NloptPopulationParams> t = [] {
            detail::ParamTable<NloptPopulationParams> p;
            p.add(&NloptPopulationParams::population, "population",
                  "NLopt's population size (nlopt_set_population); 0 = NLopt's default for the method", 0.0, 1e7,
                  true);
            return p;
        }();
        return t;
    }
};

/// DIRECT-L has no parameters that NLopt exposes without stopping tolerances.
struct NloptNoParams {
    void check() const {}
    static const detail::ParamTable<NloptNoParams>& table() {
        static const detail::ParamTable<NloptNoParams> t;
        return t;
    }
};

/// MLSL-LDS: points per iteration and the local method.
struct NloptMlslParams {
    /// The derivative-free local methods MLSL may start, named as NLopt names them.
    enum class Local { LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD, LN_SBPLX };
    double population = 0.0;          ///< random points per MLSL iteration; 0 = NLopt's default (4)
    Local local = Local::LN_BOBYQA;   ///< the local method

    void check() const {}

    static const detail::ParamTable<NloptMlslParams>& table() {
        static const detail::ParamTable<NloptMlslParams> t = [] {
            detail::ParamTable<NloptMlslParams> p;
            p.add(&NloptMlslParams::population, "population",
                  "random points per MLSL iteration (nlopt_set_population); 0 = NLopt's default", 0.0, 1e7, true);
            p.add_choice(&NloptMlslParams::local, "local", "the derivative-free local method MLSL starts",
                         {{"LN_BOBYQA", Local::LN_BOBYQA},
                          {"LN_COBYLA", Local::LN_COBYLA},
                          {"LN_NELDERMEAD", Local::LN_NELDERMEAD},
                          {"LN_SBPLX", Local::LN_SBPLX}});
            return p;
        }();
        return t;
    }
};

namespace detail {

inline nlopt_algorithm local_method_of(const NloptPopulationParams&) { return NLOPT_NUM_ALGORITHMS; }
inline nlopt_algorithm local_method_of(const NloptNoParams&) { return NLOPT_NUM_ALGORITHMS; }
inline nlopt_algorithm local_method_of(const NloptMlslParams& p) {
    switch (p.local) {
        case NloptMlslParams::Local::LN_COBYLA: return NLOPT_LN_COBYLA;
        case NloptMlslParams::Local::LN_NELDERMEAD: return NLOPT_LN_NELDERMEAD;
        case NloptMlslParams::Local::LN_SBPLX: return NLOPT_LN_SBPLX;
        case NloptMlslParams::Local::LN_BOBYQA: break;
    }
    return NLOPT_LN_BOBYQA;
}
inline double population_of(const NloptPopulationParams& p) { return p.population; }
inline double population_of(const NloptNoParams&) { return 0.0; }
inline double population_of(const NloptMlslParams& p) { return p.population; }

/// What NLopt 2.7 evaluates before its method does anything but sample: the population it uses
/// when none is set (crs.c, isres.c, esch.c, mlsl.c), or DIRECT-L's first 2 D + 1 points.
/// `formula` gets how the docs write it.
inline Index nlopt_default_population(nlopt_algorithm a, Index D, std::string* formula = nullptr) {
    const char* f = "";
    Index n = 0;
    switch (a) {
        case NLOPT_GN_CRS2_LM: f = "10 (D + 1)", n = 10 * (D + 1); break;
        case NLOPT_GN_ISRES: f = "20 (D + 1)", n = 20 * (D + 1); break;
        case NLOPT_GN_ESCH: f = "40", n = 40; break;
        case NLOPT_G_MLSL_LDS: f = "4", n = 4; break;
        case NLOPT_GN_DIRECT_L: f = "2 D + 1", n = 2 * D + 1; break;
        default: break;
    }
    if (formula) *formula = f;
    return n;
}

/// CPU seconds the calling thread has used (0 where POSIX thread clocks are missing).
inline double thread_cpu_seconds() {
#if defined(CLOCK_THREAD_CPUTIME_ID)
    timespec ts{};
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0) return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
#endif
    return 0.0;
}

/// NLopt on a worker thread, asking the run's thread for one objective value at a time, or evaluating
/// a granted number of points itself.
class NloptWorker {
public:
    /// Evaluates one point NLopt asked for and returns the value NLopt minimises.
    using Evaluate = std::function<double(const Vec&)>;
    /// Called on the waiting thread at least every kPollInterval (a pending interrupt, a forced
    /// stop); what it throws ends the wait, then NLopt at its next point.
    using Poll = std::function<void()>;

    /// The thread's CPU seconds are added to *cpu_sink when it has ended (in the destructor).
    NloptWorker(nlopt_algorithm algorithm, nlopt_algorithm local, unsigned population, const Vec& lower,
                const Vec& upper, Vec x0, unsigned long seed, double* cpu_sink)
        : m_x(std::move(x0)), m_cpu_sink(cpu_sink) {
        m_thread = std::thread([this, algorithm, local, population, lower, upper, seed] {
            run(algorithm, local, population, lower, upper, seed);
        });
    }
    NloptWorker(const NloptWorker&) = delete;
    NloptWorker& operator=(const NloptWorker&) = delete;
    ~NloptWorker() {
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_abort = true;
        }
        m_cv.notify_all();
        m_thread.join();
        if (m_cpu_sink) *m_cpu_sink += m_cpu;
    }

    /// Waits for NLopt's next point. False when NLopt has returned instead (then finished_code()).
    bool next_point(Vec& x, const Poll& poll) {
        std::unique_lock<std::mutex> lock(m_mutex);
        wait_polling(lock, poll, [this] { return m_state == State::asked || m_state == State::finished; });
        if (m_state == State::finished) return false;
        x = m_x;
        return true;
    }
    /// Answers the point next_point() returned.
    void answer(double f) {
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_f = f;
            m_state = State::answered;
        }
        m_cv.notify_all();
    }
    /// Lets the worker evaluate up to `quota` points itself with `evaluate` while this thread waits.
    /// Returns how many it evaluated: fewer when NLopt returned on its own (then finished_code()).
    /// An exception thrown by `evaluate` (a stop of the run, an objective's error) ends NLopt and is
    /// rethrown here.
    Index evaluate_on_worker(Index quota, const Evaluate& evaluate, const Poll& poll) {
        std::unique_lock<std::mutex> lock(m_mutex);
        wait_polling(lock, poll, [this] { return m_state == State::asked || m_state == State::finished; });
        if (m_state == State::finished) return 0;
        m_evaluate = &evaluate;
        m_quota = quota;
        m_state = State::granted;
        m_cv.notify_all();
        try {
            wait_polling(lock, poll, [this] {
                return (m_state == State::asked && m_quota == 0) || m_state == State::finished;
            });
        } catch (...) {
            // The worker may be evaluating with `evaluate`: it must not start another evaluation.
            m_quota = 0;
            m_abort = true;
            throw;
        }
        m_evaluate = nullptr;
        const Index done = quota - m_quota;
        m_quota = 0;
        if (m_error) {
            std::exception_ptr e = m_error;
            m_error = nullptr;
            std::rethrow_exception(e);
        }
        return done;
    }
    nlopt_result finished_code() const { return m_code; }

private:
    enum class State { running, asked, answered, granted, finished };

    /// m_cv.wait(lock, done), calling poll (without the lock) every kPollInterval meanwhile:
    /// NLopt's own steps between two points (a sort of a large population) can take longer.
    template <class Done>
    void wait_polling(std::unique_lock<std::mutex>& lock, const Poll& poll, Done done) {
        while (!m_cv.wait_for(lock, kPollInterval, done)) {
            lock.unlock();
            try {
                poll();
            } catch (...) {
                lock.lock();
                throw;
            }
            lock.lock();
        }
    }

    /// On the worker, with the lock held and a grant left: evaluates m_x without the lock.
    static double evaluate_granted(NloptWorker* self, std::unique_lock<std::mutex>& lock) {
        --self->m_quota;
        self->m_state = State::running;
        const Evaluate* evaluate = self->m_evaluate;
        lock.unlock();
        try {
            return (*evaluate)(self->m_x);
        } catch (...) {
            lock.lock();
            self->m_error = std::current_exception();
            self->m_quota = 0;
            nlopt_force_stop(self->m_opt);
            return HUGE_VAL;
        }
    }

    static double objective(unsigned n, const double* x, double* grad, void* data) {
        (void)grad;
        auto* self = static_cast<NloptWorker*>(data);
        std::unique_lock<std::mutex> lock(self->m_mutex);
        if (self->m_abort) {
            nlopt_force_stop(self->m_opt);
            return HUGE_VAL;
        }
        self->m_x = Eigen::Map<const Vec>(x, static_cast<Index>(n));
        if (self->m_quota > 0) return evaluate_granted(self, lock);  // within a grant: no hand-off
        self->m_state = State::asked;
        self->m_cv.notify_all();
        self->m_cv.wait(lock, [self] {
            return self->m_state == State::answered || self->m_state == State::granted || self->m_abort;
        });
        if (self->m_abort) {
            nlopt_force_stop(self->m_opt);
            return HUGE_VAL;
        }
        if (self->m_state == State::granted) return evaluate_granted(self, lock);
        self->m_state = State::running;
        return self->m_f;
    }

    void run(nlopt_algorithm algorithm, nlopt_algorithm local, unsigned population, const Vec& lower,
             const Vec& upper, unsigned long seed) {
        nlopt_srand(seed);
        const auto n = static_cast<unsigned>(lower.size());
        nlopt_opt opt = nlopt_create(algorithm, n);
        nlopt_opt local_opt = nullptr;
        nlopt_result code = NLOPT_OUT_OF_MEMORY;
        if (opt) {
            m_opt = opt;
            nlopt_set_min_objective(opt, &NloptWorker::objective, this);
            nlopt_set_lower_bounds(opt, lower.data());
            nlopt_set_upper_bounds(opt, upper.data());
            if (population > 0) nlopt_set_population(opt, population);
            if (local != NLOPT_NUM_ALGORITHMS) {
                local_opt = nlopt_create(local, n);
                // NLopt's MLSL documentation: the local searches need their own tolerance.
                if (local_opt) nlopt_set_xtol_rel(local_opt, 1e-8);
                if (local_opt) nlopt_set_local_optimizer(opt, local_opt);
            }
            Vec x = m_x;
            double f = 0.0;
            code = (local != NLOPT_NUM_ALGORITHMS && !local_opt) ? NLOPT_OUT_OF_MEMORY
                                                                 : nlopt_optimize(opt, x.data(), &f);
        }
        if (local_opt) nlopt_destroy(local_opt);
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_code = code;
            m_state = State::finished;
            m_opt = nullptr;
        }
        m_cv.notify_all();
        if (opt) nlopt_destroy(opt);
        m_cpu = thread_cpu_seconds();  // read after join(), by the destructor
    }

    std::mutex m_mutex;
    std::condition_variable m_cv;
    State m_state = State::running;
    bool m_abort = false;
    Index m_quota = 0;
    const Evaluate* m_evaluate = nullptr;
    std::exception_ptr m_error;
    Vec m_x;
    double m_f = 0.0;
    nlopt_opt m_opt = nullptr;
    nlopt_result m_code = NLOPT_SUCCESS;
    double m_cpu = 0.0;
    double* m_cpu_sink = nullptr;
    std::thread m_thread;
};

}  // namespace detail

/// One of NLopt's global methods behind the Algorithm contract; P is its parameter struct.
template <class P>
class NloptGlobal final : public Algorithm<NloptGlobal<P>, P> {
    using Base = Algorithm<NloptGlobal<P>, P>;

public:
    NloptGlobal(nlopt_algorithm algorithm, std::string summary)
        : m_algorithm(algorithm), m_summary(std::move(summary)) {}
    /// A copy has the same method and parameters, not the running NLopt of the original.
    NloptGlobal(const NloptGlobal& o) : Base(o), m_algorithm(o.m_algorithm), m_summary(o.m_summary) {}
    NloptGlobal& operator=(const NloptGlobal&) = delete;

    std::string name() const override { return std::string("nlopt:") + nlopt_algorithm_to_string(m_algorithm); }
    std::string summary() const override { return m_summary; }
    bool randomized() const override { return m_algorithm != NLOPT_GN_DIRECT_L; }
    // An iteration is pop_size evaluations that NLopt asked for; nothing is evaluated before.
    Index initial_evals(Index) const override { return 0; }
    Index evals_per_iteration(Index n) const override { return n; }
    /// NLopt's initial population (set or default; DIRECT-L's first sampling), or pop_size when larger.
    typename Base::InitialPopulation initial_population(Index n, Index dim) const override {
        const double set = detail::population_of(this->m_p);
        std::string formula;
        const Index def = detail::nlopt_default_population(m_algorithm, dim, &formula);
        const Index p = set > 0 ? static_cast<Index>(set) : def;
        if (p <= n) return {n, "pop_size " + std::to_string(n)};
        if (set > 0) return {p, "population " + std::to_string(p)};
        if (m_algorithm == NLOPT_GN_DIRECT_L)
            return {p, "DIRECT-L's first sampling, 2 D + 1 = " + std::to_string(p) + " points at D = " +
                           std::to_string(dim)};
        return {p, "NLopt's default population " + formula + " = " + std::to_string(p) + " at D = " +
                       std::to_string(dim) + "; set population to change it"};
    }

protected:
    void check_sizes(const Context& ctx) const override { population_for(ctx); }

    void initialize(Context& ctx) override {
        m_worker.reset();
        m_worker_cpu = 0.0;
        m_started = false;
        this->m_X = Mat::Zero(ctx.D, ctx.N);
        this->m_fit.assign(static_cast<std::size_t>(ctx.N), Fitness{});
    }

    void iterate(Context& ctx) override {
        Index k = 0;
        if (ctx.t == 1) {
            const Index m = std::min<Index>(ctx.init.cols(), ctx.N);
            for (; k < m; ++k) evaluate_into(ctx, k, ctx.init.col(k));
        }
        const double penalty = ctx.ev.options().penalty;
        // The scalar NLopt minimises: f, or f + penalty * v for a point Deb's rules leave infeasible.
        const auto minimised = [penalty](const Fitness& fit) { return fit.v > 0.0 ? fit.f + penalty * fit.v : fit.f; };
        // While NLopt works between two points, a forced stop and the run's poll (a pending Ctrl-C)
        // are still seen; the worker may be evaluating meanwhile, so only atomics are read here.
        const std::atomic<bool>* force = ctx.ev.options().force_stop;
        const detail::NloptWorker::Poll poll = [&ctx, force] {
            if (force && force->load(std::memory_order_relaxed))
                throw detail::StopRun{Status::forced_stop, "forced stop"};
            if (ctx.poll && *ctx.poll) (*ctx.poll)();
        };
        try {
            if (ctx.ev.problem().thread_safe()) {
                const detail::NloptWorker::Evaluate evaluate = [&](const Vec& x) {
                    return minimised(evaluate_into(ctx, k++, x));
                };
                bool fresh = false;
                while (k < ctx.N) {
                    if (!m_worker) {
                        start(ctx);
                        fresh = true;
                    }
                    const Index granted = ctx.N - k;
                    const Index done = m_worker->evaluate_on_worker(granted, evaluate, poll);
                    if (done == 0 && fresh) throw_returned_without_a_point();
                    fresh = false;
                    if (done < granted) m_worker.reset();  // NLopt returned on its own: restart
                }
            } else {
                for (; k < ctx.N; ++k) {
                    if (!m_worker) start(ctx);
                    Vec x;
                    if (!m_worker->next_point(x, poll)) {  // NLopt returned on its own: restart
                        start(ctx);
                        if (!m_worker->next_point(x, poll)) throw_returned_without_a_point();
                    }
                    m_worker->answer(minimised(evaluate_into(ctx, k, x)));
                }
            }
        } catch (...) {
            m_worker.reset();  // a stop or an objective's exception ends NLopt before it propagates
            throw;
        }
        if (ctx.final_iteration()) m_worker.reset();  // the schedule ends here: NLopt is not left waiting
    }

    double end_worker_threads() override {
        m_worker.reset();
        return m_worker_cpu;
    }

private:
    /// The population handed to NLopt, through the sizing rule: capped at the evaluations the run
    /// can make (NLopt's CRS2, ISRES and ESCH draw and evaluate their first population point by
    /// point, so the evaluated points are those of the larger population; CRS2 needs D + 1) and
    /// 3 (D + 1) doubles per member checked against the memory limit. MLSL-LDS is not capped: its
    /// Sobol' sequence starts after skipping `population` points, so a cap would change its points.
    /// 0 = NLopt's own default.
    unsigned population_for(const Context& ctx) const {
        if (m_algorithm == NLOPT_GN_DIRECT_L) return 0;
        const double set = detail::population_of(this->m_p);
        const Index def = detail::nlopt_default_population(m_algorithm, ctx.D);
        const Index requested = set > 0 ? static_cast<Index>(set) : def;
        Index usable = m_algorithm == NLOPT_G_MLSL_LDS ? 0 : ctx.usable_evals;
        if (m_algorithm == NLOPT_GN_CRS2_LM && usable > 0) usable = std::max(usable, ctx.D + 1);
        const Index p = detail::sized(name() + "'s population", "population", requested, usable,
                                      3.0 * static_cast<double>(ctx.D + 1));
        return set <= 0 && p == def ? 0u : static_cast<unsigned>(p);
    }

    [[noreturn]] void throw_returned_without_a_point() const {
        throw std::runtime_error(name() + ": NLopt returned " +
                                 nlopt_result_to_string(m_worker->finished_code()) +
                                 " before asking for any point");
    }

    Fitness evaluate_into(Context& ctx, Index k, const Eigen::Ref<const Vec>& x) {
        this->m_X.col(k) = x;
        const Fitness fit = ctx.ev.evaluate(this->m_X.col(k));
        this->m_fit[static_cast<std::size_t>(k)] = fit;
        return fit;
    }

    void start(Context& ctx) {
        m_worker.reset();
        Vec x0(ctx.D);
        if (!m_started && ctx.ev.has_best())
            x0 = ctx.ev.best_x();  // the best initial individual
        else
            ctx.rng.uniform_in_box(x0, ctx.lb, ctx.ub);
        m_started = true;
        const auto seed = static_cast<unsigned long>(ctx.rng.bits());
        const unsigned population = population_for(ctx);
        m_worker = std::make_unique<detail::NloptWorker>(m_algorithm, detail::local_method_of(this->m_p), population,
                                                         ctx.lb, ctx.ub, std::move(x0), seed, &m_worker_cpu);
    }

    nlopt_algorithm m_algorithm;
    std::string m_summary;
    bool m_started = false;
    double m_worker_cpu = 0.0;  // CPU seconds of this run's ended workers
    std::unique_ptr<detail::NloptWorker> m_worker;
};

}  // namespace miso
