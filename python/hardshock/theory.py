"""Closed-form theory (src/theory), vectorized: every ``hardshock theory`` topic as a function.

Arguments are numbers or array-likes, broadcast against each other (numpy rules); every result
is a ``TheoryResult``, a dict (also readable as attributes) with the keys of the topic's
``hardshock theory`` JSON: the inputs, then the results, each a numpy array of the broadcast
shape (a numpy scalar when every input is a scalar). The values are those the CLI prints, bit
for bit (the same C++ functions; the JSON round-trips doubles). Inputs outside the CLI's ranges
raise ValueError naming the argument, the first offending value and the range.

Units: lengths lambda1 (initial mean free path), speeds u_rms1 (initial rms speed, both
components), times tau1 = lambda1/u_rms1, temperatures u_rms1^2 (T = u_rms^2/2, so T1 = 1/2);
ratios are over the initial state (rho1 = 1, p1 = rho1 T1 Z(eta1)). Pressures follow the
paper's Helfand EOS, Z = 1/(1 - eta)^2.
"""
from __future__ import annotations

from typing import Any, Optional

import numpy as np
import numpy.typing as npt

from ._native import core

ArrayLike = npt.ArrayLike
_k = core.theory

#: initial temperature T1 = u_rms1^2 / 2 (u_rms1^2)
T1: float = _k.T1
#: kinetic energy fraction of u*^2/2 left at the relaxed (isothermal) state (paper: 8%)
RELAXED_ENERGY_FRACTION: float = _k.relaxed_energy_fraction
#: upper end of the dense (Kolafa-Rottner) EOS: NaN above
DENSE_EOS_ETA_MAX: float = _k.dense_eos_eta_max

_INF = float("inf")
# (lo, hi, lo_open, hi_open), as `hardshock theory` checks them
_POSITIVE = (0.0, _INF, True, True)
_ETA = (0.0, 0.9, True, True)
_SPEED = (0.0, 1e6, True, False)
_EPS = (0.0, 1.0, True, False)
_TIME = (0.0, _INF, False, True)
_COUNT = (1.0, 1e12, False, False)


class TheoryResult(dict):
    """A dict of numpy arrays (or scalars) whose keys are also attributes: ``r.shock_speed``."""

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    def __dir__(self):
        return list(self.keys()) + list(super().__dir__())


def _fmt(x: float) -> str:
    return "inf" if x == _INF else f"{x:g}"


def _range_text(r) -> str:
    lo, hi, lo_open, hi_open = r
    return f"{'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open or hi == _INF else ']'}"


def _check(topic: str, name: str, a: np.ndarray, r) -> None:
    lo, hi, lo_open, hi_open = r
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(a) & ((a > lo) if lo_open else (a >= lo)) & ((a < hi) if hi_open else (a <= hi))
    if not np.all(ok):
        bad = a[~ok].flat[0]
        raise ValueError(f"hardshock.theory.{topic}: {name} = {bad!r} is out of range {_range_text(r)}")


def _inputs(topic: str, spec: list[tuple[str, Any, tuple]]) -> tuple[tuple, dict[str, np.ndarray]]:
    """Broadcasts the named inputs, checks their ranges; returns (shape, {name: flat array})."""
    try:
        arrays = np.broadcast_arrays(*[np.asarray(v, dtype=float) for _, v, _ in spec])
    except ValueError as e:
        raise ValueError(f"hardshock.theory.{topic}: inputs do not broadcast ({e})") from None
    shape = arrays[0].shape
    flat = {}
    for (name, _, r), a in zip(spec, arrays):
        _check(topic, name, a, r)
        flat[name] = np.ascontiguousarray(a, dtype=float).reshape(-1)
    return shape, flat


def _shape(a: np.ndarray, shape: tuple):
    a = np.asarray(a).reshape(shape)
    return a[()] if shape == () else a


def _result(shape: tuple, *parts: dict) -> TheoryResult:
    r = TheoryResult()
    for part in parts:
        for k, v in part.items():
            r[k] = _shape(v, shape) if isinstance(v, np.ndarray) else v
    return r


