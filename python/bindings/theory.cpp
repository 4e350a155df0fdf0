// The closed-form theory of src/theory as element-wise kernels over 1-D float64 arrays of one
// length (hardshock/theory.py broadcasts, checks the ranges of `hardshock theory` and reshapes).
// Each kernel returns {name: array}, the names of the `hardshock theory TOPIC` JSON. Units as in
// src/theory: lengths lambda1, speeds u_rms1, times tau1, temperatures u_rms1^2 (T1 = 1/2).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstdint>
#include <stdexcept>

#include "bindings.hpp"
#include "theory/activation.hpp"
#include "theory/eos.hpp"
#include "theory/haff.hpp"
#include "theory/shock.hpp"
#include "theory/units.hpp"

namespace py = pybind11;

namespace hardshock::python {
namespace {

namespace th = theory;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// out[k][i] = f(in[0][i], ..., in[In-1][i])[k], with the GIL released.
template <std::size_t In, std::size_t Out, class F>
py::dict elementwise(const std::array<Array, In>& in, const std::array<const char*, Out>& names,
                     F&& f) {
  const py::ssize_t n = in[0].size();
  std::array<const double*, In> src{};
  for (std::size_t a = 0; a < In; ++a) {
    if (in[a].ndim() != 1 || in[a].size() != n)
      throw std::invalid_argument("theory kernels take 1-D arrays of one length");
    src[a] = in[a].data();
  }
  std::array<Array, Out> out;
  std::array<double*, Out> dst{};
  for (std::size_t k = 0; k < Out; ++k) {
    out[k] = Array(n);
    dst[k] = out[k].mutable_data();
  }
  {
    py::gil_scoped_release release;
    std::array<double, In> args{};
    for (py::ssize_t i = 0; i < n; ++i) {
      for (std::size_t a = 0; a < In; ++a) args[a] = src[a][i];
      const std::array<double, Out> r = f(args);
      for (std::size_t k = 0; k < Out; ++k) dst[k][i] = r[k];
    }
  }
  py::dict d;
  for (std::size_t k = 0; k < Out; ++k) d[names[k]] = out[k];
  return d;
}

constexpr std::array<const char*, 7> kStateNames = {
    "piston_speed",      "shock_speed",    "volume_ratio", "density_ratio",
    "temperature_ratio", "pressure_ratio", "eta2"};

std::array<double, 7> state_values(const th::ShockState& s) {
  return {s.piston_speed,      s.shock_speed,    s.volume_ratio, s.density_ratio,
          s.temperature_ratio, s.pressure_ratio, s.eta2};
}

constexpr std::array<const char*, 4> kActivationNames = {"urms_over_ustar", "y",
                                                         "collision_fraction", "energy_fraction"};

std::array<double, 4> activation_values(const th::ActivatedFractions& f) {
  return {f.urms_over_ustar, f.y, f.collision_fraction, f.energy_fraction};
}

}  // namespace

void bind_theory(py::module_& m) {
  py::module_ t = m.def_submodule("theory", "Element-wise theory kernels (see hardshock.theory).");
  t.attr("T1") = th::kT1;
  t.attr("relaxed_energy_fraction") = th::kRelaxedEnergyFraction;
  t.attr("dense_eos_eta_max") = th::kDenseEosEtaMax;
  t.def("units", [](Array n, Array eta, Array aspect) {
    return elementwise<3, 7>(
        {n, eta, aspect}, {"diameter", "radius", "lambda1", "tau1", "n1", "lx", "ly"},
        [](const std::array<double, 3>& a) {
          const th::ReducedUnits u =
              th::units_from_aspect(static_cast<std::int64_t>(a[0]), a[1], a[2]);
          return std::array<double, 7>{u.diameter, u.radius, u.lambda1, u.tau1, u.n1, u.lx, u.ly};
        });
  });
  t.def("eos", [](Array eta, Array temperature) {
    return elementwise<2, 7>({eta, temperature},
                             {"helfand_z", "henderson_z", "dense_z", "dense_contact_value", "b2",
                              "helfand_s0", "sound_speed"},
                             [](const std::array<double, 2>& a) {
                               return std::array<double, 7>{
                                   th::helfand_z(a[0]),        th::henderson_z(a[0]),
                                   th::kolafa_rottner_z(a[0]), th::dense_contact_value(a[0]),
                                   th::enskog_b2(a[0]),        th::helfand_s0(a[0]),
                                   th::sound_speed(a[0], a[1])};
                             });
  });
  t.def("elastic_shock", [](Array up, Array eta1) {
    return elementwise<2, 7>({up, eta1}, kStateNames, [](const std::array<double, 2>& a) {
      return state_values(th::elastic_shock(a[0], a[1]));
    });
  });
  t.def("isothermal_shock", [](Array up, Array ustar, Array eta1) {
    return elementwise<3, 7>({up, ustar, eta1}, kStateNames, [](const std::array<double, 3>& a) {
      return state_values(th::isothermal_shock(a[0], a[1], a[2]));
    });
  });
  t.def("activation_paper", [](Array r) {
    return elementwise<1, 4>({r}, kActivationNames, [](const std::array<double, 1>& a) {
      return activation_values(th::activation_paper(a[0]));
    });
  });
  t.def("activation_exact", [](Array r, Array ustar, Array eta1) {
    return elementwise<3, 4>({r, ustar, eta1}, kActivationNames,
                             [](const std::array<double, 3>& a) {
                               return activation_values(th::activation_exact(a[0], a[1], a[2]));
                             });
  });
  t.def("haff", [](Array eps, Array time) {
    return elementwise<2, 3>(
        {eps, time}, {"a2", "temperature_ratio", "local_time"}, [](const std::array<double, 2>& a) {
          return std::array<double, 3>{th::haff_a2(a[0]), th::haff_temperature_ratio(a[0], a[1]),
                                       th::haff_local_time(a[0], a[1])};
        });
  });
  // Curves of the p-v plane (figures): pressure ratios p/p1 at volume ratios v = V/V1.
  t.def("elastic_hugoniot", [](Array v, Array eta1) {
    return elementwise<2, 1>({v, eta1}, {"pressure_ratio"}, [](const std::array<double, 2>& a) {
      return std::array<double, 1>{th::elastic_hugoniot(a[0], a[1])};
    });
  });
  t.def("rayleigh_pressure", [](Array v, Array up, Array eta1) {
    return elementwise<3, 1>({v, up, eta1}, {"pressure_ratio"}, [](const std::array<double, 3>& a) {
      return std::array<double, 1>{th::rayleigh_pressure(a[0], a[1], a[2])};
    });
  });
}

}  // namespace hardshock::python
