// Constraint handling: how an objective f(x) and inequality constraints g(x) <= 0 become the
// Fitness an algorithm compares.
//
// A ConstraintHandler is the one place that decides it. The Evaluator asks it for the fitness
// of every evaluation and for the order of the best point it records; the run loop shows it
// each iteration (t, T and, if it asks, the objectives and violations evaluated in that
// iteration), so a handler may adapt; the polish asks it whether a local method may take the
// constraints natively and what objective to minimise otherwise. The interface follows the two
// designs it was compared with: pagmo2's `unconstrain` meta-problem (a fixed transformation of
// (f, g) into what the algorithm sees, chosen by name) and pycma's constraint handlers (an
// object updated once per iteration with the population's constraint values).
//
// Handlers are chosen by name, with parameters, through a registry; the four built in are
// registered here:
//   "penalty"  static penalty f + λ·Σ max(0, g_k)^p (the paper's family of MATLAB codes);
//              parameters penalty (λ) and penalty_power (p);
//   "deb"      Deb's feasibility rules (Deb 2000);
//   "epsilon"  the ε-constraint method (Takahama & Sakai 2006, 2010); parameters theta, cp, tc;
//   "adaptive" the adaptive penalty method APM (Lemonge & Barbosa 2004).
// Each handler describes its parameters in a table of ParamSpec (core/params.hpp), validated
// exactly as an algorithm's parameters are. Code outside the library adds its own handler, with
// or without parameters, with register_constraint_handler and selects it with
// RunOptions::constraint_handling = ConstraintHandling(name, {{param, value}, ...}).
#pragma once

#include "miso/core/defaults.hpp"
#include "miso/core/params.hpp"
#include "miso/core/problem.hpp"
#include "miso/core/types.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace miso {

/// Parameter values of a constraint handler by name, in the order they were given.
using ConstraintParams = std::vector<std::pair<std::string, double>>;

/// A registered constraint handler by name, with the values of some of its parameters
/// (RunOptions::constraint_handling); a parameter not given takes its default. The built-in
/// names are constants, so `ConstraintHandling::deb` reads as it did when this was an enum; any
/// registered name converts from a string. A default-constructed one is the run default, the
/// static penalty: the one place that default is written.
class ConstraintHandling {
public:
    static constexpr const char* penalty = "penalty";
    static constexpr const char* deb = "deb";
    static constexpr const char* epsilon = "epsilon";
    static constexpr const char* adaptive = "adaptive";

    ConstraintHandling(const char* name = penalty) : m_name(name) {}
    ConstraintHandling(std::string name, ConstraintParams params = {})
        : m_name(std::move(name)), m_params(std::move(params)) {}
    const std::string& name() const { return m_name; }
    /// The parameters given, in the order given (checked against the handler's table when a run
    /// or make_constraint_handler builds the handler).
    const ConstraintParams& params() const { return m_params; }
    /// Sets one parameter (replacing a value given before).
    ConstraintHandling& set(const std::string& param, double value) {
        for (auto& p : m_params)
            if (p.first == param) {
                p.second = value;
                return *this;
            }
        m_params.emplace_back(param, value);
        return *this;
    }

private:
    std::string m_name;
    ConstraintParams m_params;
};

inline bool operator==(const ConstraintHandling& a, const ConstraintHandling& b) {
    return a.name() == b.name() && a.params() == b.params();
}
inline bool operator!=(const ConstraintHandling& a, const ConstraintHandling& b) { return !(a == b); }
/// "name", or "name:param=value,param=value" with the parameters given.
inline std::string to_string(const ConstraintHandling& c) {
    std::string s = c.name();
    for (std::size_t i = 0; i < c.params().size(); ++i)
        s += (i ? "," : ":") + c.params()[i].first + "=" + detail::fmt_double(c.params()[i].second);
    return s;
}

/// The run's settings a handler is built from.
struct ConstraintSettings {
    Index n_ineq = 0;            ///< number of constraints g_k
    /// λ of the static penalty and the polish's weight of v: the handler's own "penalty"
    /// parameter when it has one, the run's RunOptions::penalty otherwise.
    double penalty = defaults::penalty;
    double penalty_power = defaults::penalty_power;  ///< p of the static penalty (likewise)
    double feasibility_tol = 0.0;  ///< feasible when v = Σ max(0, g_k) <= this
    /// Every parameter of the handler's table with its value for this run (checked), in table order.
    ConstraintParams params;