def units(n: ArrayLike = 30000, eta: ArrayLike = 0.012, aspect: ArrayLike = 172.9 / 17.2) -> TheoryResult:
    """Reduced units of the shock problem from N, eta1 and the box aspect ratio Lx/Ly.

    Returns n, eta1, aspect, diameter (lambda1), radius (lambda1), lambda1 (= 1), tau1 (= 1),
    n1 (initial number density, 1/lambda1^2), lx, ly (box, lambda1), temperature1 (T1 = 1/2).
    n: number of disks, an integer >= 1; eta in (0, 0.9); aspect > 0."""
    shape, a = _inputs("units", [("n", n, _COUNT), ("eta", eta, _ETA), ("aspect", aspect, _POSITIVE)])
    if np.any(a["n"] != np.floor(a["n"])):
        raise ValueError(f"hardshock.theory.units: n = {a['n'][a['n'] != np.floor(a['n'])][0]!r} "
                         "is not an integer")
    out = _k.units(a["n"], a["eta"], a["aspect"])
    return _result(shape, {"n": a["n"].astype(np.int64), "eta1": a["eta"], "aspect": a["aspect"]}, out,
                   {"temperature1": T1})


def eos(eta: ArrayLike = 0.012, temperature: ArrayLike = T1) -> TheoryResult:
    """Hard-disk equations of state at packing fraction eta and temperature T (u_rms1^2).

    Returns eta, temperature, helfand_z (Z = p/(nT) = 1/(1-eta)^2, the paper's), henderson_z,
    dense_z (Kolafa-Rottner, NaN above eta = 0.70), dense_contact_value (NaN there too), b2
    (Enskog factor g(contact)), helfand_s0 (long-wavelength structure factor (1-eta)^3/(1+eta)),
    sound_speed (adiabatic, Helfand gas, u_rms1). eta in (0, 0.9); temperature > 0."""
    shape, a = _inputs("eos", [("eta", eta, _ETA), ("temperature", temperature, _POSITIVE)])
    out = _k.eos(a["eta"], a["temperature"])
    return _result(shape, {"eta": a["eta"], "temperature": a["temperature"]}, out)


def shock(up: ArrayLike, ustar: Optional[ArrayLike] = None, eta1: ArrayLike = 0.012,
          model: str = "elastic") -> TheoryResult:
    """Post-shock state of a piston-driven shock at piston speed up (u_rms1), lab frame.

    model "elastic": the elastic hard-disk Hugoniot; "isothermal": the relaxed state of the
    activated model, T2 = 0.08 u*^2 (kinetic energy 8% of E_A = u*^2/2), with ustar the
    activation threshold u* (u_rms1, default 10; not taken by "elastic").
    Returns model, eta1, [ustar, relaxed_energy_fraction,] piston_speed (u_rms1), shock_speed
    D (u_rms1, lab frame), volume_ratio V2/V1, density_ratio rho2/rho1, temperature_ratio
    T2/T1, pressure_ratio p2/p1, eta2 (post-shock packing fraction).
    up, ustar in (0, 1e6]; eta1 in (0, 0.9)."""
    if model not in ("elastic", "isothermal"):
        raise ValueError(f"hardshock.theory.shock: model = {model!r} is not one of elastic, isothermal")
    if model == "elastic":
        if ustar is not None:
            raise ValueError("hardshock.theory.shock: ustar applies only to model='isothermal'")
        shape, a = _inputs("shock", [("up", up, _SPEED), ("eta1", eta1, _ETA)])
        out = _k.elastic_shock(a["up"], a["eta1"])
        return _result(shape, {"model": model, "eta1": a["eta1"]}, out)
    shape, a = _inputs("shock", [("up", up, _SPEED), ("ustar", 10.0 if ustar is None else ustar, _SPEED),
                                 ("eta1", eta1, _ETA)])
    out = _k.isothermal_shock(a["up"], a["ustar"], a["eta1"])
    return _result(shape, {"model": model, "eta1": a["eta1"], "ustar": a["ustar"],
                           "relaxed_energy_fraction": RELAXED_ENERGY_FRACTION}, out)


