// miso::opt — the nlopt::opt (NLopt 2.7.1) interface over miso's algorithms.
//
// An NLopt program switches to MISO by changing the line that constructs the optimizer:
//     nlopt::opt opt(nlopt::GN_ISRES, n);   ->   miso::opt opt(miso::GN_MISO, n);  // or ("MISO", n)
// The objective and constraint types, result codes and exception types are NLopt's own
// (nlopt::func, nlopt::vfunc, nlopt::result, nlopt::forced_stop, ...), so user code compiles
// unchanged. Differences, all documented in docs/nlopt-compat.md:
//  - randomness: a per-object seed (set_seed) instead of the global nlopt::srand;
//  - stopping: with no criterion set, the paper's protocol applies (defaults::max_iter iterations) instead of
//    running for ever; set_maxeval is a strict maximum; ftol/xtol are stored but not used by
//    the population methods (as for NLopt's GN_ESCH);
//  - x0 is evaluated first as one member of the initial population (as NLopt's CRS2, ISRES
//    and ESCH do);
//  - inequality constraints are supported by every method through the run's constraint
//    handling: any registered handler (core/constraint_handler.hpp), static penalty by default,
//    chosen by name, with its parameters (set_constraint_handling("epsilon", {{"theta", 0.5}})),
//    or by its index in constraint_handler_names() (set_param("constraint_handling", 1));
//    an equality constraint h(x) = 0 is handled as |h(x)| - tol <= 0;
//  - set_local_optimizer(local) turns on the polish by local.get_algorithm() inside the budget;
//  - a run that saw no finite objective value ends in FAILURE (thrown as std::runtime_error, as
//    nlopt::opt throws its FAILURE), never in MAXEVAL_REACHED with opt_f = NaN.
#pragma once

#include "miso/algorithms/all.hpp"
#include "miso/core/optimizer.hpp"

#include <nlopt.hpp>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace miso {

using nlopt::forced_stop;
using nlopt::func;
using nlopt::result;
using nlopt::roundoff_limited;
using nlopt::vfunc;

/// Algorithm identifiers in NLopt's naming style (G = global, N = no derivatives).
enum algorithm {
    GN_MISO = 0,
    GN_SO,
    GN_DSO,
    GN_LSO,
    GN_BSO,
    GN_GWO,
    GN_SCA,
    GN_WOA,
    GN_HHO,
    GN_MFO,
    GN_AVOA,
    GN_CSA,
    GN_CPSOGSA,
    GN_AO,
    GN_DBO,
    GN_LSHADE,
    GN_JSO,
    GN_CMAES,
    NUM_ALGORITHMS
};

/// The registry name of each algorithm constant. The constants are API (their values stay as they
/// are) and the registry's order is not: this map, not the position in algorithms(), ties them.
inline const char* algorithm_registry_name(algorithm a) {
    struct Entry {
        algorithm constant;
        const char* name;
    };
    static constexpr Entry names[] = {
        {GN_MISO, "MISO"}, {GN_SO, "SO"},     {GN_DSO, "DSO"},         {GN_LSO, "LSO"}, {GN_BSO, "BSO"},
        {GN_GWO, "GWO"},   {GN_SCA, "SCA"},   {GN_WOA, "WOA"},         {GN_HHO, "HHO"}, {GN_MFO, "MFO"},
        {GN_AVOA, "AVOA"}, {GN_CSA, "CSA"},   {GN_CPSOGSA, "CPSOGSA"}, {GN_AO, "AO"},   {GN_DBO, "DBO"},
        {GN_LSHADE, "LSHADE"}, {GN_JSO, "jSO"}, {GN_CMAES, "CMAES"}};
    static_assert(sizeof(names) / sizeof(names[0]) == NUM_ALGORITHMS, "one name per algorithm constant");
    for (const auto& e : names)
        if (e.constant == a) return e.name;
    throw std::invalid_argument("wrong algorithm");
}