    /// The value of the handler's parameter `name`; std::logic_error if its table has none.
    double param(const std::string& name) const {
        for (const auto& p : params)
            if (p.first == name) return p.second;
        throw std::logic_error("constraint handler parameter '" + name + "' is not in the handler's table");
    }
    /// The value of parameter `name`, or `fallback` when params does not list it (settings made by
    /// hand for a handler constructed directly rather than by make_constraint_handler).
    double param_or(const std::string& name, double fallback) const {
        for (const auto& p : params)
            if (p.first == name) return p.second;
        return fallback;
    }
};

/// What a handler sees once per iteration: after initialize() (t = 0) and after each iteration
/// t = 1..T. The evaluations are those since the previous call (the initial population at
/// t = 0); they are filled only for a handler whose observes_iterations() is true.
struct ConstraintIteration {
    Index t;
    Index T;
    Index n_ineq;
    const std::vector<double>& f;       ///< objectives (NaN as +inf), one per evaluation
    const std::vector<double>& v;       ///< total violations Σ max(0, g_k), one per evaluation
    const std::vector<double>& g_plus;  ///< max(0, g_k), n_ineq per evaluation, evaluation-major
    Index size() const { return static_cast<Index>(f.size()); }
};

/// How constraint violations enter an algorithm's comparisons (see the file comment).
///
/// fitness() must be a pure function of its arguments and of the handler's state, which only
/// iteration() changes: the Evaluator calls it in evaluation order on one thread, so the same
/// seed gives the same bits. Fitness values an algorithm stored earlier keep the key they got
/// then; a handler whose order changes with t (epsilon, adaptive) ranks old and new points by
/// the keys they were given.
class ConstraintHandler {
public:
    explicit ConstraintHandler(const ConstraintSettings& s) : m_settings(s) {}
    virtual ~ConstraintHandler() = default;

    /// What the algorithm compares for one evaluation: f is the raw objective with NaN as +inf,
    /// g the n_ineq constraint values, v = Σ max(0, g_k) (+inf if some g_k is NaN).
    virtual Fitness fitness(double f, const Vec& g, double v) const = 0;

    /// The order of the Evaluator's best point (so of the result), given fitness() = fit.
    /// Default: the algorithm's own order. A handler whose order changes during the run
    /// records by Deb's rules instead, so the result is the best point by one fixed order.
    virtual Fitness record_key(double f, const Vec& g, double v, const Fitness& fit) const {
        (void)f, (void)g, (void)v;
        return fit;
    }

    /// True to get each iteration's objectives and violations in iteration().
    virtual bool observes_iterations() const { return false; }
    /// Called once after initialize() (t = 0) and after every iteration t = 1..T.
    virtual void iteration(const ConstraintIteration& it) { (void)it; }

    /// Whether the polish may hand g(x) <= 0 to an NLopt method that takes constraints (COBYLA);
    /// false makes every polish minimise polish_objective().
    virtual bool polish_native_constraints() const { return true; }
    /// What a polish without native constraints minimises, given the point's record key:
    /// by default key.f + λ·key.v (the penalised objective under the static penalty, f + λ·v
    /// under Deb's rules).
    virtual double polish_objective(double f, const Vec& g, double v, const Fitness& key) const {
        (void)f, (void)g, (void)v;
        return key.f + m_settings.penalty * key.v;
    }

    const ConstraintSettings& settings() const { return m_settings; }

protected:
    /// Deb's order: feasible points (v <= tol) by f, then infeasible ones by v.
    Fitness deb_key(double f, double v) const { return Fitness{f, v <= m_settings.feasibility_tol ? 0.0 : v}; }

    ConstraintSettings m_settings;
};

