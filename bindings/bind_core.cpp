// Core bindings: the Problem type, Python objectives as Problems, the registry and the run.
// Only type conversion lives here; the logic is in the C++ core and in python/miso_cpp.
#include "bindings.hpp"

#include <miso/miso.hpp>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <iterator>
#include <memory>
#include <string>
#include <type_traits>
#include <variant>

namespace py = pybind11;

namespace miso::py {
namespace {

using Array = ::py::array_t<double, ::py::array::c_style | ::py::array::forcecast>;

Vec to_vec(const Array& a, Index expected, const char* what) {
    if (a.ndim() != 1 || a.shape(0) != expected)
        throw std::invalid_argument(std::string(what) + " must have shape (" + std::to_string(expected) + ",), got " +
                                    (a.ndim() == 1 ? "(" + std::to_string(a.shape(0)) + ",)"
                                                   : std::to_string(a.ndim()) + " dimensions"));
    return Eigen::Map<const Vec>(a.data(), expected);
}

Array to_array(const Vec& v) {
    Array a(v.size());
    std::copy(v.data(), v.data() + v.size(), a.mutable_data());
    return a;
}

/// (n, D) C-ordered numpy copy of a D x n column-major block.
Array rows_array(const Eigen::Ref<const Mat>& X) {
    Array a({X.cols(), X.rows()});
    double* out = a.mutable_data();
    for (Index j = 0; j < X.cols(); ++j)
        for (Index d = 0; d < X.rows(); ++d) out[j * X.rows() + d] = X(d, j);
    return a;
}

/// numpy, imported once (the GIL is held whenever it is used).
::py::module_& numpy() {
    static ::py::module_* np = new ::py::module_(::py::module_::import("numpy"));
    return *np;
}

std::string type_name(const ::py::handle& h) { return ::py::str(::py::type::of(h).attr("__name__")); }

std::string shape_of(const ::py::object& a) {
    std::string s = "(";
    const ::py::tuple shape = a.attr("shape");
    for (std::size_t i = 0; i < shape.size(); ++i)
        s += (i ? ", " : "") + std::string(::py::str(shape[i]));
    return s + (shape.size() == 1 ? ",)" : ")");
}

/// A number as Python writes it (repr of a float): the format of the library's messages here.
std::string python_repr(double v) { return ::py::repr(::py::float_(v)).cast<std::string>(); }

/// True for a numpy array or scalar whose dtype holds real numbers (signed, unsigned, float).
bool real_dtype(const ::py::object& a) {
    const std::string kind = ::py::str(a.attr("dtype").attr("kind"));
    return kind == "f" || kind == "i" || kind == "u";
}

/// The objective's value at one point: a real number (float, int, numpy real scalar, a
/// numbers.Real such as Fraction) or a one-element array of a real dtype. Everything else
/// (None, bool, str, complex, objects) is refused with the type named, rather than converted.
double objective_value(const ::py::object& r) {
    PyObject* p = r.ptr();
    if (PyFloat_Check(p)) return PyFloat_AS_DOUBLE(p);  // float and numpy.float64
    auto refuse = [&](const std::string& what) {
        return std::invalid_argument("the objective must return a real scalar (a float or int), got " + what);
    };
    if (PyBool_Check(p)) throw refuse("bool");
    if (PyLong_Check(p)) {
        const double v = PyLong_AsDouble(p);
        if (v == -1.0 && PyErr_Occurred()) {
            PyErr_Clear();
            throw refuse("an int too large for a double");
        }
        return v;
    }
    if (::py::isinstance(r, numpy().attr("ndarray")) || ::py::isinstance(r, numpy().attr("generic"))) {
        if (!real_dtype(r))
            throw refuse(type_name(r) + " of dtype " + std::string(::py::str(r.attr("dtype"))));
        if (r.attr("size").cast<::py::ssize_t>() != 1)
            throw refuse("an array of shape " + shape_of(r));
        return ::py::cast<Array>(r).data()[0];
    }
    static ::py::object* real = new ::py::object(::py::module_::import("numbers").attr("Real"));
    if (::py::isinstance(r, *real)) return ::py::float_(r).cast<double>();
    throw refuse(type_name(r));
}

/// The objective's values for a population of n points: an array-like of n real numbers,
/// shape (n,) — or (n, 1) or (1, n), which scipy's vectorized objectives may return too. The rule
/// is numpy's dtype: int, unsigned or float. Object arrays are refused whatever they hold (numpy
/// itself does not treat them as numbers), and so is a sequence with a bool among its numbers
/// (numpy would promote [True, 2.0] to floats). `source` begins the messages ("the objective
/// returned", "tell(): f is").
void objective_values(const ::py::object& r, Eigen::Ref<Vec> f, const std::string& source) {
    const auto n = static_cast<::py::ssize_t>(f.size());
    const std::string expected = "(" + std::to_string(n) + ",) (or (" + std::to_string(n) + ", 1), (1, " +
                                 std::to_string(n) + "))";
    ::py::object a;
    try {
        a = numpy().attr("asarray")(r);
    } catch (::py::error_already_set&) {
        throw std::invalid_argument(source + " " + type_name(r) +
                                    ", which is not an array; expected an array of shape " + expected);
    }
    if (!real_dtype(a))
        throw std::invalid_argument(source + " " +
                                    (::py::isinstance(r, numpy().attr("ndarray")) ? std::string("an array")
                                                                                  : type_name(r)) +
                                    " of dtype " + std::string(::py::str(a.attr("dtype"))) +
                                    "; expected real numbers (float or int) of shape " + expected);
    if (!::py::isinstance(r, numpy().attr("ndarray"))) {
        const ::py::object bool_type = numpy().attr("bool_");
        for (const ::py::handle item : numpy().attr("asarray")(r, ::py::arg("dtype") = "object").attr("ravel")())
            if (PyBool_Check(item.ptr()) || ::py::isinstance(item, bool_type))
                throw std::invalid_argument(source + " " + type_name(r) +
                                            " with a bool among its values; expected real numbers (float or int)");
    }
    const ::py::tuple shape = a.attr("shape");
    const auto dim = [&](std::size_t i) { return shape[i].cast<::py::ssize_t>(); };
    const bool ok = (shape.size() == 1 && dim(0) == n) ||
                    (shape.size() == 2 && ((dim(0) == n && dim(1) == 1) || (dim(0) == 1 && dim(1) == n))) ||
                    (shape.size() == 0 && n == 1);
    if (!ok)
        throw std::invalid_argument(source + " an array of shape " + shape_of(a) +
                                    " for a population of " + std::to_string(n) +
                                    " points; expected an array of shape " + expected);
    Array values = ::py::cast<Array>(a);
    for (Index j = 0; j < f.size(); ++j) f[j] = values.data()[j];
}

/// A Python objective seen as a miso::Problem. The GIL is taken for each call, so a run can
/// release it; thread_safe() is false so nothing calls it concurrently.
///
/// Optional constraints g(x) <= 0 (python/miso_cpp/constraints.py turns scipy's forms into them
/// and checks their values): a callable of one point returning (n_ineq,) values, or of an (n, D)
/// array returning (n, n_ineq) rows. The batch one is called once per evaluate_batch; the
/// Evaluator then asks for each point's row, in the batch's order.
class PyProblem final : public Problem {
public:
    enum class Mode { point, vectorized, batch };

