#include "bindings.hpp"

#include <exception>
#include <new>
#include <stdexcept>

PYBIND11_MODULE(_core, m) {
    m.doc() = "miso_cpp C++ core: Snake Optimizer, MISO and competitors, CEC and engineering problems";
    m.attr("__version__") = MISO_VERSION_STRING;
    // pybind11's own mapping of the standard exceptions can be shadowed by a global translator that
    // another extension module registers (minionpy's maps every std::exception to RuntimeError). A local
    // translator is tried first for exceptions from this module, so std::invalid_argument stays a
    // ValueError whatever else the user imported.
    pybind11::register_local_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const std::invalid_argument& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const std::domain_error& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const std::length_error& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const std::out_of_range& e) {
            PyErr_SetString(PyExc_IndexError, e.what());
        } catch (const std::range_error& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const std::overflow_error& e) {
            PyErr_SetString(PyExc_OverflowError, e.what());
        } catch (const std::bad_alloc&) {
            PyErr_SetString(PyExc_MemoryError, "std::bad_alloc");
        }
    });
    miso::py::bind_core(m);
    miso::py::bind_cec(m);
    miso::py::bind_engineering(m);
    miso::py::bind_ask_tell(m);
    miso::py::bind_plugins(m);
}
