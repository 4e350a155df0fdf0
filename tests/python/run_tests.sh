#!/usr/bin/env bash
# Smoke test of the figure scripts (python/fig_*.py and python/make_figures.py).
#
# usage: tests/python/run_tests.sh PATH/TO/hardshock
#
# Builds nothing. Makes a tiny shock run (N = 2000, 2 realizations, piston displacement 30) in a
# temporary directory, analyzes it (`hardshock analyze`; a layout fixture when the binary has no
# analyze command yet), makes two cooling runs (scenario = cooling; fixtures when the binary has
# no cooling scenario yet) and a synthetic sweep table (tests/python/make_fixtures.py), then
# runs every figure script on them (multi-run figures get the same run twice) and a manifest
# through make_figures.py, and checks that every PNG and PDF exists and is non-empty.
# Exit code 0 when everything is there, 1 otherwise (2: bad usage).
# Python: /usr/bin/python3 (numpy, matplotlib, h5py); never the python3 on PATH. Theory comes
# from the Python module (hardshock.theory) when it is built, else from the binary; the theory
# figures are also drawn the other way and compared byte for byte.
set -u

if [ $# -lt 1 ]; then
  echo "usage: $0 PATH/TO/hardshock" >&2
  exit 2
fi
HS=$(readlink -f "$1")
if [ ! -x "$HS" ]; then
  echo "run_tests.sh: hardshock binary '$1' is not an executable file" >&2
  exit 2
fi
HERE=$(cd "$(dirname "$0")" && pwd)
PYDIR=$(cd "$HERE/../../python" && pwd)
PY=/usr/bin/python3
if ! $PY -c 'import numpy, matplotlib, h5py' 2>/dev/null; then
  echo "run_tests.sh: $PY lacks numpy/matplotlib/h5py" >&2
  exit 1
fi
export MPLBACKEND=Agg
export PYTHONDONTWRITEBYTECODE=1
# A crash in a native library then prints the Python stack of every thread to the script's .err
# log. (The theory figures died with SIGSEGV at exit under ctest -j2 when the python_module test
# rebuilt the module beside them and strip rewrote it in place: python/CMakeLists.txt.)
export PYTHONFAULTHANDLER=1
export HARDSHOCK_BIN="$HS"

TMP=$(mktemp -d "${TMPDIR:-/tmp}/hardshock_pytest.XXXXXX")
if [ -z "${KEEP_TMP:-}" ]; then trap 'rm -rf "$TMP"' EXIT; else echo "keeping $TMP"; fi
RUN="$TMP/run"
OUT="$TMP/figures"
LOG="$TMP/log"
mkdir -p "$OUT" "$LOG"
fail=0
note() { echo "run_tests.sh: $*" >&2; }

# ---------------------------------------------------------------- data
note "tiny shock run in $RUN"
if ! "$HS" run --set system.n=2000 --set run.piston_displacement=30 --set run.realizations=2 \
    --set 'sampling.grid_times=[0.9,1.5]' --set 'sampling.snapshot_times=[0.3,0.9,1.5]' \
    --set run.thermalize=2 --jobs 2 --out "$RUN" >"$LOG/run.out" 2>"$LOG/run.err"; then
  note "FAIL: hardshock run failed:"; cat "$LOG/run.err" >&2
  exit 1
fi

if "$HS" analyze --help >/dev/null 2>&1; then
  if ! "$HS" analyze "$RUN" >"$LOG/analyze.out" 2>"$LOG/analyze.err"; then
    note "FAIL: hardshock analyze failed:"; cat "$LOG/analyze.err" >&2
    fail=1
  fi
else
  note "the binary has no 'analyze' command: using a layout fixture for analysis.h5"
  $PY "$HERE/make_fixtures.py" analysis "$RUN" || { note "FAIL: analysis fixture"; fail=1; }
fi

COOL=()
for spec in "0.95 0.05" "0.95 0.2"; do
  set -- $spec
  d="$TMP/cool_eps$1_eta$2"
  if "$HS" run --set scenario=cooling --set system.n=500 --set system.packing_fraction=$2 \
      --set system.aspect_ratio=1 --set boundary.x=periodic --set boundary.y=periodic \
      --set collision.model=restitution --set collision.restitution=$1 --set run.thermalize=1 \
      --set run.duration=20 --set run.realizations=1 --out "$d" >"$LOG/cool.out" 2>"$LOG/cool.err"; then
    :
  else
    note "cooling run unavailable ($(head -c 200 "$LOG/cool.err")): using a fixture for $d"
    rm -rf "$d"
    $PY "$HERE/make_fixtures.py" cooling "$d" --eps "$1" --eta "$2" --clustering 40 || fail=1
  fi
  COOL+=("$d")
done

HYDRO="$TMP/hydro"  # the continuum model of the tiny run's config (hydro_compare)
if ! "$HS" hydro "$RUN/config.toml" --out "$HYDRO" >"$LOG/hydro.out" 2>"$LOG/hydro.err"; then
  note "FAIL: hardshock hydro failed:"; cat "$LOG/hydro.err" >&2
  fail=1
fi

CSV="$TMP/sweep.csv"
if ! $PY "$HERE/make_fixtures.py" sweep "$CSV" --binary "$HS" 2>"$LOG/sweep.err"; then
  note "FAIL: synthetic sweep table:"; cat "$LOG/sweep.err" >&2
  exit 1
fi

# ---------------------------------------------------------------- figures
# the scripts run ${TEST_JOBS:-2} at a time; each leaves its exit code in $LOG/<label>.rc
JOBS_MAX=${TEST_JOBS:-2}
run_fig() {  # label, args...
  local label=$1; shift
  ( $PY "$PYDIR/fig_$label.py" "$@" --out "$OUT" >"$LOG/$label.out" 2>"$LOG/$label.err"
    echo $? >"$LOG/$label.rc" ) &
  while [ "$(jobs -rp | wc -l)" -ge "$JOBS_MAX" ]; do sleep 0.2; done
}
run_fig eps95_u20_evolution --run "$RUN"
run_fig xt_pframe_MD --run "$RUN" --front
run_fig evolution2D --run "$RUN" --times 0.3 0.9 1.5
run_fig Stream+profile --run "$RUN" --time 1.5
run_fig eq_ratio --runs "$RUN" "$RUN" --labels "first" "second"
run_fig compareXT --runs "$RUN" "$RUN"
run_fig diffratio_compare --runs "$RUN" "$RUN"
run_fig deffeps_compare --runs "$RUN" "$RUN"
run_fig diff_eps_compareMD --runs "$RUN" "$RUN"
run_fig appendall --runs "$RUN" "$RUN" --displacement 30
run_fig MDlocal_trelax --runs "$RUN" "$RUN"
run_fig timeshockrelaxcompare --runs "$RUN" "$RUN" --cooling "${COOL[@]}"
run_fig instability --runs "$RUN" "$RUN"
run_fig Hugoniot --csv "$CSV" --theory-points 12
run_fig Hugoniot_withrayleigh --csv "$CSV" --theory-points 12
run_fig SimsVelocityvsUp --csv "$CSV" --theory-points 12
run_fig fraction_activated_energy --points 10
run_fig hydro_compare --runs "$RUN" "$HYDRO" "$HYDRO" --labels MD Euler Euler --times 0.5 1.5
# paper/BEYOND.md's figures from the committed reduced results (three files, not one per label)
run_fig beyond --paper "$HERE/../../paper/results" --beyond "$HERE/../../paper/results-beyond"
wait
for rcfile in "$LOG"/*.rc; do
  label=$(basename "$rcfile" .rc)
  if [ "$(cat "$rcfile")" != 0 ]; then
    note "FAIL: fig_$label.py exited with $(cat "$rcfile"):"; tail -n 20 "$LOG/$label.err" >&2
    fail=1
  fi
done

LABELS="eps95_u20_evolution xt_pframe_MD evolution2D Stream+profile eq_ratio compareXT diffratio_compare
deffeps_compare diff_eps_compareMD appendall MDlocal_trelax timeshockrelaxcompare instability Hugoniot
Hugoniot_withrayleigh SimsVelocityvsUp fraction_activated_energy hydro_compare"
check_outputs() {  # dir, labels...
  local dir=$1; shift
  for label in "$@"; do
    for ext in png pdf; do
      if [ ! -s "$dir/$label.$ext" ]; then
        note "FAIL: $dir/$label.$ext is missing or empty"
        fail=1
      fi
    done
  done
}
# shellcheck disable=SC2086
check_outputs "$OUT" $LABELS beyond_width beyond_mechanism beyond_pressure

# The theory figures through the Python module (hardshock.theory, when built) and through the
# binary (HARDSHOCK_THEORY=binary: a `hardshock theory` process per point) are the same bytes.
if (cd "$PYDIR" && $PY -c 'import hardshock_plots.common as C; assert C.theory_module()') 2>/dev/null; then
  OUTB="$TMP/figures_binary"
  mkdir -p "$OUTB"
  for spec in "Hugoniot --csv $CSV --theory-points 12" "SimsVelocityvsUp --csv $CSV --theory-points 12" \
      "Hugoniot_withrayleigh --csv $CSV --theory-points 12" "fraction_activated_energy --points 10" \
      "eps95_u20_evolution --run $RUN"; do
    # shellcheck disable=SC2086
    set -- $spec
    label=$1; shift
    HARDSHOCK_THEORY=binary $PY "$PYDIR/fig_$label.py" "$@" --out "$OUTB" >/dev/null 2>"$LOG/$label.binary.err"
    if ! cmp -s "$OUT/$label.png" "$OUTB/$label.png"; then
      note "FAIL: $label.png differs between hardshock.theory and the binary's theory"; fail=1
    fi
  done
else
  note "the Python module is not built (make python): theory figures only through the binary"
fi

# every fig_*.py is exercised
for f in "$PYDIR"/fig_*.py; do
  l=$(basename "$f" .py); l=${l#fig_}
  case " $(echo $LABELS) beyond " in *" $l "*) ;; *) note "FAIL: $f is not exercised by this test"; fail=1 ;; esac
done

# ---------------------------------------------------------------- make_figures.py
M="$TMP/manifest.json"
cat >"$M" <<EOF
{
  "out": "figures_manifest",
  "figures": {
    "diff_eps_compareMD": {"runs": ["run", "does_not_exist", "run"], "labels": ["a", "b", "c"]},
    "evolution2D": ["run"],
    "Hugoniot": {"csv": "sweep.csv", "theory-points": 8, "no-labels": true},
    "xt_pframe_MD": {"run": "missing_run"}
  }
}
EOF
if ! $PY "$PYDIR/make_figures.py" "$M" --binary "$HS" >"$LOG/make_figures.out" 2>"$LOG/make_figures.err"; then
  note "FAIL: make_figures.py:"; tail -n 20 "$LOG/make_figures.err" >&2
  fail=1
fi
check_outputs "$TMP/figures_manifest" diff_eps_compareMD evolution2D Hugoniot
if [ -e "$TMP/figures_manifest/xt_pframe_MD.png" ]; then
  note "FAIL: make_figures.py drew a figure whose run is missing"; fail=1
fi
if ! grep -q "xt_pframe_MD: skipped" "$LOG/make_figures.err"; then
  note "FAIL: make_figures.py did not report the skipped figure"; fail=1
fi
if $PY "$PYDIR/make_figures.py" "$M" --strict --only xt_pframe_MD >/dev/null 2>&1; then
  note "FAIL: make_figures.py --strict accepted a skipped figure"; fail=1
fi

# a figure with all inputs missing writes nothing and exits 3
$PY "$PYDIR/fig_MDlocal_trelax.py" --runs "$TMP/nope" --out "$TMP/none" >/dev/null 2>&1
rc=$?
if [ $rc -ne 3 ] || [ -e "$TMP/none/MDlocal_trelax.png" ]; then
  note "FAIL: fig_MDlocal_trelax.py on a missing run: exit $rc (expected 3, no output)"; fail=1
fi

if [ $fail -eq 0 ]; then
  note "OK: $(ls "$OUT"/*.png | wc -l) figures (png + pdf) in $OUT"
else
  note "FAILED (logs in $LOG; set KEEP_TMP=1 to keep them)"
fi
exit $fail