    PyProblem(::py::object fun, Vec lower, Vec upper, Mode mode, std::string name, ::py::object constraints = {},
              Index n_ineq = 0, bool constraints_batch = false)
        : m_fun(std::move(fun)), m_lower(std::move(lower)), m_upper(std::move(upper)), m_mode(mode),
          m_name(std::move(name)), m_con(std::move(constraints)), m_n_ineq(m_con ? n_ineq : 0),
          m_con_batch(constraints_batch) {
        detail::check_bounds(m_lower, m_upper, python_repr);
        if (m_n_ineq < 0) throw std::invalid_argument("n_ineq must be >= 0, got " + std::to_string(m_n_ineq));
    }
    ~PyProblem() override {
        ::py::gil_scoped_acquire gil;
        m_fun = ::py::object();
        m_con = ::py::object();
    }

    Index dim() const override { return m_lower.size(); }
    const Vec& lower() const override { return m_lower; }
    const Vec& upper() const override { return m_upper; }
    std::string name() const override { return m_name; }
    bool thread_safe() const override { return false; }
    bool has_batch_evaluation() const override { return m_mode != Mode::point; }

    double evaluate(const Eigen::Ref<const Vec>& x) const override {
        if (m_mode != Mode::point) {
            Vec f(1);
            evaluate_batch(x, f);
            return f[0];
        }
        ::py::gil_scoped_acquire gil;
        ::py::object r = m_fun(to_array(x));
        return objective_value(r);
    }