def activation(up_over_ustar: ArrayLike, exact: bool = False, ustar: Optional[ArrayLike] = None,
               eta1: Optional[ArrayLike] = None) -> TheoryResult:
    """Share of activated collisions behind a shock at u_p/u* = up_over_ustar.

    y = u*^2/(2 u_rms^2); collision_fraction = exp(-y) of the collisions have |g_n| >= u*, and
    they carry energy_fraction F(y) = exp(-y)(1 + y) of the normal impact energy. The paper's
    estimate (exact=False) takes u_rms = u_p behind the shock; exact=True takes u_rms from the
    elastic post-shock temperature at u_p = (u_p/u*) u*, with ustar (u_rms1, default 10) and eta1
    (default 0.012), which only exact=True takes.
    Returns up_over_ustar, assumption, [ustar, eta1,] urms_over_ustar, y, collision_fraction,
    energy_fraction. up_over_ustar > 0; ustar in (0, 1e6]; eta1 in (0, 0.9)."""
    if not exact:
        if ustar is not None or eta1 is not None:
            raise ValueError(f"hardshock.theory.activation: {'ustar' if ustar is not None else 'eta1'} "
                             "needs exact=True")
        shape, a = _inputs("activation", [("up_over_ustar", up_over_ustar, _POSITIVE)])
        out = _k.activation_paper(a["up_over_ustar"])
        return _result(shape, {"up_over_ustar": a["up_over_ustar"], "assumption": "u_rms = u_p"}, out)
    shape, a = _inputs("activation", [("up_over_ustar", up_over_ustar, _POSITIVE),
                                      ("ustar", 10.0 if ustar is None else ustar, _SPEED),
                                      ("eta1", 0.012 if eta1 is None else eta1, _ETA)])
    out = _k.activation_exact(a["up_over_ustar"], a["ustar"], a["eta1"])
    return _result(shape, {"up_over_ustar": a["up_over_ustar"],
                           "assumption": "elastic post-shock temperature", "ustar": a["ustar"],
                           "eta1": a["eta1"]}, out)


def haff(eps: ArrayLike, t: ArrayLike) -> TheoryResult:
    """Haff's law of a homogeneously cooling 2D gas with restitution eps (every collision).

    Returns eps, t (tau1 at the gas's own density), a2 (Sonine coefficient of the homogeneous
    cooling state), temperature_ratio T(t)/T1 = 1/(1 + k t)^2, local_time t' = ln(1 + k t)/k
    (local mean free times). eps in (0, 1]; t >= 0."""
    shape, a = _inputs("haff", [("eps", eps, _EPS), ("t", t, _TIME)])
    out = _k.haff(a["eps"], a["t"])
    return _result(shape, {"eps": a["eps"], "t": a["t"]}, out)


def elastic_hugoniot(v: ArrayLike, eta1: ArrayLike = 0.012) -> np.ndarray:
    """p2/p1 on the elastic hard-disk Hugoniot at volume ratio v = V2/V1 (+inf at and below the
    maximum compression). v > 0; eta1 in (0, 0.9). Not a CLI topic (the curve of fig_Hugoniot)."""
    shape, a = _inputs("elastic_hugoniot", [("v", v, _POSITIVE), ("eta1", eta1, _ETA)])
    return _shape(_k.elastic_hugoniot(a["v"], a["eta1"])["pressure_ratio"], shape)


def rayleigh_pressure(v: ArrayLike, up: ArrayLike, eta1: ArrayLike = 0.012) -> np.ndarray:
    """p2/p1 on the Rayleigh line of piston speed up (u_rms1) at volume ratio v = V2/V1:
    1 + up^2 / ((1 - v) T1 Z(eta1)). v in (0, 1); up in (0, 1e6]; eta1 in (0, 0.9)."""
    shape, a = _inputs("rayleigh_pressure", [("v", v, (0.0, 1.0, True, True)), ("up", up, _SPEED),
                                             ("eta1", eta1, _ETA)])
    return _shape(_k.rayleigh_pressure(a["v"], a["up"], a["eta1"])["pressure_ratio"], shape)


#: the `hardshock theory` topics
TOPICS = ("units", "eos", "shock", "activation", "haff")


def topic(name: str, *flags: str, **options: Any) -> TheoryResult:
    """``hardshock theory NAME --flag --option value`` as a call: ``topic("shock", up=2.0,
    model="isothermal")``, ``topic("activation", "exact", up_over_ustar=0.3)`` (option names with
    underscores for dashes)."""
    if name not in TOPICS:
        raise ValueError(f"hardshock.theory: unknown topic '{name}' (one of {', '.join(TOPICS)})")
    for f in flags:
        options[f.replace("-", "_")] = True
    return globals()[name](**options)
