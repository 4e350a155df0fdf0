// hardshock._core: the compiled half of the Python package (python/hardshock/). It binds the
// CLI's own `hardshock run` entry (so a run from Python writes what the CLI writes), the config
// schema, the closed-form theory (theory.cpp) and an engine handle (simulation.cpp). The
// friendly API (keyword overrides, xarray fields, docstrings) is the pure-Python package.
// Units everywhere: lengths lambda1, speeds u_rms1, times tau1, T = u_rms^2/2 (T1 = 1/2).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "cli/analyze_command.hpp"
#include "cli/batch_command.hpp"
#include "cli/run_command.hpp"
#include "io/config.hpp"

namespace py = pybind11;

namespace hardshock::python {
namespace {

const char* type_name(KeyType t) {
  switch (t) {
    case KeyType::Integer:
      return "integer";
    case KeyType::Real:
      return "real";
    case KeyType::String:
      return "string";
    case KeyType::Bool:
      return "bool";
    case KeyType::RealList:
      return "real list";
  }
  return "?";
}

py::list schema() {
  py::list keys;
  for (const KeySpec& k : config_schema()) {
    py::dict d;
    d["name"] = k.name;
    d["type"] = type_name(k.type);
    d["default"] = k.default_value;
    d["allowed"] = allowed_range(k);
    d["unit"] = k.unit;
    d["help"] = k.help;
    keys.append(d);
  }
  return keys;
}

}  // namespace

Config resolve(const std::string& path, const std::vector<std::string>& sets) {
  Config cfg = Config::load(path);
  for (const auto& s : sets) cfg.set(s);
  cfg.validate();
  return cfg;
}

}  // namespace hardshock::python

PYBIND11_MODULE(_core, m) {
  using namespace hardshock;
  m.doc() =
      "Compiled core of the hardshock package (use `import hardshock`). Units: lengths lambda1, "
      "speeds u_rms1, times tau1, temperature u_rms1^2 (T1 = 1/2).";
  m.attr("version") = HARDSHOCK_VERSION;
  // Bad input (the CLI's exit-2 class) is ValueError with the CLI's one line.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      PyErr_SetString(PyExc_ValueError, (std::string("hardshock: ") + e.what()).c_str());
    }
  });

  // A CLI command run in this process on the process's own stdout/stderr, without the GIL;
  // returns its exit code.
  using Command = int (*)(const std::vector<std::string>&, std::ostream&, std::ostream&);
  auto in_process = [](Command command) {
    return [command](const std::vector<std::string>& args) {
      int rc = 0;
      {
        py::gil_scoped_release release;
        rc = command(args, std::cout, std::cerr);
        std::cout.flush();
        std::cerr.flush();
      }
      return rc;
    };
  };
  m.def("run_command", in_process(run_command), py::arg("args"),
        "Runs `hardshock run ARGS...` in this process, exactly as the CLI (stdout/stderr are the "
        "process's own); returns its exit code. hardshock.run() calls it in a child process.");
  m.def("batch_command", in_process(batch_command), py::arg("args"),
        "Runs `hardshock batch ARGS...` in this process, exactly as the CLI; returns its exit "
        "code. hardshock.batch() calls it in a child process.");
  m.def(
      "analyze_command",
      [](const std::vector<std::string>& args) {
        std::ostringstream out, err;
        int rc = 0;
        {
          py::gil_scoped_release release;
          rc = analyze_command(args, out, err);
        }
        return py::make_tuple(rc, out.str(), err.str());
      },
      py::arg("args"),
      "Runs `hardshock analyze ARGS...` in this process; returns (exit code, stdout, stderr).");
  m.def("config_schema", &python::schema,
        "Every config key: dicts with name (dotted), type, default (TOML literal), allowed, unit, "
        "help.");
  m.def(
      "resolve_config",
      [](const std::string& path, const std::vector<std::string>& sets) {
        return python::resolve(path, sets).to_toml(false);
      },
      py::arg("path"), py::arg("sets"),
      "The resolved config as TOML: defaults, the file at path ('' for none), then the KEY=VALUE "
      "assignments, validated. Bad input raises ValueError with the CLI's message.");
  python::bind_theory(m);
  python::bind_simulation(m);
}