/// Static penalty: the algorithm sees f + λ·Σ max(0, g_k)^p (v = 0); +inf if some g_k is NaN.
class PenaltyHandler final : public ConstraintHandler {
public:
    using ConstraintHandler::ConstraintHandler;
    /// λ and p. A run that does not give them takes RunOptions::penalty and penalty_power, whose
    /// values are checked against these specs too (the run-option table reads its ranges from here).
    static const std::vector<ParamSpec>& param_specs() {
        static const std::vector<ParamSpec> specs = {
            {"penalty", "lambda, the weight of the violations (under every handler also the polish's weight of v)",
             defaults::penalty, 0.0, inf, false, {}, false},
            {"penalty_power", "p, the exponent of each violation max(0, g_k)", defaults::penalty_power, 0.0, inf,
             false, {}, true}};
        return specs;
    }
    Fitness fitness(double f, const Vec& g, double v) const override {
        double term = 0.0;
        if (v > 0.0) {
            for (Index k = 0; k < g.size(); ++k)
                if (g[k] > 0.0) term += std::pow(g[k], m_settings.penalty_power);
            if (std::isinf(v)) term = inf;
            term *= m_settings.penalty;
        }
        return Fitness{f + term, 0.0};
    }
};

/// Deb's feasibility rules (Deb 2000, "An efficient constraint handling method for genetic
/// algorithms"): (f, v) compared lexicographically, v = 0 within the feasibility tolerance.
class DebHandler final : public ConstraintHandler {
public:
    using ConstraintHandler::ConstraintHandler;
    Fitness fitness(double f, const Vec& g, double v) const override {
        (void)g;
        return deb_key(f, v);
    }
};

/// The ε-constraint method's schedule (Takahama & Sakai 2006, 2010).
struct EpsilonOptions {
    double theta = 0.2;  ///< ε(0) is the violation of the θ·N-th least violating initial individual
    double cp = 5.0;     ///< exponent of the decay (1 - t/T_c)^cp
    double tc = 0.2;     ///< T_c = tc·T: ε is 0 from iteration T_c on
};

/// The ε-constraint method: ε level comparisons (Takahama & Sakai): two points whose violations
/// are both <= ε, or equal, are compared by f, otherwise by v. Encoded in a Fitness as
/// (f, v <= ε ? 0 : v), which the lexicographic Fitness order turns into exactly that
/// comparison. The level follows their schedule:
///   ε(0) = v(x_θ), x_θ the θ-th least violating individual of the initial population,
///   ε(t) = ε(0)·(1 - t/T_c)^cp for 0 < t < T_c, and 0 for t >= T_c.
/// The evaluations of iteration t + 1 use ε(t), as in their εDE loop. Before ε(0) is known
/// (the initial population itself) the level is 0, i.e. Deb's rules.
class EpsilonConstraintHandler final : public ConstraintHandler {
public:
    /// theta, cp and tc, with EpsilonOptions{}'s defaults.
    static const std::vector<ParamSpec>& param_specs() {
        static const EpsilonOptions d{};
        static const std::vector<ParamSpec> specs = {
            {"theta", "epsilon(0) is the violation of the theta*N-th least violating initial individual", d.theta,
             0.0, 1.0, false, {}, true},
            {"cp", "exponent of the decay epsilon(t) = epsilon(0)*(1 - t/T_c)^cp", d.cp, 0.0, inf, false, {}, true},
            {"tc", "T_c = tc*T: epsilon is 0 from iteration T_c on", d.tc, 0.0, inf, false, {}, true}};
        return specs;
    }

    /// The handler with the run's parameters (s.params: theta, cp, tc; EpsilonOptions{}'s where
    /// s.params does not list them).
    explicit EpsilonConstraintHandler(const ConstraintSettings& s)
        : EpsilonConstraintHandler(s, EpsilonOptions{s.param_or("theta", EpsilonOptions{}.theta),
                                                     s.param_or("cp", EpsilonOptions{}.cp),
                                                     s.param_or("tc", EpsilonOptions{}.tc)}) {}
    EpsilonConstraintHandler(const ConstraintSettings& s, EpsilonOptions o) : ConstraintHandler(s), m_o(o) {
        const auto& specs = param_specs();
        const std::string who = "constraint handler 'epsilon'";
        detail::check_param_value(specs[0], o.theta, who);
        detail::check_param_value(specs[1], o.cp, who);
        detail::check_param_value(specs[2], o.tc, who);
    }

