"""hardshock.run / hardshock.load: the CLI's directory, byte for byte; bad input; Ctrl-C."""
from __future__ import annotations

import _thread
import json
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import hardshock

# A tiny shock ensemble (2 realizations, snapshots and a 2D grid), well under a second.
SMALL = {"system.n": 1000, "run.piston_displacement": 12, "run.realizations": 2,
         "run.thermalize": 1, "sampling.snapshot_times": [0.2, 0.6], "sampling.grid_times": [0.6]}
SMALL_SETS = ["system.n=1000", "run.piston_displacement=12", "run.realizations=2",
              "run.thermalize=1", "sampling.snapshot_times=[0.2,0.6]", "sampling.grid_times=[0.6]"]
WALL_KEYS = ("wall_seconds", "collisions_per_second", "engine_collisions_per_second",
             "sampling_fraction", "date")  # and their _stderr, _total, ...


def without_wall_clock(d):
    """summary.json less the wall-clock keys (the only ones a rerun changes)."""
    if isinstance(d, dict):
        return {k: without_wall_clock(v) for k, v in d.items() if not k.startswith(WALL_KEYS)}
    return d


def cli_run(cli, out: Path, sets, *extra):
    args = ["run", "--out", str(out), "--jobs", "2", *extra]
    for s in sets:
        args += ["--set", s]
    r = cli(*args)
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture(scope="module")
def pair(tmp_path_factory, cli):
    """The same run from the CLI and from Python (dotted mapping + keyword overrides)."""
    base = tmp_path_factory.mktemp("runs")
    a = cli_run(cli, base / "cli", SMALL_SETS + ["piston.speed=10"])
    run = hardshock.run(SMALL, jobs=2, out=base / "py", piston_speed=10)
    return a, run


def test_python_run_is_byte_identical_to_cli(pair):
    cli_dir, run = pair
    names = sorted(p.name for p in cli_dir.iterdir())
    assert names == sorted(p.name for p in run.path.iterdir())
    assert {"config.toml", "summary.json", "fields.h5", "snapshots.h5"} <= set(names)
    for name in ("config.toml", "fields.h5", "snapshots.h5"):
        assert (cli_dir / name).read_bytes() == (run.path / name).read_bytes(), name
    a = json.loads((cli_dir / "summary.json").read_text())
    b = run.summary
    assert without_wall_clock(a) == without_wall_clock(b)


def test_thermal_cache_from_python_restores_and_keeps_the_run_byte_identical(pair, tmp_path):
    # The extension module keys the cache by its own file (not the interpreter's): a first run
    # fills it, a run at another piston speed restores every realization, and the files are
    # those of the run that thermalized.
    cli_dir, _ = pair
    cache = tmp_path / "thermal"
    hardshock.run(SMALL, jobs=2, out=tmp_path / "fill", piston_speed=14, thermal_cache=cache)
    entries = sorted(p for p in cache.rglob("*.bin"))
    assert len(entries) == 2
    inodes = [p.stat().st_ino for p in entries]
    run = hardshock.run(SMALL, jobs=2, out=tmp_path / "hit", piston_speed=10, thermal_cache=cache)
    assert [p.stat().st_ino for p in entries] == inodes, "a realization thermalized again"
    for name in ("fields.h5", "snapshots.h5"):
        assert (cli_dir / name).read_bytes() == (run.path / name).read_bytes(), name


def test_fields_dataset(pair):
    _, run = pair
    f = run.fields
    assert dict(f.sizes)["frame"] == 2 and list(f.frame.values) == ["piston", "lab"]
    assert f.t.attrs["units"] == "tau1" and f.x.attrs["units"] == "lambda1"
    assert f.temperature.dims == ("frame", "t", "x")
    assert f.temperature.attrs["units"] == "T/T1"
    assert f.density.attrs["units"] == "rho/rho1"
    assert "front_position" in f and f.front_position.dims == ("t",)
    # the piston frame equals the root datasets of fields.h5, the lab frame its group
    import h5py
    with h5py.File(run.path / "fields.h5") as h:
        np.testing.assert_array_equal(f.temperature.sel(frame="piston").values, h["temperature"][()])
        np.testing.assert_array_equal(f.velocity_x.sel(frame="lab").values, h["lab_frame/velocity_x"][()])
        np.testing.assert_array_equal(f.t.values, h["piston_frame/time"][()])


def test_snapshots_and_load(pair):
    cli_dir, run = pair
    snaps = run.snapshots
    assert list(snaps) == [0]  # sampling.snapshot_realizations defaults to 1
    s = snaps[0]
    assert s.position.shape == (2, 1000, 2) and s.position.attrs["units"] == "lambda1"
    np.testing.assert_allclose(s.time.values, [0.2, 0.6])
    loaded = hardshock.load(cli_dir)
    assert loaded.summary["collisions"] == run.summary["collisions"]
    assert loaded.config["piston"]["speed"] == 10
    assert loaded.fields.temperature.equals(run.fields.temperature)
    assert "shock_speed=" in repr(loaded)
    with pytest.raises(FileNotFoundError):
        hardshock.load(cli_dir / "nope")


@pytest.mark.parametrize("kwargs,sets", [
    ({"piston_speed": -3}, ["piston.speed=-3"]),
    ({"collision_model": "sticky"}, ["collision.model=sticky"]),
    ({"realizations": 0}, ["run.realizations=0"]),
    ({"system.packing_fraction": 0.95}, ["system.packing_fraction=0.95"]),
])
def test_bad_input_raises_the_cli_message_and_writes_nothing(tmp_path, cli, kwargs, sets):
    args = ["run", "--out", str(tmp_path / "cli")]
    for s in sets:
        args += ["--set", s]
    r = cli(*args)
    assert r.returncode == 2
    out = tmp_path / "py"
    with pytest.raises(ValueError) as e:
        hardshock.run(out=out, **kwargs)
    assert str(e.value) == r.stderr.strip()
    assert not out.exists() and not (tmp_path / "cli").exists()


