// miso::AskTell for Python: type conversion only (points as (k, D) rows, constraint values as
// (k, n_ineq) rows). The waits release the GIL; the worker thread never touches Python.
#include "bindings.hpp"

#include <miso/miso.hpp>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace py = pybind11;

namespace miso::py {
namespace {

using Array = ::py::array_t<double, ::py::array::c_style | ::py::array::forcecast>;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Vec to_vec(const Array& a) {
    if (a.ndim() != 1) throw std::invalid_argument("expected a 1-D array, got " + std::to_string(a.ndim()) + " dimensions");
    return Eigen::Map<const Vec>(a.data(), a.shape(0));
}

/// (k, n) C-ordered rows -> n x k columns.
Mat columns_of(const Array& a, const char* what) {
    if (a.ndim() != 2) throw std::invalid_argument(std::string(what) + " must be a 2-D array");
    return Eigen::Map<const RowMat>(a.data(), a.shape(0), a.shape(1)).transpose();
}

Array rows_of(const Mat& X) {
    Array a({X.cols(), X.rows()});
    Eigen::Map<RowMat>(a.mutable_data(), X.cols(), X.rows()) = X.transpose();
    return a;
}

}  // namespace

void bind_ask_tell(::py::module_& m) {
    ::py::class_<AskTell>(m, "AskTell", "miso::AskTell: a registered method driven by ask/tell (see miso_cpp.Optimizer)")
        .def(::py::init([](const std::string& method, const Array& lower, const Array& upper, Index n_ineq,
                           const std::vector<Index>& integer_variables, double feasibility_tolerance,
                           const std::string& name, const ::py::dict& options) {
                 auto opt = make_optimizer(method);
                 AskTellProblem p;
                 p.lower = to_vec(lower);
                 p.upper = to_vec(upper);
                 p.n_ineq = n_ineq;
                 p.integer_variables = integer_variables;
                 p.feasibility_tolerance = feasibility_tolerance;
                 p.name = name;
                 RunOptions ro = run_options_from_dict(*opt, p.lower.size(), options);
                 ::py::gil_scoped_release release;
                 return std::make_unique<AskTell>(std::move(opt), std::move(p), std::move(ro));
             }),
             ::py::arg("method"), ::py::arg("lower"), ::py::arg("upper"), ::py::arg("n_ineq"),
             ::py::arg("integer_variables"), ::py::arg("feasibility_tolerance"), ::py::arg("name"),
             ::py::arg("options"))
        .def_property_readonly("done", &AskTell::done)
        .def_property_readonly("dim", &AskTell::dim)
        .def_property_readonly("n_ineq", &AskTell::n_ineq)
        .def_property_readonly("told", &AskTell::told, "evaluations told so far")
        .def("ask", [](const AskTell& at) { return rows_of(at.ask()); }, "the pending points as a (k, dim) array")
        .def(
            "tell",
            [](AskTell& at, const Array& X, const Array& f, const ::py::object& g) {
                const Mat cols = columns_of(X, "X");
                const Vec fv = to_vec(f);
                const Mat gcols = g.is_none() ? Mat() : columns_of(::py::cast<Array>(g), "g");
                ::py::gil_scoped_release release;
                at.tell(cols, fv, gcols);
            },
            ::py::arg("X"), ::py::arg("f"), ::py::arg("g") = ::py::none(),
            "values f (k,) and constraint values g (k, n_ineq) of the asked (k, dim) points")
        .def(
            "stop",
            [](AskTell& at) {
                ::py::gil_scoped_release release;
                at.stop();
            })
        .def(
            "best",
            [](const AskTell& at) -> ::py::object {
                AskTellBest b;
                if (!at.best(b)) return ::py::none();
                ::py::dict d;
                Array x(b.x.size());
                std::copy(b.x.data(), b.x.data() + b.x.size(), x.mutable_data());
                d["x"] = x;
                d["fun"] = b.f;
                d["violation"] = b.violation;
                d["feasible"] = b.feasible;
                d["nfev"] = b.nfev;
                return d;
            },
            "the best point told so far as a dict (x, fun, violation, feasible, nfev), or None before any tell")
        .def("result", [](const AskTell& at) { return result_to_dict(at.result()); });
}

}  // namespace miso::py
