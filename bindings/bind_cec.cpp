// CEC2017 / CEC2022 problems. The factories return CecProblem, a Python subclass of the
// generic Problem (bound in bind_core.cpp), so that minimize() runs them entirely in C++.
#include "bindings.hpp"

#include "miso/problems/cec2017.hpp"
#include "miso/problems/cec2022.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace miso::py {

namespace pyb = pybind11;

namespace {

using Array = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>;

// (N, D) C-ordered rows are, in memory, the D x N column-major population C++ expects.
pyb::array_t<double> eval_rows(const CecProblem& p, const Array& X) {
    if (X.ndim() != 2)
        throw std::invalid_argument(p.name() + ": expected an (N, " + std::to_string(p.dim()) + ") array, got " +
                                    std::to_string(X.ndim()) + " dimensions");
    const Index n = X.shape(0), d = X.shape(1);
    if (d != p.dim())
        throw std::invalid_argument(p.name() + ": points have " + std::to_string(d) + " coordinates, expected " +
                                    std::to_string(p.dim()));
    pyb::array_t<double> out(n);
    Eigen::Map<const Mat> pop(X.data(), d, n);
    Eigen::Map<Vec> f(out.mutable_data(), n);
    {
        pyb::gil_scoped_release release;
        p.evaluate_batch(pop, f);
    }
    return out;
}

pyb::object call(const CecProblem& p, const Array& x) {
    if (x.ndim() == 1) {
        if (x.shape(0) != p.dim())
            throw std::invalid_argument(p.name() + ": x has " + std::to_string(x.shape(0)) + " entries, expected " +
                                        std::to_string(p.dim()));
        return pyb::float_(p.evaluate(Eigen::Map<const Vec>(x.data(), p.dim())));
    }
    if (x.ndim() == 2) return eval_rows(p, x);
    throw std::invalid_argument(p.name() + ": expected a (" + std::to_string(p.dim()) + ",) vector or an (N, " +
                                std::to_string(p.dim()) + ") array, got " + std::to_string(x.ndim()) +
                                " dimensions");
}

}  // namespace

void bind_cec(pyb::module_& m) {
    pyb::class_<CecProblem, Problem, std::shared_ptr<CecProblem>>(
        m, "CecProblem",
        "A CEC2017 / CEC2022 benchmark function on [-100, 100]^D, exact to the organisers' code.\n"
        "Call it with a (D,) vector (-> float) or an (N, D) array (-> (N,) array). NaN in x gives NaN.")
        // dim, lower, upper, name, optimum (F*, the bias) and optimum_x (o, except CEC2017 F9:
        // o + M^-1 1) come from Problem.
        .def_property_readonly("shift", [](const CecProblem& p) { return Vec(p.shift()); },
                               "The shift vector o (of the first component for compositions).")
        .def_property_readonly("func", &CecProblem::func)
        .def("__call__", &call, pyb::arg("x"))
        .def("evaluate_batch", &eval_rows, pyb::arg("X"), "Values of the rows of an (N, D) array.")
        .def("evaluate_plain", [](const CecProblem& p, const Array& X) {
                if (X.ndim() != 2 || X.shape(1) != p.dim())
                    throw std::invalid_argument(p.name() + ": expected an (N, " + std::to_string(p.dim()) + ") array");
                pyb::array_t<double> out(X.shape(0));
                Eigen::Map<const Mat> pop(X.data(), p.dim(), X.shape(0));
                Eigen::Map<Vec> f(out.mutable_data(), X.shape(0));
                pyb::gil_scoped_release release;
                p.evaluate_plain(pop, f);
                return out;
            }, pyb::arg("X"), "Same values point by point with the plain rotation loop (benchmark baseline).")
        .def("__repr__", [](const CecProblem& p) { return "<miso_cpp CecProblem " + p.name() + ">"; });

    m.def(
        "cec2017",
        [](int func, int dim, const std::string& data_dir) -> std::shared_ptr<CecProblem> {
            return std::make_shared<Cec2017>(func, dim, data_dir);
        },
        pyb::arg("func"), pyb::arg("dim"), pyb::arg("data_dir") = "",
        "CEC2017 function func (1..30) at dimension dim; ValueError for undefined cases.");
    m.def(
        "cec2022",
        [](int func, int dim, const std::string& data_dir) -> std::shared_ptr<CecProblem> {
            return std::make_shared<Cec2022>(func, dim, data_dir);
        },
        pyb::arg("func"), pyb::arg("dim"), pyb::arg("data_dir") = "",
        "CEC2022 function func (1..12) at dimension dim; ValueError for undefined cases.");
    m.def("cec2017_available", &Cec2017::available, "(func, dim) pairs with official CEC2017 data.");
    m.def("cec_kernel", [] { return std::string(cec_kernel_name(cec_kernel())); },
          "The kernel CEC problems evaluate with: plain, generic, avx2 or avx512.");
    m.def("set_cec_kernel",
          [](const std::string& name) { set_cec_kernel(detail::cec::cec_kernel_parse(name, "kernel")); },
          pyb::arg("kernel"), "Chooses the CEC kernel (process-wide); ValueError if unknown or not on this CPU.");
    m.def("cec_kernels_available", [] {
            std::vector<std::string> out;
            for (CecKernel k : cec_kernels_available()) out.emplace_back(cec_kernel_name(k));
            return out;
        }, "The CEC kernels this CPU can run (plain and generic always).");
    m.def("cec_kernel_builds", [] {
            std::map<std::string, std::map<std::string, std::string>> out;
            for (const auto& [k, b] : cec_kernel_builds()) {
                const std::string unit = b.unit;
                out[cec_kernel_name(k)] = {{"isa", b.isa}, {"unit", unit.substr(unit.find_last_of("/\\") + 1)}};
            }
            return out;
        }, "For each vectorised kernel compiled into the module: the instruction set its code was compiled\n"
           "for ('isa') and the source file that compiled it ('unit').");
    m.def("cec2022_available", &Cec2022::available, "(func, dim) pairs with official CEC2022 data.");
}

}  // namespace miso::py