    void evaluate_batch(const Eigen::Ref<const Mat>& X, Eigen::Ref<Vec> f) const override {
        if (m_mode == Mode::point) {
            for (Index j = 0; j < X.cols(); ++j) f[j] = evaluate(X.col(j));
            return;
        }
        ::py::gil_scoped_acquire gil;
        Array points = rows_array(X);  // (n, D)
        ::py::object r = m_mode == Mode::batch ? m_fun(points) : m_fun(points.attr("T"));
        objective_values(r, f, "the objective returned");
        if (m_n_ineq > 0 && m_con_batch) {
            m_cached_X = X;
            m_cached_G = constraint_rows(m_con(points), X.cols());
            m_cursor = 0;
        }
    }

    Index n_ineq() const override { return m_n_ineq; }

    void constraints(const Eigen::Ref<const Vec>& x, Eigen::Ref<Vec> g) const override {
        if (m_n_ineq == 0) return;
        const Index k = m_cached_X.cols();
        for (Index s = 0; s < k; ++s) {  // the next point of the last batch, else any of them
            const Index j = (m_cursor + s) % k;
            if ((m_cached_X.col(j).array() == x.array()).all()) {
                g = m_cached_G.col(j);
                m_cursor = j + 1;
                return;
            }
        }
        ::py::gil_scoped_acquire gil;
        if (m_con_batch) {
            Array one({::py::ssize_t(1), static_cast<::py::ssize_t>(x.size())});
            std::copy(x.data(), x.data() + x.size(), one.mutable_data());
            g = constraint_rows(m_con(one), 1).col(0);
        } else {
            g = constraint_rows(m_con(to_array(x)), 1).col(0);
        }
    }

private:
    /// n_ineq x n from the (n, n_ineq) array (or (n_ineq,) for one point) the Python side returns.
    Mat constraint_rows(const ::py::object& r, Index n) const {
        Array a = ::py::cast<Array>(r);
        const bool ok = (a.ndim() == 2 && a.shape(0) == n && a.shape(1) == m_n_ineq) ||
                        (a.ndim() == 1 && n == 1 && a.shape(0) == m_n_ineq);
        if (!ok)
            throw std::invalid_argument("the constraints returned an array of shape " + shape_of(a) + " for " +
                                        std::to_string(n) + " points; expected (" + std::to_string(n) + ", " +
                                        std::to_string(m_n_ineq) + ")");
        Mat G(m_n_ineq, n);
        for (Index j = 0; j < n; ++j)
            for (Index k = 0; k < m_n_ineq; ++k) G(k, j) = a.data()[j * m_n_ineq + k];
        return G;
    }

