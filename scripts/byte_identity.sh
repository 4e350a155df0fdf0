#!/usr/bin/env bash
# Byte identity of two hardshock binaries (issue 13: a refactoring keeps every output).
#
#   scripts/byte_identity.sh BIN_A BIN_B [WORKDIR]
#   scripts/byte_identity.sh --compare [--common] DIR_A DIR_B
#
# The second form runs nothing: it compares two existing trees of outputs the same way, e.g. the
# committed paper/results against those of a FULL rerun (`RESULTS=DIR paper/run_paper.sh`).
# With --common it compares only what both files hold, for trees made by builds that write
# different sets of keys (a newer build adds summary keys, datasets, config tables): every JSON
# value at a key path both have, every HDF5 dataset and attribute both have, every CSV column
# both have (by name), each to the bit, but for provenance and wall clock as below; a file is
# then "identical (common values: C compared, K only in one)" or DIFFERENT, with the first
# differing path. The resolved config (config.toml, and the HDF5 root attribute `config`) is
# compared key by key the same way, and its hash (`config_hash`), which changes with every key
# a build adds, is left out. A file only one tree has is still DIFFERENT.
#
# Runs with each binary, in WORKDIR/a and WORKDIR/b (default: a fresh directory under /tmp), the
# same small runs (each a few seconds): a shock ensemble (2 realizations, with the shock
# observables vorticity, virial_pressure and upstream_noise), `analyze` of it, the continuum
# model of the same piston problem (`hydro`) and its `compare` with the MD run, its two halves
# (--realizations-range 0:1 and 1:2) and their `merge`, an equilibrium run and a cooling run
# (with their default observables, and virial_pressure in equilibrium), an activated cooling run
# (the activated reference ODE), and a two-point `sweep` (end-state registration: the elastic
# plateau, and a point still hot at its end). Then compares every output file of a with the one
# of b and prints one line per file: "identical" or "DIFFERENT". Exit 0 when every file is
# identical, 1 otherwise, 2 when a run fails.
#
# What legitimately differs between two builds is the provenance (io/provenance.*): the git
# commit and dirty flag of the build in summary.json ("provenance": commit, dirty, and the UTC
# "date"; compare.json: the commit of run_a and run_b), in the HDF5 root attributes
# (hardshock_commit, hardshock_dirty; reduced.h5: reduced_by, the reducing build's version line; H5MD files: commit and dirty of /h5md/creator) and in
# sweep.csv's header line; and the wall-clock keys of summary.json (wall_seconds*,
# *_per_second*, sampling_fraction*: scenario/summary_stats.hpp kWallClockScalars). Those are left out of the comparison (and only those): a file equal to the
# byte is "identical"; a file equal but for them (HDF5: every dataset and attribute to the bit,
# object references by the path they point to) is "identical (but for provenance / wall clock)".
set -euo pipefail

usage() {
  echo "usage: scripts/byte_identity.sh BIN_A BIN_B [WORKDIR] | --compare [--common] DIR_A DIR_B" >&2
  exit 2
}
COMPARE=0
COMMON=0
if [[ ${1:-} == --compare && ${2:-} == --common ]]; then
  COMMON=1
  set -- --compare "${@:3}"