    Fitness fitness(double f, const Vec& g, double v) const override {
        (void)g;
        return Fitness{f, (v <= m_eps || v <= m_settings.feasibility_tol) ? 0.0 : v};
    }
    Fitness record_key(double f, const Vec& g, double v, const Fitness& fit) const override {
        (void)g, (void)fit;
        return deb_key(f, v);
    }
    bool observes_iterations() const override { return true; }

    void iteration(const ConstraintIteration& it) override {
        if (it.t == 0) {
            std::vector<double> v;
            v.reserve(it.v.size());
            for (double vi : it.v)
                if (std::isfinite(vi)) v.push_back(vi);
            m_eps0 = 0.0;
            if (!v.empty()) {
                // θ-th individual of the initial population sorted by violation (1-based θ = θ·N).
                const auto n = static_cast<double>(it.size());
                auto k = static_cast<std::size_t>(std::max(1.0, std::round(m_o.theta * n))) - 1;
                k = std::min(k, v.size() - 1);
                std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
                m_eps0 = v[k];
            }
        }
        m_eps = level(m_eps0, it.t, it.T);
    }

    /// ε(t) for ε(0) = eps0 and a run of T iterations.
    double level(double eps0, Index t, Index T) const {
        const double Tc = m_o.tc * static_cast<double>(T);
        const double tt = static_cast<double>(t);
        if (tt >= Tc) return 0.0;
        return eps0 * std::pow(1.0 - tt / Tc, m_o.cp);
    }
    /// The level the next evaluations are compared with.
    double epsilon() const { return m_eps; }
    double epsilon0() const { return m_eps0; }

private:
    EpsilonOptions m_o;
    double m_eps = 0.0;
    double m_eps0 = 0.0;
};

/// The adaptive penalty method APM (Lemonge, A.C.C. & Barbosa, H.J.C., "An adaptive penalty
/// scheme for genetic algorithms in structural optimization", Int. J. Numer. Meth. Engng 59
/// (2004) 703-736). Feasible points are ranked by f; an infeasible one by
///   F(x) = f̄(x) + Σ_j k_j v_j(x),  f̄(x) = max(f(x), <f>),
///   k_j = |<f>| · <v_j> / Σ_l <v_l>²,
/// with v_j = max(0, g_j), and <f>, <v_j> the averages over the population. The coefficients
/// are recomputed every iteration from the points evaluated in it (the initial population at
/// t = 0); the paper averages over the current population. Before the first coefficients
/// exist (the initial population itself) infeasible points rank after every feasible one by
/// Deb's rules, which is also how they compare with any penalised point later.
class AdaptivePenaltyHandler final : public ConstraintHandler {
public:
    using ConstraintHandler::ConstraintHandler;

    Fitness fitness(double f, const Vec& g, double v) const override {
        if (v <= m_settings.feasibility_tol) return Fitness{f, 0.0};
        if (!m_ready || !std::isfinite(v)) return Fitness{f, v};
        double F = f > m_favg ? f : m_favg;  // f̄(x)
        for (Index k = 0; k < g.size(); ++k)
            if (g[k] > 0.0) F += m_k[static_cast<std::size_t>(k)] * g[k];
        return Fitness{F, 0.0};
    }
    Fitness record_key(double f, const Vec& g, double v, const Fitness& fit) const override {
        (void)g, (void)fit;
        return deb_key(f, v);
    }
    bool observes_iterations() const override { return true; }

    void iteration(const ConstraintIteration& it) override {
        const auto m = static_cast<std::size_t>(it.n_ineq);
        double fsum = 0.0;
        std::size_t nf = 0;
        std::vector<double> vavg(m, 0.0);
        for (std::size_t i = 0; i < it.f.size(); ++i) {
            if (!std::isfinite(it.f[i]) || !std::isfinite(it.v[i])) continue;
            fsum += it.f[i];
            ++nf;
            for (std::size_t j = 0; j < m; ++j) vavg[j] += it.g_plus[i * m + j];
        }
        if (nf == 0) return;  // nothing finite evaluated: keep the coefficients
        m_favg = fsum / static_cast<double>(nf);
        double denom = 0.0;
        for (auto& a : vavg) {
            a /= static_cast<double>(nf);
            denom += a * a;
        }
        m_k.assign(m, 0.0);
        if (denom > 0.0)
            for (std::size_t j = 0; j < m; ++j) m_k[j] = std::abs(m_favg) * vavg[j] / denom;  // k_j
        m_ready = true;
    }