class opt {
public:
    opt() = default;
    opt(algorithm a, unsigned n) : opt(algorithm_registry_name(a), n) {}
    opt(const char* name, unsigned n) : opt(std::string(name), n) {}
    opt(const std::string& name, unsigned n) {
        m_s.n = n;
        try {
            m_alg = make_optimizer(name);
        } catch (const std::invalid_argument&) {
            throw std::invalid_argument("wrong algorithm string");
        }
        m_s.lb.assign(n, -HUGE_VAL);
        m_s.ub.assign(n, HUGE_VAL);
    }
    opt(const opt& o) { *this = o; }
    opt& operator=(const opt& o) {
        if (this == &o) return *this;
        m_alg = o.m_alg ? o.m_alg->clone() : nullptr;
        m_s = o.m_s;
        return *this;
    }

    // ---- identity
    algorithm get_algorithm() const {
        const std::string n = alg().name();
        for (int a = 0; a < NUM_ALGORITHMS; ++a)
            if (n == algorithm_registry_name(static_cast<algorithm>(a))) return static_cast<algorithm>(a);
        throw std::runtime_error("algorithm " + n + " has no miso::algorithm constant");
    }
    const char* get_algorithm_name() const {
        m_name_buf = alg().name() + ": " + alg().summary();
        return m_name_buf.c_str();
    }
    unsigned get_dimension() const {
        alg();
        return m_s.n;
    }

    // ---- objective
    void set_min_objective(func f, void* data) { set_objective(f, nullptr, data, false); }
    void set_min_objective(vfunc vf, void* data) { set_objective(nullptr, vf, data, false); }
    void set_max_objective(func f, void* data) { set_objective(f, nullptr, data, true); }
    void set_max_objective(vfunc vf, void* data) { set_objective(nullptr, vf, data, true); }

    // ---- bounds
    void set_lower_bounds(double lb) { m_s.lb.assign(get_dimension(), lb); }
    void set_upper_bounds(double ub) { m_s.ub.assign(get_dimension(), ub); }
    void set_lower_bounds(const std::vector<double>& lb) {
        if (lb.size() != get_dimension()) throw std::invalid_argument("dimension mismatch");
        m_s.lb = lb;
    }
    void set_upper_bounds(const std::vector<double>& ub) {
        if (ub.size() != get_dimension()) throw std::invalid_argument("dimension mismatch");
        m_s.ub = ub;
    }
    std::vector<double> get_lower_bounds() const { return m_s.lb; }
    std::vector<double> get_upper_bounds() const { return m_s.ub; }
    void get_lower_bounds(std::vector<double>& lb) const { lb = m_s.lb; }
    void get_upper_bounds(std::vector<double>& ub) const { ub = m_s.ub; }

    // ---- constraints
    void add_inequality_constraint(func f, void* data, double tol = 0) { add_constraint(f, nullptr, data, tol, false); }
    void add_inequality_constraint(vfunc vf, void* data, double tol = 0) {
        add_constraint(nullptr, vf, data, tol, false);
    }
    void add_equality_constraint(func f, void* data, double tol = 0) { add_constraint(f, nullptr, data, tol, true); }
    void add_equality_constraint(vfunc vf, void* data, double tol = 0) { add_constraint(nullptr, vf, data, tol, true); }
    void remove_inequality_constraints() { remove_constraints(false); }
    void remove_equality_constraints() { remove_constraints(true); }