    ::py::object m_fun;
    Vec m_lower, m_upper;
    Mode m_mode;
    std::string m_name;
    ::py::object m_con;
    Index m_n_ineq;
    bool m_con_batch;
    mutable Mat m_cached_X, m_cached_G;  ///< the last batch's points and constraint values
    mutable Index m_cursor = 0;
};

}  // namespace

::py::dict result_to_dict(const Result& r) {
    ::py::dict d;
    d["algorithm"] = r.algorithm;
    d["x"] = to_array(r.x);
    d["fun"] = r.f;
    d["violation"] = r.violation;
    d["feasible"] = r.feasible;
    d["nfev"] = r.nfev;
    d["nit"] = r.nit;
    d["polish_nfev"] = r.polish_nfev;
    d["polish_method"] = r.polish_method;
    d["status"] = static_cast<int>(r.status);
    d["status_name"] = status_name(r.status);
    d["message"] = r.message;
    d["seed"] = r.seed;
    d["elapsed"] = r.elapsed;
    d["worker_cpu_time"] = r.worker_cpu_time;
    const History& h = r.history;
    ::py::dict hist;
    hist["nfev"] = ::py::array_t<Index>(static_cast<::py::ssize_t>(h.nfev.size()), h.nfev.data());
    auto vec = [](const std::vector<double>& v) {
        return ::py::array_t<double>(static_cast<::py::ssize_t>(v.size()), v.data());
    };
    hist["best"] = vec(h.best);
    if (!h.diversity.empty()) {
        hist["mean_fitness"] = vec(h.mean_fitness);
        hist["diversity"] = vec(h.diversity);
        hist["inertia"] = vec(h.inertia);
        hist["exploration"] = vec(h.exploration);
        hist["exploitation"] = vec(h.exploitation);
    }
    if (!h.positions.empty()) {
        const auto T = static_cast<::py::ssize_t>(h.positions.size());
        const auto N = static_cast<::py::ssize_t>(h.positions[0].cols());
        const auto D = static_cast<::py::ssize_t>(h.positions[0].rows());
        ::py::array_t<double> pos({T, N, D});
        ::py::array_t<double> fit({T, N});
        double* p = pos.mutable_data();
        double* q = fit.mutable_data();
        for (::py::ssize_t t = 0; t < T; ++t) {
            const Mat& X = h.positions[static_cast<std::size_t>(t)];
            for (::py::ssize_t i = 0; i < N; ++i) {
                for (::py::ssize_t k = 0; k < D; ++k) p[(t * N + i) * D + k] = X(k, i);
                q[t * N + i] = h.population_fitness[static_cast<std::size_t>(t)][static_cast<std::size_t>(i)];
            }
        }
        hist["positions"] = pos;
        hist["population_fitness"] = fit;
    }
    d["history"] = hist;
    return d;
}

// Conversions of the run options: a value of the wrong type or out of the C++ type's range is
// refused with the option's name and range (pybind11's own cast error names neither); the values
// are then checked against the table (detail::check_run_option_values).

/// The keys a run's options dict may have: the table's options and these.
const char* const kOtherRunKeys[] = {"constraint_handling", "init", "params", "callback"};

::py::object option(const ::py::dict& d, const char* key) {
    return d.contains(key) && !d[key].is_none() ? ::py::object(d[key]) : ::py::object();
}

std::string repr_of(const ::py::handle& h) { return ::py::repr(h); }

bool is_bool(const ::py::handle& h) {
    return PyBool_Check(h.ptr()) || ::py::isinstance(h, numpy().attr("bool_"));
}

/// A count option: an int (Python or numpy, not bool) that fits an Index; its range is the table's.
Index count_value(const ::py::handle& v, const RunOptionSpec& spec) {
    if (is_bool(v) || !PyIndex_Check(v.ptr())) detail::refuse_run_option(spec, repr_of(v));
    ::py::object i = ::py::reinterpret_steal<::py::object>(PyNumber_Index(v.ptr()));
    if (!i) throw ::py::error_already_set();
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
    if (overflow != 0) detail::refuse_run_option(spec, repr_of(v));
    return static_cast<Index>(x);
}

std::uint64_t seed_value(const ::py::handle& v, const RunOptionSpec& spec) {
    if (is_bool(v) || !PyIndex_Check(v.ptr())) detail::refuse_run_option(spec, repr_of(v));
    ::py::object i = ::py::reinterpret_steal<::py::object>(PyNumber_Index(v.ptr()));
    if (!i) throw ::py::error_already_set();
    const unsigned long long x = PyLong_AsUnsignedLongLong(i.ptr());
    if (x == static_cast<unsigned long long>(-1) && PyErr_Occurred()) {
        PyErr_Clear();
        detail::refuse_run_option(spec, repr_of(v));
    }
    return x;
}

/// A real option or parameter value: float or int (Python or numpy), not bool or str.
double real_value(const ::py::handle& v, const std::string& what) {
    if (!is_bool(v) && (PyFloat_Check(v.ptr()) || PyLong_Check(v.ptr()) ||
                        ::py::isinstance(v, numpy().attr("floating")) || ::py::isinstance(v, numpy().attr("integer")))) {
        const double x = PyFloat_AsDouble(v.ptr());
        if (x == -1.0 && PyErr_Occurred()) {
            PyErr_Clear();
            throw std::invalid_argument(what + " must be a real number, got " + repr_of(v) + " (out of range)");
        }
        return x;
    }
    throw std::invalid_argument(what + " must be a real number, got " + repr_of(v) + " of type " + type_name(v));
}

std::string get_string(const ::py::dict& d, const char* key, const std::string& fallback) {
    ::py::object v = option(d, key);
    if (!v) return fallback;
    if (!::py::isinstance<::py::str>(v))
        throw std::invalid_argument(std::string(key) + " must be a string, got " + repr_of(v));
    return v.cast<std::string>();
}

/// The table's options given in `opts` (None: the default), converted and checked.
void table_options_from_dict(const ::py::dict& opts, RunOptions& ro) {
    for (const auto& e : detail::run_option_table()) {
        ::py::object v = option(opts, e.spec.name.c_str());
        if (!v) continue;
        const auto& spec = e.spec;
        std::visit(
            [&](auto member) {
                using V = std::decay_t<decltype(ro.*member)>;
                if constexpr (std::is_same_v<V, Index>) {
                    ro.*member = count_value(v, spec);
                } else if constexpr (std::is_same_v<V, double>) {
                    if (is_bool(v) || !(PyFloat_Check(v.ptr()) || PyLong_Check(v.ptr()) ||
                                        ::py::isinstance(v, numpy().attr("floating")) ||
                                        ::py::isinstance(v, numpy().attr("integer"))))
                        detail::refuse_run_option(spec, repr_of(v) + " of type " + type_name(v));
                    const double x = PyFloat_AsDouble(v.ptr());
                    if (x == -1.0 && PyErr_Occurred()) {
                        PyErr_Clear();
                        detail::refuse_run_option(spec, repr_of(v));
                    }
                    ro.*member = x;
                } else if constexpr (std::is_same_v<V, bool>) {
                    if (!is_bool(v)) detail::refuse_run_option(spec, repr_of(v));
                    ro.*member = v.template cast<bool>();
                } else if constexpr (std::is_same_v<V, std::string>) {
                    if (!::py::isinstance<::py::str>(v)) detail::refuse_run_option(spec, repr_of(v));
                    ro.*member = v.template cast<std::string>();
                } else {
                    ro.*member = seed_value(v, spec);
                }
            },
            e.member);
    }
    detail::check_run_option_values(ro);
}

/// A constraint handler given as its name, or as a dict {"name": name, param: value, ...}; the
/// handler and its parameters are checked by the core (checked_constraint_handling).
ConstraintHandling constraint_handling_from(const ::py::handle& v) {
    if (::py::isinstance<::py::str>(v)) return checked_constraint_handling(ConstraintHandling(v.cast<std::string>()));
    if (!::py::isinstance<::py::dict>(v))
        throw std::invalid_argument("constraint_handling must be a handler name or a dict {'name': name, parameter: "
                                    "value, ...}, got " + repr_of(v));
    const auto d = ::py::reinterpret_borrow<::py::dict>(v);
    if (!d.contains("name") || !::py::isinstance<::py::str>(d["name"]))
        throw std::invalid_argument("constraint_handling dict must have a string 'name', got " + repr_of(v));
    ConstraintHandling h(d["name"].cast<std::string>());
    for (auto item : d) {
        if (!::py::isinstance<::py::str>(item.first))
            throw std::invalid_argument("constraint handler parameter names must be strings, got " + repr_of(item.first));
        const auto key = item.first.cast<std::string>();
        if (key == "name") continue;
        h.set(key, real_value(item.second, "parameter '" + key + "' of constraint handler '" + h.name() + "'"));
    }
    return checked_constraint_handling(h);
}


void check_run_keys(const ::py::dict& opts) {
    for (auto item : opts) {
        if (!::py::isinstance<::py::str>(item.first))
            throw std::invalid_argument("run option names must be strings, got " + repr_of(item.first));
        const auto key = item.first.cast<std::string>();
        const auto& table = detail::run_option_table();
        if (std::any_of(table.begin(), table.end(), [&](const auto& e) { return e.spec.name == key; }) ||
            std::find(std::begin(kOtherRunKeys), std::end(kOtherRunKeys), key) != std::end(kOtherRunKeys))
            continue;
        std::string known;
        for (const auto& e : table) known += (known.empty() ? "" : ", ") + e.spec.name;
        for (const char* k : kOtherRunKeys) known += ", " + std::string(k);
        throw std::invalid_argument("unknown run option '" + key + "'; known options: " + known);
    }
}

RunOptions run_options_from_dict(Optimizer& opt, Index dim, const ::py::dict& opts) {
    check_run_keys(opts);
    RunOptions ro;  // its defaults are the fallbacks of every key not given
    table_options_from_dict(opts, ro);
    if (::py::object ch = option(opts, "constraint_handling")) ro.constraint_handling = constraint_handling_from(ch);
    if (::py::object init_obj = option(opts, "init")) {
        Array init = ::py::cast<Array>(init_obj);
        if (init.ndim() != 2 || init.shape(1) != dim)
            throw std::invalid_argument("init must have shape (k, " + std::to_string(dim) + ")");
        ro.init = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
                      init.data(), init.shape(0), init.shape(1))
                      .transpose();
    }
    if (::py::object params = option(opts, "params")) {
        if (!::py::isinstance<::py::dict>(params))
            throw std::invalid_argument("params must be a dict of parameter values, got " + repr_of(params));
        for (auto item : params.cast<::py::dict>()) {
            if (!::py::isinstance<::py::str>(item.first))
                throw std::invalid_argument("parameter names must be strings, got " + repr_of(item.first));
            const auto key = item.first.cast<std::string>();
            if (::py::isinstance<::py::str>(item.second))
                opt.set_param_choice(key, item.second.cast<std::string>());
            else if (is_bool(item.second))
                opt.set_param(key, item.second.cast<bool>() ? 1.0 : 0.0);
            else
                opt.set_param(key, real_value(item.second, "parameter '" + key + "' of " + opt.name()));
        }
    }
    return ro;
}