fi
if [[ ${1:-} == --compare ]]; then
  [[ $# -eq 3 && -d $2 && -d $3 ]] || usage
  COMPARE=1
  A_ROOT=$(realpath "$2")
  B_ROOT=$(realpath "$3")
elif [[ $# -lt 2 || $# -gt 3 ]]; then
  usage
else
  BIN_A=$(realpath "$1")
  BIN_B=$(realpath "$2")
  WORK=${3:-$(mktemp -d /tmp/byte_identity.XXXXXX)}
  mkdir -p "$WORK"
  WORK=$(realpath "$WORK")
fi
PY=/usr/bin/python3

# The runs, in a directory of their own (relative paths, so both sides record the same ones).
run_all() {
  local bin=$1 dir=$2
  rm -rf "$dir"
  mkdir -p "$dir"
  cd "$dir"
  local common=(--progress=off)
  local shock=(--set scenario=shock --set system.n=3000 --set run.thermalize=1
               --set run.realizations=2 --set run.piston_displacement=16
               --set piston.speed=12 --set collision.model=activated
               --set collision.threshold=5 --set collision.restitution=0.9
               --set "sampling.snapshot_times=[0.2]"
               --set observe.list=vorticity,virial_pressure,upstream_noise)
  "$bin" run "${shock[@]}" "${common[@]}" --out shock >/dev/null
  "$bin" analyze shock >/dev/null
  "$bin" hydro --set system.n=3000 --set run.piston_displacement=16 --set piston.speed=12 \
    --set collision.model=activated --set collision.threshold=5 --set collision.restitution=0.9 \
    --out hydro >/dev/null
  "$bin" compare shock hydro --out compare.json >/dev/null
  "$bin" run "${shock[@]}" "${common[@]}" --realizations-range 0:1 --out part0 >/dev/null
  "$bin" run "${shock[@]}" "${common[@]}" --realizations-range 1:2 --out part1 >/dev/null
  "$bin" merge part0 part1 --out merged >/dev/null
  "$bin" run --set scenario=equilibrium --set system.n=1000 --set system.packing_fraction=0.3 \
    --set collision.model=elastic --set run.thermalize=1 --set run.duration=10 \
    --set run.realizations=2 --set sampling.interval=0.2 \
    --set observe.list=pair_correlation,velocity_distribution,virial_pressure \
    --set observe.pair_correlation.interval=0.5 --set observe.velocity_distribution.interval=0.5 \
    "${common[@]}" --out equilibrium >/dev/null
  "$bin" run --set scenario=cooling --set system.n=400 --set system.packing_fraction=0.1 \
    --set collision.restitution=0.8 --set run.thermalize=1 --set run.duration=10 \
    --set run.realizations=2 --set sampling.interval=0.25 \
    --set observe.pair_correlation.interval=1 --set observe.velocity_distribution.interval=1 \
    "${common[@]}" --out cooling >/dev/null
  "$bin" run --set scenario=cooling --set system.n=400 --set system.packing_fraction=0.1 \
    --set collision.model=activated --set collision.threshold=1 --set collision.restitution=0.8 \
    --set run.thermalize=1 --set run.duration=4 --set run.realizations=2 \
    --set sampling.interval=0.25 --set observe.list=none \
    "${common[@]}" --out cooling_activated >/dev/null
  printf 'scenario = "shock"\n[system]\nn = 1000\n[run]\nrealizations = 2\nthermalize = 1.0\npiston_displacement = 8.0\n[collision]\nthreshold = 5.0\n' >sweep.toml
  "$bin" sweep sweep.toml --vary piston.speed=0.5,12 --out sweep >/dev/null 2>&1
}

for side in a b; do
  [[ $COMPARE == 1 ]] && break
  bin=$BIN_A
  [[ $side == b ]] && bin=$BIN_B
  start=$(date +%s)
  if ! (run_all "$bin" "$WORK/$side"); then
    echo "byte_identity: a run of $bin failed (outputs in $WORK/$side)" >&2
    exit 2
  fi
  echo "# $side: $("$bin" --version) ($(($(date +%s) - start)) s)"
done

if [[ $COMPARE == 0 ]]; then
  A_ROOT=$WORK/a
  B_ROOT=$WORK/b
fi
"$PY" - "$A_ROOT" "$B_ROOT" "$COMMON" <<'EOF'
import json, os, sys, tomllib

import h5py
import numpy as np

a_root, b_root, common = sys.argv[1], sys.argv[2], sys.argv[3] == "1"
# The provenance of the build and the wall clock: the only fields that may differ.
H5_ROOT_ATTRS = {"hardshock_commit", "hardshock_dirty", "reduced_by"}
H5MD_CREATOR_ATTRS = {"commit", "dirty"}  # snapshots.h5 (H5MD): /h5md/creator
JSON_PROVENANCE = {"commit", "dirty", "date"}


def is_wall_clock(key):
    return "wall_seconds" in key or "per_second" in key or key.startswith("sampling_fraction")


def strip_json(v, top=True):
    if isinstance(v, dict):
        out = {}
        for k, x in v.items():
            if is_wall_clock(k):
                continue
            # summary.json's provenance; compare.json's run_a / run_b (the commit of each run)
            if k in ("provenance", "run_a", "run_b") and isinstance(x, dict):
                x = {p: y for p, y in x.items() if p not in JSON_PROVENANCE}
            out[k] = strip_json(x, False)
        return out
    if isinstance(v, list):
        return [strip_json(x, False) for x in v]
    return v


def value_bytes(v, f):
    """The value's bytes; object references (dimension scales) as the paths they point to."""
    a = np.asarray(v)

    def obj(x):
        if isinstance(x, h5py.Reference):
            return f[x].name if x else None
        return x

    if a.dtype.names:  # compound (REFERENCE_LIST of a dimension scale: reference, index)
        return repr([[value_bytes(a[n], f) for n in a.dtype.names]]).encode()
    if a.dtype.kind == "O":
        return repr([obj(x) for x in a.ravel().tolist()]).encode()
    return a.dtype.str.encode() + repr(a.shape).encode() + a.tobytes()


def attrs_equal(x, y, fx, fy, skip=()):
    kx = sorted(k for k in x.keys() if k not in skip)
    ky = sorted(k for k in y.keys() if k not in skip)
    if kx != ky:
        return False
    return all(value_bytes(x[k], fx) == value_bytes(y[k], fy) for k in kx)


def h5_equal(pa, pb):
    with h5py.File(pa, "r") as fa, h5py.File(pb, "r") as fb:
        if not attrs_equal(fa.attrs, fb.attrs, fa, fb, H5_ROOT_ATTRS):
            return False
        names_a, names_b = [], []
        fa.visit(names_a.append)
        fb.visit(names_b.append)
        if sorted(names_a) != sorted(names_b):
            return False
        for n in names_a:
            oa, ob = fa[n], fb[n]
            skip = H5MD_CREATOR_ATTRS if n == "h5md/creator" else ()
            if type(oa) is not type(ob) or not attrs_equal(oa.attrs, ob.attrs, fa, fb, skip):
                return False
            if isinstance(oa, h5py.Dataset):
                if oa.dtype != ob.dtype or oa.shape != ob.shape:
                    return False
                if value_bytes(oa[()], fa) != value_bytes(ob[()], fb):
                    return False
    return True


def csv_equal(pa, pb):
    la, lb = open(pa, "rb").read().split(b"\n"), open(pb, "rb").read().split(b"\n")
    if len(la) != len(lb):
        return False
    for x, y in zip(la, lb):
        if x == y:
            continue
        # sweep.csv's first line: "# hardshock V commit C dirty D build_type ..."
        if not (x.startswith(b"# hardshock ") and y.startswith(b"# hardshock ")):
            return False
        wx, wy = x.split(b" "), y.split(b" ")
        for w in (wx, wy):
            for key in (b"commit", b"dirty"):
                if key in w and w.index(key) + 1 < len(w):
                    w[w.index(key) + 1] = b"*"
        if wx != wy:
            return False
    return True


def toml_text(v):
    return tomllib.loads(v.decode() if isinstance(v, bytes) else str(v))


def without_config_hash(v):
    if isinstance(v, dict):
        return {k: without_config_hash(x) for k, x in v.items() if k != "config_hash"}
    if isinstance(v, list):
        return [without_config_hash(x) for x in v]
    return v


class Common:
    """--common: what both files hold, compared; what only one holds, counted."""

    def __init__(self):
        self.compared = 0
        self.only = 0
        self.first_diff = None

    def diff(self, path):
        if self.first_diff is None:
            self.first_diff = path

    def json(self, x, y, path):
        if isinstance(x, dict) and isinstance(y, dict):
            for k in sorted(set(x) | set(y)):
                if k not in x or k not in y:
                    self.only += 1
                elif not is_wall_clock(k):
                    self.json(x[k], y[k], f"{path}/{k}")
        elif isinstance(x, list) and isinstance(y, list) and len(x) == len(y):
            for i, (p, q) in enumerate(zip(x, y)):
                self.json(p, q, f"{path}[{i}]")
        else:
            self.compared += 1
            if json.dumps(x) != json.dumps(y):
                self.diff(path)

    def attrs(self, x, y, fx, fy, path, skip=()):
        for k in sorted((set(x.keys()) | set(y.keys())) - set(skip)):
            if k not in x or k not in y:
                self.only += 1
                continue
            if path == "/" and k == "config":  # the resolved config, key by key
                self.json(toml_text(x[k]), toml_text(y[k]), "/@config")
                continue
            self.compared += 1
            if value_bytes(x[k], fx) != value_bytes(y[k], fy):
                self.diff(f"{path}@{k}")

    def h5(self, pa, pb):
        with h5py.File(pa, "r") as fa, h5py.File(pb, "r") as fb:
            self.attrs(fa.attrs, fb.attrs, fa, fb, "/", H5_ROOT_ATTRS | {"config_hash"})
            names_a, names_b = [], []
            fa.visit(names_a.append)
            fb.visit(names_b.append)
            self.only += len(set(names_a) ^ set(names_b))
            for n in sorted(set(names_a) & set(names_b)):
                oa, ob = fa[n], fb[n]
                if type(oa) is not type(ob):
                    self.compared += 1
                    self.diff(n)
                    continue
                skip = H5MD_CREATOR_ATTRS if n == "h5md/creator" else ()
                self.attrs(oa.attrs, ob.attrs, fa, fb, n, skip)
                if isinstance(oa, h5py.Dataset):
                    self.compared += 1
                    if (oa.dtype != ob.dtype or oa.shape != ob.shape or
                            value_bytes(oa[()], fa) != value_bytes(ob[()], fb)):
                        self.diff(n)

    def csv(self, pa, pb):
        def table(p):  # the header row (after the "# hardshock ..." line) and the rows
            rows = [r for r in open(p).read().splitlines() if not r.startswith("#")]
            return rows[0].split(","), [r.split(",") for r in rows[1:]]

        (ha, ra), (hb, rb) = table(pa), table(pb)
        if len(ra) != len(rb):
            self.compared += 1
            self.diff("rows")
            return
        self.only += len(set(ha) ^ set(hb))
        for c in ha:
            if c not in hb or is_wall_clock(c):
                continue
            i, j = ha.index(c), hb.index(c)
            for k, (x, y) in enumerate(zip(ra, rb)):
                self.compared += 1
                if x[i] != y[j]:
                    self.diff(f"{c}[{k}]")


def files(root):
    out = []
    for d, _, fs in os.walk(root):
        for f in fs:
            out.append(os.path.relpath(os.path.join(d, f), root))
    return sorted(out)


fa, fb = files(a_root), files(b_root)
bad = 0
for rel in sorted(set(fa) | set(fb)):
    pa, pb = os.path.join(a_root, rel), os.path.join(b_root, rel)
    if rel not in fb or rel not in fa:
        print(f"DIFFERENT  {rel} (only in {'a' if rel in fa else 'b'})")
        bad += 1
        continue
    if open(pa, "rb").read() == open(pb, "rb").read():
        print(f"identical  {rel}")
        continue
    if common:
        c = Common()
        if rel.endswith(".h5"):
            c.h5(pa, pb)
        elif rel.endswith(".json"):
            c.json(*(without_config_hash(strip_json(json.load(open(p)))) for p in (pa, pb)), "")
        elif rel.endswith(".toml"):
            c.json(tomllib.load(open(pa, "rb")), tomllib.load(open(pb, "rb")), "")
        elif rel.endswith(".csv"):
            c.csv(pa, pb)
        else:
            c.compared, c.first_diff = 1, "(not a JSON, CSV or HDF5 file)"
        if c.first_diff is None:
            print(f"identical  {rel} (common values: {c.compared} compared, {c.only} only in one)")
        else:
            print(f"DIFFERENT  {rel} (first at {c.first_diff}; {c.compared} compared)")
            bad += 1
        continue
    if rel.endswith(".h5"):
        same = h5_equal(pa, pb)
    elif rel.endswith(".json"):
        same = json.dumps(strip_json(json.load(open(pa)))) == json.dumps(strip_json(json.load(open(pb))))
    elif rel.endswith(".csv"):
        same = csv_equal(pa, pb)
    else:
        same = False
    if same:
        print(f"identical  {rel} (but for provenance / wall clock)")
    else:
        print(f"DIFFERENT  {rel}")
        bad += 1
print(f"# {len(set(fa) | set(fb))} files, {bad} different")
sys.exit(1 if bad else 0)
EOF
