"""hardshock: event-driven MD of 2D hard disks with activated inelastic collisions, from Python.

- ``hardshock.run(config=None, *, jobs=1, out=None, **overrides)`` runs a scenario exactly as
  ``hardshock run`` (same files, byte for byte) and returns a ``Run``; ``hardshock.load(DIR)``
  opens a finished run directory. ``Run.summary`` (dict), ``Run.fields`` (xarray.Dataset over
  frame, t, x), ``Run.snapshots`` (xarray per realization).
- ``hardshock.theory``: every ``hardshock theory`` topic, vectorized over numpy arrays.
- ``hardshock.Simulation(config)``: one realization's engine for custom experiments.
- ``hardshock.config_keys()``, ``hardshock.config_schema()``: every config key, unit and range.

Units: lengths lambda1 (initial mean free path), speeds u_rms1 (initial rms speed), times
tau1 = lambda1/u_rms1, temperatures T = u_rms^2/2 (T1 = 1/2); fields scaled by the initial state.
"""
from ._config import config_keys, schema as config_schema
from ._native import core as _core
from ._runs import Run, batch, load, run
from . import theory
from .simulation import Simulation

__version__: str = _core.version
__all__ = ["run", "batch", "load", "Run", "Simulation", "theory", "config_keys", "config_schema"]
