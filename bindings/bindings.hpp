// Declarations shared by the binding translation units. Each family binds itself in its own
// file; module.cpp only calls them.
#pragma once

#include <miso/core/optimizer.hpp>
#include <miso/core/result.hpp>

#include <pybind11/pybind11.h>

namespace miso::py {
void bind_ask_tell(pybind11::module_& m);     // bind_ask_tell.cpp: miso::AskTell
void bind_core(pybind11::module_& m);         // bind_core.cpp: run loop, registry, Problem, results
void bind_cec(pybind11::module_& m);          // bind_cec.cpp: CEC2017 / CEC2022 problems
void bind_engineering(pybind11::module_& m);  // bind_engineering.cpp: engineering design problems
void bind_plugins(pybind11::module_& m);      // bind_plugins.cpp: Python optimizers as registered methods

// Shared by bind_core.cpp (run) and bind_ask_tell.cpp (AskTell): the options dict built by
// python/miso_cpp/optimize.py, and the result dict it reads back.
RunOptions run_options_from_dict(Optimizer& opt, Index dim, const pybind11::dict& opts);
pybind11::dict result_to_dict(const Result& r);
}  // namespace miso::py