    /// The current coefficients k_j and average objective <f>.
    const std::vector<double>& coefficients() const { return m_k; }
    double average_objective() const { return m_favg; }

private:
    std::vector<double> m_k;
    double m_favg = 0.0;
    bool m_ready = false;
};

using ConstraintHandlerFactory = std::function<std::unique_ptr<ConstraintHandler>(const ConstraintSettings&)>;

/// A registry entry: what constraint_handlers() lists and what a run builds its handler from.
struct ConstraintHandlerInfo {
    std::string name;
    std::string doc;                ///< one line
    std::vector<ParamSpec> params;  ///< the handler's parameters (ConstraintSettings::params)
    ConstraintHandlerFactory make;
};

namespace detail {

template <class H>
ConstraintHandlerFactory handler_factory() {
    return [](const ConstraintSettings& s) { return std::unique_ptr<ConstraintHandler>(std::make_unique<H>(s)); };
}

struct ConstraintHandlerRegistry {
    std::mutex mutex;
    std::vector<ConstraintHandlerInfo> entries;  ///< in registration order

    ConstraintHandlerRegistry() {
        // The built-in handlers, one entry each.
        entries.push_back({ConstraintHandling::penalty, "static penalty f + lambda*sum max(0, g_k)^p",
                           PenaltyHandler::param_specs(), handler_factory<PenaltyHandler>()});
        entries.push_back({ConstraintHandling::deb, "Deb's feasibility rules: feasible by f, then by violation",
                           {}, handler_factory<DebHandler>()});
        entries.push_back({ConstraintHandling::epsilon,
                           "epsilon-constraint method (Takahama & Sakai): Deb's rules with a decreasing tolerance",
                           EpsilonConstraintHandler::param_specs(), handler_factory<EpsilonConstraintHandler>()});
        entries.push_back({ConstraintHandling::adaptive,
                           "adaptive penalty APM (Lemonge & Barbosa): coefficients from each iteration's averages",
                           {}, handler_factory<AdaptivePenaltyHandler>()});
    }
};

inline ConstraintHandlerRegistry& constraint_handler_registry() {
    static ConstraintHandlerRegistry r;
    return r;
}

inline std::string quoted_handler_names(const ConstraintHandlerRegistry& r) {
    std::string s;
    for (const auto& e : r.entries) s += (s.empty() ? "'" : ", '") + e.name + "'";
    return s;
}

/// The entry of a registered name (a copy, so the lock is not held while it is used).
inline ConstraintHandlerInfo find_constraint_handler(const std::string& name) {
    auto& r = constraint_handler_registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (const auto& e : r.entries)
        if (e.name == name) return e;
    throw std::invalid_argument("unknown constraint_handling '" + name + "'; expected one of " +
                                quoted_handler_names(r));
}

/// The settings a run builds handler `h` with: the parameters given checked against the handler's
/// table (unknown or repeated names and values outside a spec's range refused with
/// std::invalid_argument naming them), every other parameter at its default, except that a
/// parameter named "penalty" or "penalty_power" not given takes the run's value (s.penalty,
/// s.penalty_power), and s.penalty, s.penalty_power take the handler's values of them.
inline ConstraintSettings handler_settings(const ConstraintHandlerInfo& info, const ConstraintHandling& h,
                                           ConstraintSettings s) {
    const std::string who = "constraint handler '" + info.name + "'";
    for (std::size_t i = 0; i < h.params().size(); ++i) {
        const auto& given = h.params()[i];
        const ParamSpec* spec = nullptr;
        for (const auto& p : info.params)
            if (p.name == given.first) spec = &p;
        if (!spec) {
            std::string known;
            for (const auto& p : info.params) known += (known.empty() ? "" : ", ") + p.name;
            throw std::invalid_argument("unknown parameter '" + given.first + "' for " + who +
                                        "; known parameters: " + (known.empty() ? "(none)" : known));
        }
        for (std::size_t j = 0; j < i; ++j)
            if (h.params()[j].first == given.first)
                throw std::invalid_argument("parameter '" + given.first + "' of " + who + " is given twice");
        check_param_value(*spec, given.second, who);
    }
    s.params.clear();
    for (const auto& p : info.params) {
        double value = p.name == "penalty" ? s.penalty : p.name == "penalty_power" ? s.penalty_power : p.default_value;
        for (const auto& given : h.params())
            if (given.first == p.name) value = given.second;
        s.params.emplace_back(p.name, value);
        if (p.name == "penalty") s.penalty = value;
        if (p.name == "penalty_power") s.penalty_power = value;
    }
    return s;
}

}  // namespace detail