    // ---- stopping criteria
    // Every setter validates its value when it is set, as NLopt defines the value (a tolerance, a
    // maxeval or a maxtime <= 0 means "off") and with the run options' own checks otherwise (a NaN
    // limit is refused: no value compares with NaN, so it would silently never apply).
    void set_stopval(double v) {
        detail::check_not_nan("stopval", v);
        m_s.stopval = v;
        m_s.stopval_set = std::isfinite(v);
    }
    double get_stopval() const { return m_s.stopval; }
    void set_ftol_rel(double v) { m_s.ftol_rel = checked("ftol_rel", v); }
    double get_ftol_rel() const { return m_s.ftol_rel; }
    void set_ftol_abs(double v) { m_s.ftol_abs = checked("ftol_abs", v); }
    double get_ftol_abs() const { return m_s.ftol_abs; }
    void set_xtol_rel(double v) { m_s.xtol_rel = checked("xtol_rel", v); }
    double get_xtol_rel() const { return m_s.xtol_rel; }
    void set_xtol_abs(double v) { m_s.xtol_abs.assign(get_dimension(), checked("xtol_abs", v)); }
    void set_xtol_abs(const std::vector<double>& v) {
        if (v.size() != get_dimension()) throw std::invalid_argument("dimension mismatch");
        for (double t : v) checked("xtol_abs", t);
        m_s.xtol_abs = v;
    }
    std::vector<double> get_xtol_abs() const { return m_s.xtol_abs; }
    void set_maxeval(int n) { m_s.maxeval = n; }
    int get_maxeval() const { return m_s.maxeval; }
    void set_maxtime(double t) { m_s.maxtime = checked("maxtime", t); }
    double get_maxtime() const { return m_s.maxtime; }
    /// Extension: number of iterations T (0 = derived from maxeval, or defaults::max_iter).
    void set_maxiter(int n) {
        if (n < 0) throw std::invalid_argument("maxiter must be >= 0, got " + std::to_string(n));
        m_s.maxiter = n;
    }
    int get_maxiter() const { return m_s.maxiter; }
    int get_numevals() const { return m_s.numevals; }

    void force_stop() { set_force_stop(1); }
    void set_force_stop(int v) { m_force = v != 0; }
    int get_force_stop() const { return m_force ? 1 : 0; }

    // ---- algorithm settings
    /// 0 = the default population (defaults::pop_size); otherwise pop_size's own range for the method.
    void set_population(unsigned n) {
        if (n != 0 && (n < static_cast<unsigned>(alg().min_pop_size()) || n > detail::kMaxPopSize))
            throw std::invalid_argument("population must be 0 (the default) or in [" +
                                        std::to_string(alg().min_pop_size()) + ", " +
                                        std::to_string(detail::kMaxPopSize) + "] for " + alg().name() + ", got " +
                                        std::to_string(n));
        m_s.population = n;
    }
    unsigned get_population() const { return m_s.population; }
    /// Extension: the seed of this object's runs (NLopt has only the global nlopt::srand).
    void set_seed(std::uint64_t s) { m_s.seed = s; }
    std::uint64_t get_seed() const { return m_s.seed; }