namespace {

::py::dict run(const std::string& method, std::shared_ptr<Problem> problem, const ::py::dict& opts) {
    if (!problem) throw std::invalid_argument("problem is None");
    auto opt = make_optimizer(method);
    RunOptions ro = run_options_from_dict(*opt, problem->dim(), opts);

    ::py::object callback = opts.contains("callback") ? ::py::object(opts["callback"]) : ::py::none();
    if (!callback.is_none()) {
        ro.callback = [callback](const IterationState& s) {
            ::py::gil_scoped_acquire gil;
            try {
                ::py::object r = callback(s.nit, s.nfev, s.best_f, to_array(s.best_x));
                return r.is_none() ? false : r.cast<bool>();
            } catch (::py::error_already_set& e) {
                if (e.matches(PyExc_StopIteration)) return true;
                throw;
            }
        };
    }
    // A pending Ctrl-C stops the run at the end of the iteration (checked at most every 50 ms).
    auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    ro.poll = [last] {
        const auto now = std::chrono::steady_clock::now();
        if (now - *last < std::chrono::milliseconds(50)) return;
        *last = now;
        ::py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) throw ::py::error_already_set();
    };

    Result r;
    {
        ::py::gil_scoped_release release;
        opt->run_into(*problem, ro, r);
    }
    // The callables in ro are destroyed here, with the GIL held.
    ro.callback = nullptr;
    return result_to_dict(r);
}

