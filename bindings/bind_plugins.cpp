// Python optimizers as registered methods: type conversion between miso::ExternalSearch
// (core/external.hpp) and the search objects python/miso_cpp/plugins.py makes. The checks of
// what a plugin returns and the plugin bookkeeping live in plugins.py.
#include "bindings.hpp"

#include <miso/miso.hpp>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <memory>
#include <set>
#include <string>
#include <vector>

namespace py = pybind11;

namespace miso::py {
namespace {

using Array = ::py::array_t<double, ::py::array::c_style | ::py::array::forcecast>;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A Python object whose last reference may be dropped on any thread: the GIL is taken for it.
using PyRef = std::shared_ptr<::py::object>;

PyRef hold(::py::object o) {
    return PyRef(new ::py::object(std::move(o)), [](::py::object* p) {
        ::py::gil_scoped_acquire gil;
        delete p;
    });
}

Array to_array(const Vec& v) {
    Array a(v.size());
    std::copy(v.data(), v.data() + v.size(), a.mutable_data());
    return a;
}

/// The search object plugins.py made for one run: ask() -> (k, D) float array, tell(f, v), done().
class PySearch final : public ExternalSearch {
public:
    explicit PySearch(PyRef obj) : m_obj(std::move(obj)) {}

    Mat ask() override {
        ::py::gil_scoped_acquire gil;
        Array a = ::py::cast<Array>(m_obj->attr("ask")());
        if (a.ndim() != 2) throw std::invalid_argument("ask() must give a 2-D array (one row per point)");
        return Eigen::Map<const RowMat>(a.data(), a.shape(0), a.shape(1)).transpose();
    }
    void tell(const Mat&, const Vec& f, const Vec& v) override {
        ::py::gil_scoped_acquire gil;
        m_obj->attr("tell")(to_array(f), to_array(v));
    }
    bool done() override {
        ::py::gil_scoped_acquire gil;
        return m_obj->attr("done")().cast<bool>();
    }

private:
    PyRef m_obj;
};

/// The names registered from Python; they are unregistered when the interpreter exits, while the
/// Python objects they hold can still be released.
std::set<std::string>& python_registered() {
    static auto* names = new std::set<std::string>();
    return *names;
}

ParamSpec spec_from_dict(const ::py::dict& d) {
    ParamSpec s;
    s.name = d["name"].cast<std::string>();
    s.doc = d["doc"].cast<std::string>();
    s.default_value = d["default"].cast<double>();
    s.min_value = d["min"].cast<double>();
    s.max_value = d["max"].cast<double>();
    s.integer = d["integer"].cast<bool>();
    s.choices = d["choices"].cast<std::vector<std::string>>();
    return s;
}

void register_external(const std::string& name, const std::string& summary, const ::py::list& params,
                       const ::py::object& start, const std::vector<std::string>& tags) {
    std::vector<ParamSpec> specs;
    for (auto p : params) specs.push_back(spec_from_dict(p.cast<::py::dict>()));
    PyRef starter = hold(start);
    ExternalSearchFactory factory = [starter](const ExternalStart& s) -> std::unique_ptr<ExternalSearch> {
        ::py::gil_scoped_acquire gil;
        ::py::dict values;
        for (std::size_t i = 0; i < s.specs.size(); ++i) {
            const ParamSpec& p = s.specs[i];
            if (p.choices.empty())
                values[p.name.c_str()] = s.values[i];
            else
                values[p.name.c_str()] = p.choices[static_cast<std::size_t>(s.values[i])];
        }
        ::py::object budget = s.budget > 0 ? ::py::object(::py::int_(s.budget)) : ::py::none();
        ::py::object search = (*starter)(to_array(s.lower), to_array(s.upper), ::py::int_(s.seed), budget, values);
        return std::make_unique<PySearch>(hold(std::move(search)));
    };
    AlgorithmInfo info;
    info.name = name;
    info.summary = summary;
    info.params = specs;
    info.randomized = true;
    info.tags = tags;
    info.make = [name, summary, specs, factory] {
        return std::unique_ptr<Optimizer>(std::make_unique<ExternalAlgorithm>(name, summary, specs, factory));
    };
    info.make();  // the specs' defaults are checked now, not at the first run
    register_algorithm(std::move(info));
    python_registered().insert(name);
}

bool unregister_external(const std::string& name) {
    for (const auto& n : python_registered())
        if (detail::lower_case(n) == detail::lower_case(name)) {
            python_registered().erase(n);
            return unregister_algorithm(name);
        }
    return false;
}

}  // namespace

void bind_plugins(::py::module_& m) {
    m.def("register_external", &register_external, ::py::arg("name"), ::py::arg("summary"), ::py::arg("params"),
          ::py::arg("start"), ::py::arg("tags"),
          "register a Python ask/tell optimizer as a method (use miso_cpp.register_method)");
    m.def("unregister_external", &unregister_external, ::py::arg("name"),
          "remove a method registered from Python; False when there is none of that name");
    ::py::module_::import("atexit").attr("register")(::py::cpp_function([] {
        for (const auto& n : python_registered()) unregister_algorithm(n);
        python_registered().clear();
    }));
}

}  // namespace miso::py
