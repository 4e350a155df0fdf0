"""Runs: ``hardshock.run`` (the CLI's ``hardshock run``, in a child process) and ``hardshock.load``."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence, Union

from ._config import ConfigLike, assignments
from ._native import core

PathLike = Union[str, "os.PathLike[str]"]

# Ranks of fields.h5 groups: the strip fields are [time][x] in both frames.
_FRAMES = (("piston", "piston_frame"), ("lab", "lab_frame"))


class Run:
    """A finished run directory, as ``hardshock run`` writes it (see README "What a run writes").

    Attributes load lazily and are cached:

    - ``path``: the directory (pathlib.Path).
    - ``config``: the resolved config (dict of tables, from config.toml; seed included).
    - ``summary``: summary.json as a dict (ensemble means, ``KEY_stderr``, counters, timings).
    - ``fields``: fields.h5 as an ``xarray.Dataset`` (None without fields.h5, e.g. for the
      equilibrium scenario): dimensions ``frame`` (``"piston"``, ``"lab"``), ``t`` (tau1 since
      the piston started) and ``x`` (strip centres, lambda1: from the piston face in the piston
      frame, lab x in the lab frame); strip fields ``density`` (rho/rho1), ``temperature``
      (T/T1), ``pressure`` (p/p1), ``velocity_x`` ... each with ``_stderr``; the front and
      piston series of ``shock/`` (``front_position``, ``peak_temperature``, ...; dims ``t`` or
      ``realization, t``) and the transverse measure (``transverse_*``). Every variable has the
      file's ``units`` attribute.
    - ``snapshots``: snapshots.h5 as ``{realization: xarray.Dataset}`` with ``position`` and
      ``velocity`` (dims ``time, particle, axis``; lambda1, u_rms1) and ``piston_position``.
    - ``analysis``: analysis.h5 (``hardshock analyze``; run ``analyze()`` first) as an open
      ``h5py.File``, or None.
    """

    def __init__(self, path: PathLike):
        self.path = Path(path)
        if not self.path.is_dir():
            raise FileNotFoundError(f"hardshock: run directory {self.path} does not exist")
        if not (self.path / "summary.json").is_file():
            raise FileNotFoundError(
                f"hardshock: {self.path} holds no finished run (no summary.json)")
        self._cache: dict[str, Any] = {}

    def __repr__(self) -> str:
        s = self.summary
        bits = [f"scenario={self.scenario}", f"realizations={s.get('realizations')}"]
        if "shock_speed" in s:
            bits.append(f"shock_speed={s['shock_speed']:.4g}")
        return f"Run('{self.path}', {', '.join(bits)})"

    @property
    def scenario(self) -> str:
        return str(self.config.get("scenario", "?"))

    @property
    def config(self) -> dict:
        if "config" not in self._cache:
            self._cache["config"] = tomllib.loads((self.path / "config.toml").read_text())
        return self._cache["config"]

    @property
    def summary(self) -> dict:
        if "summary" not in self._cache:
            self._cache["summary"] = json.loads((self.path / "summary.json").read_text())
        return self._cache["summary"]

    @property
    def fields(self):
        if "fields" not in self._cache:
            f = self.path / "fields.h5"
            self._cache["fields"] = _read_fields(f) if f.is_file() else None
        return self._cache["fields"]

    @property
    def snapshots(self) -> dict:
        if "snapshots" not in self._cache:
            f = self.path / "snapshots.h5"
            self._cache["snapshots"] = _read_snapshots(f) if f.is_file() else {}
        return self._cache["snapshots"]

    @property
    def analysis(self):
        f = self.path / "analysis.h5"
        if not f.is_file():
            return None
        import h5py
        return h5py.File(f, "r")

    def analyze(self, *args: str) -> dict:
        """Runs ``hardshock analyze DIR ARGS...`` (characteristics, particle paths, relaxation
        times, pull-back; writes analysis.h5 and analysis.json) and returns analysis.json."""
        rc, _, err = core.analyze_command([str(self.path), *args])
        if rc == 2:
            raise ValueError(err.strip().splitlines()[-1] if err.strip() else "bad input")
        if rc != 0:
            raise RuntimeError(err.strip() or f"hardshock analyze exited with {rc}")
        return json.loads((self.path / "analysis.json").read_text())


def load(path: PathLike) -> Run:
    """Opens a finished run directory (``hardshock run``, ``merge``; or ``hardshock.run``).

    There is no hydrodynamic solver yet: every run directory is an MD one."""
    return Run(path)


def _attrs(obj) -> dict:
    out = {}
    for k, v in obj.attrs.items():
        if k in ("DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME"):
            continue
        out[k] = v.decode() if isinstance(v, bytes) else v
    return out


def _read_fields(path: Path):
    import h5py
    import numpy as np
    import xarray as xr

    with h5py.File(path, "r") as f:
        t = f["piston_frame/time"][()]
        x = f["piston_frame/x"][()]
        for _, g in _FRAMES:
            if not (np.array_equal(f[g + "/time"][()], t) and np.array_equal(f[g + "/x"][()], x)):
                raise ValueError(f"{path}: the piston and lab frames have different strips")
        coords = {
            "frame": ("frame", ["piston", "lab"], {"description": "piston: x from the piston "
                                                   "face; lab: x in the lab frame"}),
            "t": ("t", t, {"units": "tau1", "long_name": "time since the piston started"}),
            "x": ("x", x, {"units": "lambda1", "long_name": "strip centre"}),
        }
        data = {}
        for name in f["piston_frame"]:
            if name in ("time", "x"):
                continue
            stack = np.stack([f[g + "/" + name][()] for _, g in _FRAMES])
            data[name] = (("frame", "t", "x"), stack, _attrs(f["piston_frame/" + name]))
        for group, prefix in (("shock", ""), ("transverse", "transverse_")):
            if group not in f:
                continue
            for name, d in f[group].items():
                a = d[()]
                if a.ndim == 1 and a.shape[0] == t.size:
                    dims = ("t",)
                elif name.endswith("_per_realization"):
                    dims = ("realization", "t")
                elif name == "spectrum":
                    dims = ("t", "mode")
                else:
                    continue
                data[prefix + name] = (dims, a, _attrs(d))
        attrs = _attrs(f)
    return xr.Dataset(data, coords=coords, attrs={"source": str(path), **attrs})


def _read_snapshots(path: Path) -> dict:
    import h5py
    import xarray as xr

    out = {}
    with h5py.File(path, "r") as f:
        piston = None
        if "observables/piston_position" in f:
            piston = f["observables/piston_position"]
        for name, g in f["particles"].items():
            k = int(name.rsplit("_", 1)[-1])
            time = g["position/time"][()]
            data = {
                "position": (("time", "particle", "axis"), g["position/value"][()],
                             {"units": "lambda1"}),
                "velocity": (("time", "particle", "axis"), g["velocity/value"][()],
                             {"units": "u_rms1"}),
            }
            if piston is not None and piston["value"].shape[0] == time.size:
                data["piston_position"] = (("time",), piston["value"][()], {"units": "lambda1"})
            out[k] = xr.Dataset(data, coords={
                "time": ("time", time, {"units": "tau1", "long_name": "time since the piston started"}),
                "axis": ("axis", ["x", "y"])}, attrs={"source": str(path), "realization": k})
    return dict(sorted(out.items()))


def run(config: ConfigLike = None, *, jobs: int = 1, out: Optional[PathLike] = None,
        check: bool = False, resume: Optional[PathLike] = None,
        thermal_cache: Optional[PathLike] = None, **overrides: Any) -> Run:
    """Runs a scenario exactly as ``hardshock run`` does and returns the finished ``Run``.

    config: None (the defaults: the paper's headline shock, one realization), a TOML file, or a
        mapping ``{"piston.speed": 10, ...}``.
    overrides: config keys as keywords, ``piston_speed=10`` (dots as underscores), a leaf name
        that only one key has (``realizations=4``), or dotted names via ``**{"system.n": 2000}``.
        Applied after config, in order; values are Python bool/int/float/str/list.
    jobs: threads for the ensemble (the output is the same for any number).
    out: the output directory; None makes a fresh temporary one (``Run.path`` tells where).
    check: the overlap audit at every sample (``--check``).
    resume: continue the checkpointed run in that directory (config and overrides must then be
        empty, except run.checkpoint_interval).
    thermal_cache: a directory where shock runs of one gas share each realization's thermalized
        state (``--thermal-cache``): a run differing only after the thermalization (piston
        speed, duration, sampling, ...) restores it instead of thermalizing; byte-identical
        outputs either way.

    The run is the CLI's own ``run_command`` in a child process (this interpreter, module
    ``hardshock._cli``): config.toml, fields.h5 and snapshots.h5 are byte-identical to the CLI's
    for the same config, summary.json too but for its wall-clock keys. The calling thread only
    waits (the GIL is free for other threads).

    Bad input (unknown key, value out of range, ...) raises ValueError carrying the CLI's one
    line; nothing is written. A failed run (exit 1, e.g. the overlap audit) raises RuntimeError.
    Ctrl-C (KeyboardInterrupt) stops the run: with checkpoints on (run.checkpoint_interval > 0)
    the realizations in progress are saved first and the checkpoint is kept (continue with
    ``hardshock.run(resume=DIR)``); without, the partial outputs are removed.
    """
    path, sets = assignments(config, overrides)
    args: list[str] = []
    made_tmp = False
    if resume is not None:
        args += ["--resume", str(resume)]
        out_dir = Path(resume)
    else:
        if out is None:
            out = tempfile.mkdtemp(prefix="hardshock_run_")
            made_tmp = True
        out_dir = Path(out)
        if path:
            args.append(path)
        args += ["--out", str(out_dir)]
    for s in sets:
        args += ["--set", s]
    if isinstance(jobs, bool) or not isinstance(jobs, int):
        raise ValueError(f"hardshock: option --jobs = {jobs!r} is out of range: allowed an integer "
                         "in [1, 1024]")
    args += ["--jobs", str(jobs)]
    if check:
        args.append("--check")
    if thermal_cache is not None:
        args += ["--thermal-cache", str(thermal_cache)]
    before = set(os.listdir(out_dir)) if out_dir.is_dir() and not made_tmp else None
    rc, err = _child(args, out_dir, before)
    if rc == 0:
        return Run(out_dir)
    if made_tmp:
        _remove_new(out_dir, None)
    line = err.strip().splitlines()[-1] if err.strip() else f"hardshock run exited with {rc}"
    if rc == 2:
        raise ValueError(line)
    raise RuntimeError(err.strip() or line)


def batch(runs: Sequence[Mapping[str, Any]], *, jobs: int = 1,
          thermal_cache: Optional[PathLike] = None) -> list[Run]:
    """Makes several runs exactly as ``hardshock batch`` does and returns them, in order.

    runs: one mapping per run: ``out`` (its directory, required), ``config`` (as run()'s config:
        None, a TOML file or a mapping) and config keys as run()'s overrides, e.g.
        ``[{"config": "paper/headline.toml", "out": "runs/h"},
        {"config": "paper/hugoniot.toml", "out": "runs/p20", "piston_speed": 20,
        "scenario": "shock"}]``.
    jobs: threads, shared by the realizations of all the runs (outputs are the same for any).
    thermal_cache: as for run().

    Shock runs that differ only in where they end and what they observe (duration, piston path,
    stop on the front, realization count, sampling, observables) make each realization's
    trajectory once between them; every run writes what ``hardshock.run`` writes for it, byte for
    byte but for the wall clock. A directory already holding a finished run of the same config is
    kept. Bad input raises ValueError with the CLI's one line (nothing is written); a run that
    failed or collapsed raises RuntimeError (the runs finished before it are kept). Ctrl-C stops
    the batch: the runs it finished are kept, the others are not written.
    """
    import shlex

    if isinstance(jobs, bool) or not isinstance(jobs, int):
        raise ValueError(f"hardshock: option --jobs = {jobs!r} is out of range: allowed an integer "
                         "in [1, 1024]")
    lines, outs = [], []
    for q, spec in enumerate(runs):
        spec = dict(spec)
        if "out" not in spec:
            raise ValueError(f"hardshock: run {q} of the batch has no 'out': allowed one output "
                             "directory per run")
        out_dir = Path(spec.pop("out"))
        path, sets = assignments(spec.pop("config", None), spec)
        words = ([path] if path else []) + [w for s in sets for w in ("--set", s)]
        lines.append(shlex.join(words + ["--out", str(out_dir)]))
        outs.append(out_dir)
    if not lines:
        raise ValueError("hardshock: the batch holds no runs: allowed one mapping per run")
    with tempfile.TemporaryDirectory(prefix="hardshock_batch_") as tmp:
        plan = Path(tmp) / "plan"
        plan.write_text("\n".join(lines) + "\n")
        args = ["--batch", str(plan), "--jobs", str(jobs)]
        if thermal_cache is not None:
            args += ["--thermal-cache", str(thermal_cache)]
        rc, err = _child(args, None, None)
    if rc == 0:
        return [Run(o) for o in outs]
    line = err.strip().splitlines()[-1] if err.strip() else f"hardshock batch exited with {rc}"
    if rc == 2:
        raise ValueError(line)
    raise RuntimeError(err.strip() or line)


def _child(args: list[str], out_dir: Optional[Path], before: Optional[set]) -> tuple[int, str]:
    env = dict(os.environ)
    pkg_parent = str(Path(__file__).resolve().parents[1])
    env["PYTHONPATH"] = pkg_parent + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        # Its own session: a terminal's or Jupyter's SIGINT reaches only us; we stop the child.
        proc = None
        try:
            proc = subprocess.Popen([sys.executable, "-m", "hardshock._cli", *args], stdout=out,
                                    stderr=err, stdin=subprocess.DEVNULL, env=env,
                                    start_new_session=True)
            rc = _wait(proc)
        except KeyboardInterrupt:
            if proc is None:
                raise
            rc = _stop(proc)
            err.seek(0)
            text = err.read().strip()
            if out_dir is None:  # a batch: what it finished is kept
                raise KeyboardInterrupt("hardshock batch stopped; the runs it finished are kept "
                                        "(run the batch again to make the others)") from None
            if rc in (128 + signal.SIGINT, 128 + signal.SIGTERM):
                raise KeyboardInterrupt(
                    f"hardshock run stopped; the checkpoint is kept in {out_dir / 'checkpoint'}: "
                    f"continue with hardshock.run(resume={str(out_dir)!r})") from None
            _remove_new(out_dir, before)
            raise KeyboardInterrupt("hardshock run stopped (no checkpoints: partial outputs "
                                    f"removed){': ' + text if text else ''}") from None
        err.seek(0)
        return rc, err.read()


def _wait(proc: subprocess.Popen) -> int:
    while True:
        try:
            return proc.wait(timeout=0.2)
        except subprocess.TimeoutExpired:
            continue


def _stop(proc: subprocess.Popen) -> int:
    """SIGTERM: a checkpointed run saves and exits 143; otherwise the child dies at once. A
    second Ctrl-C while it saves kills it."""
    proc.send_signal(signal.SIGTERM)
    try:
        return _wait(proc)
    except KeyboardInterrupt:
        proc.kill()
        return proc.wait()


def _remove_new(out_dir: Path, before: Optional[set]) -> None:
    """Removes what appeared in out_dir since `before` (all of it, and the directory, if None)."""
    import shutil
    if not out_dir.is_dir():
        return
    if before is None:
        shutil.rmtree(out_dir, ignore_errors=True)
        return
    for name in set(os.listdir(out_dir)) - before:
        p = out_dir / name
        if p.is_dir():
            shutil.rmtree(p, ignore_errors=True)
        else:
            p.unlink(missing_ok=True)