::py::object run_option_default(const RunOptionSpec& s) {
    switch (s.kind) {
        case RunOptionKind::count: return ::py::int_(static_cast<long long>(s.default_value));
        case RunOptionKind::flag: return ::py::bool_(s.default_value != 0.0);
        case RunOptionKind::text: return ::py::str(s.default_text);
        case RunOptionKind::seed: return ::py::int_(static_cast<unsigned long long>(s.default_value));
        case RunOptionKind::real: break;
    }
    return ::py::float_(s.default_value);
}

::py::dict run_defaults() {
    ::py::dict d;
    for (const auto& s : run_option_specs()) d[::py::str(s.name)] = run_option_default(s);
    d["constraint_handling"] = RunOptions{}.constraint_handling.name();
    return d;
}

::py::dict param_spec_dict(const ParamSpec& s) {
    ::py::dict p;
    p["name"] = s.name;
    p["doc"] = s.doc;
    if (s.choices.empty()) {
        p["default"] = s.default_value;
    } else {
        p["default"] = s.choices[static_cast<std::size_t>(s.default_value)];
        p["choices"] = s.choices;
    }
    p["min"] = s.min_value;
    p["max"] = s.max_value;
    p["integer"] = s.integer;
    return p;
}

::py::list constraint_handlers_list() {
    ::py::list out;
    for (const auto& h : constraint_handlers()) {
        ::py::dict d;
        d["name"] = h.name;
        d["doc"] = h.doc;
        ::py::list params;
        for (const auto& s : h.params) {
            ::py::dict p = param_spec_dict(s);
            p["min_open"] = s.min_open;
            p["range"] = detail::range_text(s);
            params.append(p);
        }
        d["params"] = params;
        out.append(d);
    }
    return out;
}

::py::list run_options() {
    ::py::list out;
    for (const auto& s : run_option_specs()) {
        ::py::dict d;
        d["name"] = s.name;
        d["kind"] = run_option_kind_name(s.kind);
        d["default"] = run_option_default(s);
        d["min"] = s.min_value;
        d["max"] = s.max_value;
        d["min_open"] = s.min_open;
        d["max_open"] = s.max_open;
        d["unset"] = s.unset;
        d["range"] = detail::run_option_range_text(s);
        d["doc"] = s.doc;
        out.append(d);
    }
    return out;
}