/// Registers a handler and its parameter table; throws std::invalid_argument for an empty or
/// taken name, an empty factory, a parameter named twice or a default outside its own range.
inline void register_constraint_handler(ConstraintHandlerInfo info) {
    if (info.name.empty()) throw std::invalid_argument("constraint handler name must not be empty");
    if (!info.make) throw std::invalid_argument("constraint handler '" + info.name + "' has no factory");
    for (std::size_t i = 0; i < info.params.size(); ++i) {
        const auto& p = info.params[i];
        if (p.name.empty()) throw std::invalid_argument("a parameter of constraint handler '" + info.name + "' has no name");
        for (std::size_t j = 0; j < i; ++j)
            if (info.params[j].name == p.name)
                throw std::invalid_argument("constraint handler '" + info.name + "' declares parameter '" + p.name +
                                            "' twice");
        if (!detail::accepts(p, p.default_value))
            throw std::invalid_argument("the default " + detail::fmt_double(p.default_value) + " of parameter '" +
                                        p.name + "' of constraint handler '" + info.name + "' is outside its range " +
                                        detail::range_text(p));
    }
    auto& r = detail::constraint_handler_registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (const auto& e : r.entries)
        if (e.name == info.name)
            throw std::invalid_argument("constraint handler '" + info.name + "' is already registered");
    r.entries.push_back(std::move(info));
}

/// Registers a handler without parameters under a new name.
inline void register_constraint_handler(const std::string& name, ConstraintHandlerFactory factory,
                                        std::string doc = "") {
    register_constraint_handler(ConstraintHandlerInfo{name, std::move(doc), {}, std::move(factory)});
}

/// The registered handlers with their parameters, built-in ones first.
inline std::vector<ConstraintHandlerInfo> constraint_handlers() {
    auto& r = detail::constraint_handler_registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    return r.entries;
}

/// The registered names, built-in ones first: what constraint_handling accepts.
inline std::vector<std::string> constraint_handler_names() {
    std::vector<std::string> names;
    for (const auto& e : constraint_handlers()) names.push_back(e.name);
    return names;
}

/// A new handler for one run; throws std::invalid_argument for an unknown name, or an unknown or
/// out-of-range parameter (detail::handler_settings).
inline std::unique_ptr<ConstraintHandler> make_constraint_handler(const ConstraintHandling& handling,
                                                                  const ConstraintSettings& s) {
    const auto info = detail::find_constraint_handler(handling.name());
    auto h = info.make(detail::handler_settings(info, handling, s));
    if (!h) throw std::invalid_argument("constraint handler '" + handling.name() + "' factory returned nothing");
    return h;
}

/// Checks a handler and its parameters (as a run would) and returns it: the early refusal of a
/// bad constraint_handling, before any evaluation.
inline ConstraintHandling checked_constraint_handling(const ConstraintHandling& handling) {
    detail::handler_settings(detail::find_constraint_handler(handling.name()), handling, ConstraintSettings{});
    return handling;
}

/// Checks that s names a registered handler and returns it as a ConstraintHandling.
inline ConstraintHandling constraint_handling_from_string(const std::string& s) {
    return checked_constraint_handling(ConstraintHandling(s));
}

/// The values a run of `handling` uses for every parameter of its handler, in table order.
inline ConstraintParams constraint_handler_values(const ConstraintHandling& handling,
                                                  const ConstraintSettings& s = {}) {
    return detail::handler_settings(detail::find_constraint_handler(handling.name()), handling, s).params;
}

}  // namespace miso