def test_unknown_and_ambiguous_names(tmp_path):
    with pytest.raises(ValueError, match="config key 'no_such_key' is unknown"):
        hardshock.run(out=tmp_path / "x", no_such_key=1)
    with pytest.raises(ValueError, match="option --jobs"):
        hardshock.run(out=tmp_path / "x", jobs=0)
    assert not (tmp_path / "x").exists()
    assert "piston.speed" in hardshock.config_keys()


def test_run_leaves_the_gil_free_and_ctrl_c_without_checkpoints_cleans_up(tmp_path):
    """A second Python thread makes progress during a run: once the run has made its output
    directory it counts to a million and then interrupts the main thread (as Ctrl-C). The run
    (the headline case, ~10 s) stops: KeyboardInterrupt, and without checkpoints its partial
    outputs are removed (a run that had held the GIL would have finished first)."""
    progress = []
    out = tmp_path / "r"

    def count_then_interrupt():
        while not out.exists():
            time.sleep(0.001)
        n = 0
        while n < 1_000_000:
            n += 1
        progress.append(n)
        _thread.interrupt_main()

    worker = threading.Thread(target=count_then_interrupt)
    with pytest.raises(KeyboardInterrupt) as e:
        worker.start()
        hardshock.run(out=out)
    worker.join()
    assert progress == [1_000_000]
    assert "partial outputs removed" in str(e.value)
    assert not out.exists()


def test_ctrl_c_keeps_the_checkpoint_and_resume_completes_the_same_run(tmp_path, cli):
    """KeyboardInterrupt (as Ctrl-C) during a checkpointed run: the realizations in progress are
    saved, the checkpoint kept, no final outputs; hardshock.run(resume=DIR) then finishes it
    with the CLI's uninterrupted outputs, byte for byte. Progress-driven: the interrupt is sent
    once the first partial checkpoint file exists."""
    sets = {"system.n": 6000, "system.aspect_ratio": 2 * 172.9 / 17.2, "run.piston_displacement": 60,
            "run.realizations": 2, "run.checkpoint_interval": 0.001}
    out = tmp_path / "ck"
    stop = threading.Event()

    def interrupt_when_saved():
        while not stop.is_set():
            if list((out / "checkpoint").glob("partial_*.bin")):
                _thread.interrupt_main()
                return
            time.sleep(0.01)

    t = threading.Thread(target=interrupt_when_saved)
    t.start()
    try:
        with pytest.raises(KeyboardInterrupt) as e:
            hardshock.run(sets, jobs=2, out=out)
    finally:
        stop.set()
        t.join()
    assert "checkpoint is kept" in str(e.value) and "resume=" in str(e.value)
    assert (out / "checkpoint" / "config.toml").is_file()
    assert list((out / "checkpoint").glob("partial_*.bin"))
    assert not (out / "summary.json").exists() and not (out / "fields.h5").exists()

    run = hardshock.run(resume=out, jobs=2)
    assert not (out / "checkpoint").exists()
    ref = cli_run(cli, tmp_path / "cli", [f"{k}={hardshock._config.literal(k, v)}" for k, v in sets.items()])
    for name in ("config.toml", "fields.h5", "snapshots.h5"):
        assert (ref / name).read_bytes() == (run.path / name).read_bytes(), name


def test_other_scenarios_load_without_fields(tmp_path):
    run = hardshock.run(out=tmp_path / "eq", scenario="equilibrium", system_n=500,
                        system_aspect_ratio=1.0, boundary_x="periodic", boundary_y="periodic",
                        run_duration=2.0)
    assert run.fields is None and run.snapshots == {}
    assert run.summary["collisions"] > 0 and "compressibility" in run.summary


def test_batch_from_python_shares_trajectories_and_writes_what_run_writes(pair, tmp_path):
    # Three runs: two of one trajectory class (another piston path, another sampling) and the
    # pair's own run again (its directory as hardshock.run wrote it is kept); each as run() makes
    # it, byte for byte.
    cli_dir, _ = pair
    runs = hardshock.batch([
        {"config": SMALL, "out": tmp_path / "long", "piston_speed": 10,
         "run.piston_displacement": 16, "sampling.snapshot_times": [0.2, 0.9]},
        {"config": SMALL, "out": tmp_path / "other", "piston_speed": 10, "sampling_interval": 0.04},
        {"config": SMALL, "out": tmp_path / "same", "piston_speed": 10},
    ], jobs=2)
    assert [r.path for r in runs] == [tmp_path / "long", tmp_path / "other", tmp_path / "same"]
    for name in ("config.toml", "fields.h5", "snapshots.h5"):
        assert (cli_dir / name).read_bytes() == (tmp_path / "same" / name).read_bytes(), name
    alone = hardshock.run(SMALL, jobs=1, out=tmp_path / "alone", piston_speed=10,
                          **{"run.piston_displacement": 16, "sampling.snapshot_times": [0.2, 0.9]})
    for name in ("config.toml", "fields.h5", "snapshots.h5"):
        assert (alone.path / name).read_bytes() == (tmp_path / "long" / name).read_bytes(), name
    assert without_wall_clock(alone.summary) == without_wall_clock(runs[0].summary)
    with pytest.raises(ValueError, match="piston.speed"):
        hardshock.batch([{"config": SMALL, "out": tmp_path / "bad", "piston_speed": -1}])
    assert not (tmp_path / "bad").exists()
    with pytest.raises(ValueError, match="has no 'out'"):
        hardshock.batch([{"config": SMALL}])