/// The values a run of the handler uses for each of its parameters, after the core's checks.
::py::dict constraint_handling_values(const ::py::object& handling) {
    ::py::dict d;
    for (const auto& p : constraint_handler_values(constraint_handling_from(handling))) d[p.first.c_str()] = p.second;
    return d;
}

/// The table's options in `opts` converted and checked, as a run would (other keys are not read).
void check_run_options_dict(const ::py::dict& opts) {
    RunOptions ro;
    table_options_from_dict(opts, ro);
}

::py::list methods() {
    ::py::list out;
    for (const auto& a : all_algorithms()) {
        ::py::dict d;
        d["name"] = a.name;
        d["summary"] = a.summary;
        d["randomized"] = a.randomized;
        d["tags"] = a.tags;
        d["paper_column"] = a.paper_column;
        ::py::list params;
        for (const auto& s : a.params) params.append(param_spec_dict(s));
        d["params"] = params;
        out.append(d);
    }
    return out;
}

}  // namespace

void bind_core(::py::module_& m) {
    ::py::class_<Problem, std::shared_ptr<Problem>>(m, "Problem",
                                                    "A box-bounded problem implemented in C++ (or a wrapped callable).")
        .def_property_readonly("dim", &Problem::dim)
        .def_property_readonly("lower", [](const Problem& p) { return to_array(p.lower()); })
        .def_property_readonly("upper", [](const Problem& p) { return to_array(p.upper()); })
        .def_property_readonly("name", &Problem::name)
        .def_property_readonly("optimum", &Problem::optimum, "known optimal value (F*), or None")
        .def_property_readonly(
            "optimum_x",
            [](const Problem& p) -> ::py::object {
                auto x = p.optimum_x();
                if (!x) return ::py::none();
                return to_array(*x);
            },
            "a known optimal point, or None")
        .def_property_readonly("n_ineq", &Problem::n_ineq, "number of inequality constraints g(x) <= 0")
        .def_property_readonly("integer_variables", &Problem::integer_variables)
        .def(
            "evaluate_batch",
            [](const Problem& p, const Array& X) {
                if (X.ndim() != 2 || X.shape(1) != p.dim())
                    throw std::invalid_argument("X must have shape (n, " + std::to_string(p.dim()) + ")");
                const Eigen::Map<const Mat> cols(X.data(), p.dim(), X.shape(0));
                Vec f(X.shape(0));
                if (p.thread_safe()) {
                    ::py::gil_scoped_release release;
                    p.evaluate_batch(cols, f);
                } else {
                    p.evaluate_batch(cols, f);
                }
                return to_array(f);
            },
            ::py::arg("X"), "objective of every row of an (n, dim) array")
        .def(
            "__call__",
            [](const Problem& p, const Array& x) -> ::py::object {
                if (x.ndim() == 2) {
                    if (x.shape(1) != p.dim())
                        throw std::invalid_argument("X must have shape (n, " + std::to_string(p.dim()) + ")");
                    const Eigen::Map<const Mat> cols(x.data(), p.dim(), x.shape(0));
                    Vec f(x.shape(0));
                    p.evaluate_batch(cols, f);
                    return to_array(f);
                }
                return ::py::float_(p.evaluate(to_vec(x, p.dim(), "x")));
            },
            ::py::arg("x"), "f(x) for a (dim,) vector, or the (n,) values of an (n, dim) array")
        .def(
            "constraints",
            [](const Problem& p, const Array& x) {
                Vec g(p.n_ineq());
                p.constraints(to_vec(x, p.dim(), "x"), g);
                return to_array(g);
            },
            ::py::arg("x"), "values of the inequality constraints g(x) (feasible when all <= 0)")
        .def("__repr__", [](const Problem& p) { return "<miso_cpp Problem " + p.name() + " dim=" + std::to_string(p.dim()) + ">"; });

    m.def(
        "objective_value", [](const ::py::object& r) { return objective_value(r); }, ::py::arg("value"),
        "one objective value as a float, by the rule every Python objective obeys (a real number; None, bool, "
        "str, complex and objects are refused with a ValueError naming the type)");
    m.def(
        "objective_values",
        [](const ::py::object& r, Index n, const std::string& source) {
            if (n < 0) throw std::invalid_argument("n must be >= 0, got " + std::to_string(n));
            Vec f(n);
            objective_values(r, f, source);
            return to_array(f);
        },
        ::py::arg("values"), ::py::arg("n"), ::py::arg("source") = "the objective returned",
        "n objective values as a float array of shape (n,), by the rule every batch objective obeys "
        "(an array-like of a real dtype, shape (n,), (n, 1) or (1, n))");
    m.def(
        "callable_problem",
        [](::py::object fun, const Array& lower, const Array& upper, const std::string& mode, const std::string& name,
           ::py::object constraints, Index n_ineq, const std::string& constraints_mode) {
            if (lower.ndim() != 1 || upper.ndim() != 1)
                throw std::invalid_argument("lower and upper must be 1-D arrays");
            Vec lo = Eigen::Map<const Vec>(lower.data(), lower.shape(0));
            Vec hi = Eigen::Map<const Vec>(upper.data(), upper.shape(0));
            PyProblem::Mode md = mode == "point"        ? PyProblem::Mode::point
                                 : mode == "vectorized" ? PyProblem::Mode::vectorized
                                 : mode == "batch"      ? PyProblem::Mode::batch
                                                        : throw std::invalid_argument("unknown mode " + mode);
            if (constraints_mode != "point" && constraints_mode != "batch")
                throw std::invalid_argument("unknown constraints mode " + constraints_mode);
            if (constraints.is_none()) constraints = ::py::object();
            return std::shared_ptr<Problem>(std::make_shared<PyProblem>(std::move(fun), lo, hi, md, name,
                                                                        std::move(constraints), n_ineq,
                                                                        constraints_mode == "batch"));
        },
        ::py::arg("fun"), ::py::arg("lower"), ::py::arg("upper"), ::py::arg("mode") = "point",
        ::py::arg("name") = "function", ::py::arg("constraints") = ::py::none(), ::py::arg("n_ineq") = 0,
        ::py::arg("constraints_mode") = "point",
        "a Python objective as a Problem; constraints: g(x) -> (n_ineq,) (mode 'point') or g(X) -> (n, n_ineq) "
        "for (n, D) rows (mode 'batch'), feasible when every g <= 0");

    m.def(
        "classic_problem",
        [](const std::string& function, Index dim, ::py::object shift, double bound) {
            Vec s;
            if (!shift.is_none()) s = to_vec(::py::cast<Array>(shift), dim, "shift");
            return std::shared_ptr<Problem>(std::make_shared<ClassicProblem>(function, dim, s, bound));
        },
        ::py::arg("function"), ::py::arg("dim"), ::py::arg("shift") = ::py::none(), ::py::arg("bound") = 0.0,
        "a classic test function (sphere, rastrigin, ...) in C++, optionally shifted");
    m.def("classic_names", &ClassicProblem::names);

    m.def("run", &run, ::py::arg("method"), ::py::arg("problem"), ::py::arg("options"),
          "run a registered method on a problem; returns a dict (see miso_cpp.minimize)");
    m.def("methods", &methods,
          "the registered methods (the built-in ones, then those registered at run time) with their parameters, "
          "tags and paper column");
    m.def("run_defaults", &run_defaults, "the defaults of the run options (RunOptions{} in C++)");
    m.def("constraint_handlers", &constraint_handlers_list,
          "the registered constraint handlers (the built-in ones, then those registered at run time) with their "
          "parameters: name, doc, default, min, max, min_open, integer, range");
    m.def("constraint_handling_values", &constraint_handling_values, ::py::arg("handling"),
          "the values a run of a handler (a name or a dict {'name': name, parameter: value}) uses for each of its "
          "parameters, in table order; ValueError naming an unknown handler or parameter or a value out of range");
    m.def("run_options", &run_options,
          "the run options (detail::run_option_table): name, kind, default, min, max, min_open, max_open, unset, "
          "range, doc");
    m.def("check_run_options", &check_run_options_dict, ::py::arg("options"),
          "checks the run options in a dict as a run does (ValueError naming the first bad one)");
    m.def(
        "check_bounds",
        [](const Array& lower, const Array& upper) {
            if (lower.ndim() != 1 || upper.ndim() != 1)
                throw std::invalid_argument("lower and upper must be 1-D arrays");
            detail::check_bounds(Eigen::Map<const Vec>(lower.data(), lower.shape(0)),
                                 Eigen::Map<const Vec>(upper.data(), upper.shape(0)), python_repr);
        },
        ::py::arg("lower"), ::py::arg("upper"),
        "the library's bounds check (ValueError naming the first bad bound), with Python's number format");
}

}  // namespace miso::py