    /// The local optimizer's algorithm polishes the best point after the population phase,
    /// inside the same budget (defaults::polish_fraction of it; set_param("polish_fraction", p)).
    void set_local_optimizer(const nlopt::opt& local) {
        m_s.polish = true;
        m_s.polish_method = nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(local.get_algorithm()));
    }

    /// Extension: the constraint handler by name, any of constraint_handler_names() (the built-in
    /// "penalty", "deb", "epsilon", "adaptive" and any registered one), with values for some of
    /// its parameters (constraint_handlers() lists them; the others keep their defaults). Throws
    /// invalid_argument for an unknown name, an unknown parameter or a value outside its range,
    /// when it is set.
    void set_constraint_handling(const std::string& name, const ConstraintParams& params = {}) {
        m_s.constraint_handling = checked_constraint_handling(ConstraintHandling(name, params));
    }
    const std::string& get_constraint_handling() const { return m_s.constraint_handling.name(); }
    /// Extension: the value the runs use for parameter `name` of the current handler (given, or its
    /// default; "penalty" and "penalty_power" default to set_param's values); invalid_argument if the
    /// handler has no such parameter.
    double get_constraint_handling_param(const std::string& name) const {
        ConstraintSettings s;
        s.penalty = m_s.penalty;
        s.penalty_power = m_s.penalty_power;
        for (const auto& p : constraint_handler_values(m_s.constraint_handling, s))
            if (p.first == name) return p.second;
        throw std::invalid_argument("constraint handler '" + m_s.constraint_handling.name() +
                                    "' has no parameter '" + name + "'");
    }

    /// Algorithm parameters by name (the algorithm's own, plus "constraint_handling" = the
    /// handler's index in constraint_handler_names(), "penalty", "penalty_power", "polish" 0/1
    /// and "polish_fraction").
    void set_param(const char* name, double v) {
        const std::string n(name);
        if (n == "constraint_handling") {
            const auto names = constraint_handler_names();
            if (!(v >= 0 && v < static_cast<double>(names.size()) && v == std::floor(v))) {
                std::string known;
                for (std::size_t i = 0; i < names.size(); ++i)
                    known += (i ? ", " : "") + std::to_string(i) + " (" + names[i] + ")";
                throw std::invalid_argument("invalid value " + detail::fmt_double(v) +
                                            " for constraint_handling: expected one of " + known);
            }
            m_s.constraint_handling = ConstraintHandling(names[static_cast<std::size_t>(v)]);
        } else if (n == "penalty") {
            detail::check_run_option("penalty", v);
            m_s.penalty = v;
        } else if (n == "penalty_power") {
            detail::check_run_option("penalty_power", v);
            m_s.penalty_power = v;
        } else if (n == "polish") {
            if (v != 0.0 && v != 1.0)
                throw std::invalid_argument("invalid value " + detail::fmt_double(v) + " for polish: expected 0 or 1");
            m_s.polish = v != 0;
        } else if (n == "polish_fraction") {
            detail::check_run_option("polish_fraction", v);
            m_s.polish_fraction = v;
        } else {
            alg().set_param(n, v);
        }
    }
    double get_param(const char* name, double defaultval) const {
        const std::string n(name);
        if (n == "constraint_handling") {
            const auto names = constraint_handler_names();
            for (std::size_t i = 0; i < names.size(); ++i)
                if (names[i] == m_s.constraint_handling.name()) return static_cast<double>(i);
            return defaultval;  // not reached: only registered names are stored
        }
        if (n == "penalty") return m_s.penalty;
        if (n == "penalty_power") return m_s.penalty_power;
        if (n == "polish") return m_s.polish ? 1 : 0;
        if (n == "polish_fraction") return m_s.polish_fraction;
        return alg().has_param(n) ? alg().get_param(n) : defaultval;
    }
    bool has_param(const char* name) const { return alg().has_param(name); }
    unsigned num_params() const { return static_cast<unsigned>(alg().param_specs().size()); }
    const char* nth_param(unsigned i) const {
        const auto specs = alg().param_specs();
        if (i >= specs.size()) return nullptr;
        m_name_buf = specs[i].name;
        return m_name_buf.c_str();
    }

    // ---- running
    result optimize(std::vector<double>& x, double& opt_f) {
        m_force = false;
        if (x.size() != get_dimension()) throw std::invalid_argument("dimension mismatch");
        if (!m_s.f && !m_s.vf) throw std::invalid_argument("no objective function set");
        for (unsigned i = 0; i < m_s.n; ++i) {
            if (!std::isfinite(m_s.lb[i]) || !std::isfinite(m_s.ub[i]))
                throw std::invalid_argument("finite domain required for global algorithm");
            if (!(m_s.lb[i] <= x[i] && x[i] <= m_s.ub[i]))
                throw std::invalid_argument("bounds " + std::to_string(i) + " fail " + detail::fmt_double(m_s.lb[i]) +
                                            " <= " + detail::fmt_double(x[i]) + " <= " + detail::fmt_double(m_s.ub[i]));
        }
        Problem_ problem(*this);
        RunOptions ro;
        ro.pop_size = m_s.population > 0 ? static_cast<Index>(m_s.population) : defaults::pop_size;
        ro.max_evals = m_s.maxeval > 0 ? m_s.maxeval : 0;
        ro.max_iter = m_s.maxiter > 0 ? m_s.maxiter : (ro.max_evals > 0 ? 0 : defaults::max_iter);
        ro.stopval = !m_s.stopval_set ? -inf : (m_s.maximize ? -m_s.stopval : m_s.stopval);
        ro.max_time = m_s.maxtime > 0 ? m_s.maxtime : 0.0;
        ro.seed = m_s.seed;
        ro.constraint_handling = m_s.constraint_handling;
        ro.penalty = m_s.penalty;
        ro.penalty_power = m_s.penalty_power;
        ro.polish = m_s.polish;
        ro.polish_method = m_s.polish_method;
        ro.polish_fraction = m_s.polish_fraction;
        ro.force_stop = &m_force;
        ro.init = Eigen::Map<const Vec>(x.data(), static_cast<Index>(m_s.n));

        Result r;
        m_s.last_result = nlopt::FAILURE;
        try {
            m_alg->run_into(problem, ro, r);
        } catch (...) {
            keep_best(r, x, opt_f);
            translate_current_exception();
        }
        keep_best(r, x, opt_f);
        // A budget spent exactly at the end of the last iteration is still NLopt's MAXEVAL_REACHED.
        if (r.status == Status::success && m_s.maxeval > 0 && r.nfev >= m_s.maxeval) r.status = Status::maxeval_reached;
        m_s.last_result = static_cast<result>(static_cast<int>(r.status));
        if (r.status == Status::forced_stop) throw forced_stop();
        // A run that found no finite objective value (or whose polish failed) is NLopt's FAILURE,
        // which nlopt::opt reports by throwing; x and opt_f hold what was found.
        if (r.status == Status::failure) throw std::runtime_error("nlopt failure: " + r.message);
        if (r.status == Status::out_of_memory) throw std::bad_alloc();
        if (r.status == Status::invalid_args) throw std::invalid_argument("nlopt invalid argument: " + r.message);
        return m_s.last_result;
    }
    std::vector<double> optimize(const std::vector<double>& x0) {
        std::vector<double> x(x0);
        m_s.last_result = optimize(x, m_s.last_value);
        return x;
    }
    result last_optimize_result() const { return m_s.last_result; }
    double last_optimum_value() const { return m_s.last_value; }

