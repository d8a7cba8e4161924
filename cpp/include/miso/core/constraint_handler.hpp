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
// Handlers are chosen by name through a registry; the four built in are registered here:
//   "penalty"  static penalty f + λ·Σ max(0, g_k)^p (the paper's family of MATLAB codes);
//   "deb"      Deb's feasibility rules (Deb 2000);
//   "epsilon"  the ε-constraint method (Takahama & Sakai 2006, 2010);
//   "adaptive" the adaptive penalty method APM (Lemonge & Barbosa 2004).
// Code outside the library adds its own with register_constraint_handler(name, factory) and
// selects it with RunOptions::constraint_handling = name.
#pragma once

#include "miso/core/defaults.hpp"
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

/// The name of a registered constraint handler (RunOptions::constraint_handling). The
/// built-in names are constants, so `ConstraintHandling::deb` reads as it did when this was an
/// enum; any registered name converts from a string. A default-constructed one is the run
/// default, the static penalty: the one place that default is written.
class ConstraintHandling {
public:
    static constexpr const char* penalty = "penalty";
    static constexpr const char* deb = "deb";
    static constexpr const char* epsilon = "epsilon";
    static constexpr const char* adaptive = "adaptive";

    ConstraintHandling(const char* name = penalty) : m_name(name) {}
    ConstraintHandling(std::string name) : m_name(std::move(name)) {}
    const std::string& name() const { return m_name; }

private:
    std::string m_name;
};

inline bool operator==(const ConstraintHandling& a, const ConstraintHandling& b) { return a.name() == b.name(); }
inline bool operator!=(const ConstraintHandling& a, const ConstraintHandling& b) { return !(a == b); }
inline const std::string& to_string(const ConstraintHandling& c) { return c.name(); }

/// The run's settings a handler is built from.
struct ConstraintSettings {
    Index n_ineq = 0;            ///< number of constraints g_k
    double penalty = defaults::penalty;  ///< λ of the static penalty (and the polish's weight of v)
    double penalty_power = defaults::penalty_power;  ///< p of the static penalty
    double feasibility_tol = 0.0;  ///< feasible when v = Σ max(0, g_k) <= this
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
    explicit EpsilonConstraintHandler(const ConstraintSettings& s, EpsilonOptions o = {})
        : ConstraintHandler(s), m_o(o) {
        if (!(o.theta > 0.0 && o.theta <= 1.0))
            throw std::invalid_argument("epsilon theta must be in (0, 1], got " + detail::fmt_double(o.theta));
        if (!(o.cp > 0.0) || !std::isfinite(o.cp))
            throw std::invalid_argument("epsilon cp must be finite and > 0, got " + detail::fmt_double(o.cp));
        if (!(o.tc > 0.0) || !std::isfinite(o.tc))
            throw std::invalid_argument("epsilon tc must be finite and > 0, got " + detail::fmt_double(o.tc));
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

namespace detail {

template <class H>
ConstraintHandlerFactory handler_factory() {
    return [](const ConstraintSettings& s) { return std::unique_ptr<ConstraintHandler>(std::make_unique<H>(s)); };
}

struct ConstraintHandlerRegistry {
    std::mutex mutex;
    std::vector<std::pair<std::string, ConstraintHandlerFactory>> entries;  ///< in registration order

    ConstraintHandlerRegistry() {
        // The built-in handlers, one line each.
        entries.emplace_back(ConstraintHandling::penalty, handler_factory<PenaltyHandler>());
        entries.emplace_back(ConstraintHandling::deb, handler_factory<DebHandler>());
        entries.emplace_back(ConstraintHandling::epsilon, handler_factory<EpsilonConstraintHandler>());
        entries.emplace_back(ConstraintHandling::adaptive, handler_factory<AdaptivePenaltyHandler>());
    }
};

inline ConstraintHandlerRegistry& constraint_handler_registry() {
    static ConstraintHandlerRegistry r;
    return r;
}

inline std::string quoted_handler_names(const ConstraintHandlerRegistry& r) {
    std::string s;
    for (const auto& e : r.entries) s += (s.empty() ? "'" : ", '") + e.first + "'";
    return s;
}

}  // namespace detail

/// Registers a handler under a new name; throws std::invalid_argument for an empty or taken
/// name or an empty factory.
inline void register_constraint_handler(const std::string& name, ConstraintHandlerFactory factory) {
    if (name.empty()) throw std::invalid_argument("constraint handler name must not be empty");
    if (!factory) throw std::invalid_argument("constraint handler '" + name + "' has no factory");
    auto& r = detail::constraint_handler_registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (const auto& e : r.entries)
        if (e.first == name) throw std::invalid_argument("constraint handler '" + name + "' is already registered");
    r.entries.emplace_back(name, std::move(factory));
}

/// The registered names, built-in ones first: what constraint_handling accepts.
inline std::vector<std::string> constraint_handler_names() {
    auto& r = detail::constraint_handler_registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    std::vector<std::string> names;
    for (const auto& e : r.entries) names.push_back(e.first);
    return names;
}

/// A new handler of the given name for one run; throws std::invalid_argument for an unknown name.
inline std::unique_ptr<ConstraintHandler> make_constraint_handler(const ConstraintHandling& name,
                                                                  const ConstraintSettings& s) {
    ConstraintHandlerFactory f;
    {
        auto& r = detail::constraint_handler_registry();
        std::lock_guard<std::mutex> lock(r.mutex);
        for (const auto& e : r.entries)
            if (e.first == name.name()) f = e.second;
        if (!f)
            throw std::invalid_argument("unknown constraint_handling '" + name.name() + "'; expected one of " +
                                        detail::quoted_handler_names(r));
    }
    auto h = f(s);
    if (!h) throw std::invalid_argument("constraint handler '" + name.name() + "' factory returned nothing");
    return h;
}

/// Checks that s names a registered handler and returns it as a ConstraintHandling.
inline ConstraintHandling constraint_handling_from_string(const std::string& s) {
    auto& r = detail::constraint_handler_registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (const auto& e : r.entries)
        if (e.first == s) return ConstraintHandling(s);
    throw std::invalid_argument("unknown constraint_handling '" + s + "'; expected one of " +
                                detail::quoted_handler_names(r));
}

}  // namespace miso