private:
    static double checked(const char* option, double v) {
        detail::check_not_nan(option, v);
        return v;
    }

    struct Constraint {
        func f = nullptr;
        vfunc vf = nullptr;
        void* data = nullptr;
        double tol = 0.0;
        bool equality = false;
    };

    /// The user's functions seen as a miso::Problem (maximisation turned into minimisation,
    /// tolerances folded into g so that feasible means g <= 0).
    class Problem_ final : public Problem {
    public:
        explicit Problem_(const opt& o)
            : m_o(o), m_lower(Eigen::Map<const Vec>(o.m_s.lb.data(), o.m_s.n)),
              m_upper(Eigen::Map<const Vec>(o.m_s.ub.data(), o.m_s.n)), m_x(o.m_s.n) {}
        Index dim() const override { return m_o.m_s.n; }
        const Vec& lower() const override { return m_lower; }
        const Vec& upper() const override { return m_upper; }
        double evaluate(const Eigen::Ref<const Vec>& x) const override {
            const double f = call(m_o.m_s.f, m_o.m_s.vf, m_o.m_s.f_data, x);
            return m_o.m_s.maximize ? -f : f;
        }
        Index n_ineq() const override { return static_cast<Index>(m_o.m_s.cons.size()); }
        void constraints(const Eigen::Ref<const Vec>& x, Eigen::Ref<Vec> g) const override {
            for (std::size_t k = 0; k < m_o.m_s.cons.size(); ++k) {
                const auto& c = m_o.m_s.cons[k];
                const double v = call(c.f, c.vf, c.data, x);
                g[static_cast<Index>(k)] = c.equality ? std::abs(v) - c.tol : v - c.tol;
            }
        }
        bool thread_safe() const override { return false; }
        // One point at a time (has_batch_evaluation() is false), as NLopt calls objectives: a
        // stop or an exception part-way through a population keeps every evaluation made.
        std::string name() const override { return "nlopt-style objective"; }

    private:
        double call(func f, vfunc vf, void* data, const Eigen::Ref<const Vec>& x) const {
            for (Index i = 0; i < x.size(); ++i) m_x[static_cast<std::size_t>(i)] = x[i];
            if (f) return f(static_cast<unsigned>(x.size()), m_x.data(), nullptr, data);
            return vf(m_x, m_grad, data);
        }
        const opt& m_o;
        Vec m_lower, m_upper;
        mutable std::vector<double> m_x;
        mutable std::vector<double> m_grad;
    };

    Optimizer& alg() const {
        if (!m_alg) throw std::runtime_error("uninitialized miso::opt");
        return *m_alg;
    }
    void set_objective(func f, vfunc vf, void* data, bool maximize) {
        alg();
        m_s.f = f;
        m_s.vf = vf;
        m_s.f_data = data;
        m_s.maximize = maximize;
    }
    void add_constraint(func f, vfunc vf, void* data, double tol, bool equality) {
        alg();
        if (!(tol >= 0.0)) throw std::invalid_argument("invalid constraint tolerance");
        m_s.cons.push_back(Constraint{f, vf, data, tol, equality});
    }
    void remove_constraints(bool equality) {
        std::vector<Constraint> keep;
        for (const auto& c : m_s.cons)
            if (c.equality != equality) keep.push_back(c);
        m_s.cons = keep;
    }
    void keep_best(const Result& r, std::vector<double>& x, double& opt_f) {
        m_s.numevals = static_cast<int>(r.nfev);
        if (r.x.size() == static_cast<Index>(m_s.n)) {
            for (unsigned i = 0; i < m_s.n; ++i) x[i] = r.x[i];
            opt_f = m_s.maximize ? -r.f : r.f;
            m_s.last_value = opt_f;
        }
    }
    /// NLopt's mapping of exceptions thrown by user functions.
    void translate_current_exception() {
        try {
            throw;
        } catch (const std::bad_alloc&) {
            m_s.last_result = nlopt::OUT_OF_MEMORY;
            throw;
        } catch (const std::invalid_argument&) {
            m_s.last_result = nlopt::INVALID_ARGS;
            throw;
        } catch (const roundoff_limited&) {
            m_s.last_result = nlopt::ROUNDOFF_LIMITED;
            throw;
        } catch (const forced_stop&) {
            m_s.last_result = nlopt::FORCED_STOP;
            throw;
        } catch (...) {
            m_s.last_result = nlopt::FAILURE;
            throw std::runtime_error("nlopt failure");
        }
    }

    /// Everything a copy of the object copies besides the algorithm (cloned) and the stop flag.
    struct Settings {
        unsigned n = 0;
        std::vector<double> lb, ub;
        func f = nullptr;
        vfunc vf = nullptr;
        void* f_data = nullptr;
        bool maximize = false;
        std::vector<Constraint> cons;
        double stopval = -HUGE_VAL;
        bool stopval_set = false;
        double ftol_rel = 0, ftol_abs = 0, xtol_rel = 0;
        std::vector<double> xtol_abs;
        int maxeval = 0;
        int maxiter = 0;  // 0: derived from maxeval, or defaults::max_iter
        double maxtime = 0;
        unsigned population = 0;  // 0: defaults::pop_size
        std::uint64_t seed = 0;
        bool polish = false;
        std::string polish_method = defaults::polish_method;
        double polish_fraction = defaults::polish_fraction;
        double penalty = defaults::penalty;
        double penalty_power = defaults::penalty_power;
        ConstraintHandling constraint_handling;  // ConstraintHandling{}: the default handler
        int numevals = 0;
        result last_result = nlopt::FAILURE;
        double last_value = HUGE_VAL;
    };

    std::unique_ptr<Optimizer> m_alg;
    Settings m_s;
    std::atomic<bool> m_force{false};
    mutable std::string m_name_buf;
};

}  // namespace miso
