#!/usr/bin/env bash
# The runs of "Beyond the paper" (issue 15, paper/BEYOND.md): is the instability a property of the
# gas or of the box? Every run is a grid point of the paper (paper/grid_r*_eps*.toml, Lx = 173.4
# lambda1, eta1 = 0.012) changed only by --set, so the Ly = 17.25 lambda1 runs of the paper (50
# realizations, runs/paper) are the first column of the channel-width study:
#   width:  Ly = 34.5 and 69 lambda1 (N = 60,000 and 120,000 at the same eta1 and Lx) for
#           u_p/u* = 1.0, 1.5, 2.0, 3.0 and eps = 0.80, 0.95
#   controls at u_p/u* = 2.0: eps = 1 (elastic, nothing relaxes; x_p = 100 lambda1 so that its
#           front, D = 1.5 u_p, stays clear of the far wall) and a quasi-1D channel Ly = 2.0
#           lambda1 (N = 3,480; no transverse mode of the paper's wavelengths fits)
#   pressure: the Hugoniot sweep (paper/hugoniot.toml) with the virial_pressure observable
#   upstream noise: u_p/u* = 2, eps 0.80 and 0.95 in the paper's channel with upstream_noise
#   convergence: u_p/u* = 2, eps = 0.95 in the paper's channel with a box twice as long (Lx =
#           346.8 lambda1, N = 60,000: the far wall out of the picture), strips 0.25 and 1
#           lambda1 wide (0.5 in the paper's runs), samples every 0.025 and 0.1 tau1 (0.05); the
#           paper's seeds, so the sampling variants see the same dynamics as the reference
# The width and control runs carry the vorticity observable (observe/vorticity.hpp).
#   paper/run_beyond.sh            the whole study (what it costs: README, "Beyond the paper")
#   REAL_34=4 REAL_69=2 paper/run_beyond.sh   fewer realizations (a quick look)
#   ONLY='ly34.5/*' paper/run_beyond.sh  only the runs whose directory matches the glob: their
#           reduced results replace the same directories of paper/results-beyond, the rest stay
# Checkpoints every CKPT wall seconds: a killed run resumes from its checkpoint when rerun. A
# finished run (summary.json, no checkpoint) is kept whatever its realization count: delete its
# directory to redo it. At the end the reduced results (`hardshock reduce` into
# paper/results-beyond, committed), paper/BEYOND.md (python/beyond_report.py, from them and
# paper/results) and the figures paper/figures/beyond_*.png (python/fig_beyond.py).
set -euo pipefail
cd "$(dirname "$0")/.."
HS=${HS:-build/bin/hardshock}
ROOT=${ROOT:-runs/beyond}
JOBS=${JOBS:-2}
CKPT=${CKPT:-300}
REAL_17=${REAL_17:-20}  # the controls at Ly = 17.25 (and 2.0)
REAL_34=${REAL_34:-20}
REAL_69=${REAL_69:-6}  # the widest: fewer, their error bars say so
REAL_P=${REAL_P:-4}    # the pressure sweep, per point
REAL_U=${REAL_U:-40}   # the upstream-noise runs (correlations across realizations)
REAL_C=${REAL_C:-10}   # the convergence runs
ASPECT=10.052325581395349  # the paper's Lx/Ly at N = 30,000 (system.aspect_ratio's default)
ONLY=${ONLY:-*}          # a glob over the run directories below ROOT: the runs to make
log() { printf '[beyond] %s\n' "$*" >&2; }
mkdir -p "$ROOT"

run() {  # dir toml realizations [--set ...]; OBS = the observables (default vorticity)
  local d=$1 toml=$2 n=$3
  shift 3
  # shellcheck disable=SC2053  # ONLY is a glob
  [[ $d == $ONLY ]] || return 0
  if [ -f "$ROOT/$d/summary.json" ] && [ ! -d "$ROOT/$d/checkpoint" ]; then
    log "kept $d"
  elif [ -f "$ROOT/$d/checkpoint/config.toml" ]; then
    log "resume $d"
    "$HS" run --resume "$ROOT/$d" --jobs "$JOBS" --progress=lines >/dev/null
  else
    log "run $d"
    "$HS" run "paper/$toml" --out "$ROOT/$d" --skip-if-done --overwrite --jobs "$JOBS" \
      --progress=lines --set run.realizations="$n" --set run.checkpoint_interval="$CKPT" \
      --set observe.list="${OBS:-vorticity}" "$@" >/dev/null
  fi
  if [ ! -f "$ROOT/$d/analysis.json" ] || [ "$ROOT/$d/fields.h5" -nt "$ROOT/$d/analysis.json" ] ||
    [ "$HS" -nt "$ROOT/$d/analysis.json" ]; then
    "$HS" analyze "$ROOT/$d" >/dev/null
  fi
}
# Lx stays the paper's when N and Ly grow by k and Lx/Ly shrinks by k (Lx Ly = N / n1).
aspect() { /usr/bin/python3 -c "print(repr($ASPECT * 30000 / $1))"; }

# Controls first (cheap), then the channel widths, narrowest first. The paper's own width is
# run again at u_p/u* = 2 for the vorticity observable, beside the controls.
for e in 0.80 0.95; do
  run "ly17.25/grid_r2.0_eps$e" "grid_r2.0_eps$e.toml" "$REAL_17"
done
run control/elastic_r2.0_xp100 grid_r2.0_eps0.95.toml "$REAL_17" --set collision.restitution=1.0 \
  --set run.piston_displacement=100.0 --set observe.vorticity.depth=0
run control/elastic_r2.0_xp100_ly34.5 grid_r2.0_eps0.95.toml "$REAL_34" \
  --set collision.restitution=1.0 --set run.piston_displacement=100.0 \
  --set observe.vorticity.depth=0 --set system.n=60000 --set system.aspect_ratio="$(aspect 60000)"
run control/quasi1d_r2.0_eps0.95 grid_r2.0_eps0.95.toml "$REAL_17" --set system.n=3480 \
  --set system.aspect_ratio="$(aspect 3480)"
run control/quasi1d_r2.0_eps0.80 grid_r2.0_eps0.80.toml "$REAL_17" --set system.n=3480 \
  --set system.aspect_ratio="$(aspect 3480)"
if [[ pressure/hugoniot == $ONLY ]] && [ ! -f "$ROOT/pressure/hugoniot/sweep.csv" ]; then
  log "sweep pressure/hugoniot"
  "$HS" sweep paper/hugoniot.toml --overwrite --vary piston.speed=1,2,3,5,10,15,20,25,30 \
    --set run.realizations="$REAL_P" --set observe.list=virial_pressure \
    --out "$ROOT/pressure/hugoniot" --jobs "$JOBS" >/dev/null
fi
# The widths; at Ly = 69 the points that decide the questions first (u_p/u* = 2 and 1).
for r in 1.0 1.5 2.0 3.0; do
  for e in 0.80 0.95; do
    run "ly34.5/grid_r${r}_eps${e}" "grid_r${r}_eps${e}.toml" "$REAL_34" --set system.n=60000 \
      --set system.aspect_ratio="$(aspect 60000)"
  done
done
for p in "2.0 0.80" "1.0 0.80" "2.0 0.95" "1.0 0.95" "3.0 0.80" "3.0 0.95" "1.5 0.80" "1.5 0.95"; do
  set -- $p
  run "ly69/grid_r$1_eps$2" "grid_r$1_eps$2.toml" "$REAL_69" --set system.n=120000 \
    --set system.aspect_ratio="$(aspect 120000)"
done
for e in 0.80 0.95; do
  OBS=upstream_noise run "upstream/grid_r2.0_eps$e" "grid_r2.0_eps$e.toml" "$REAL_U"
done
conv() { local name=$1; shift; OBS=default run "convergence/$name" grid_r2.0_eps0.95.toml "$REAL_C" "$@"; }
conv reference
conv strip0.25 --set sampling.strip_width=0.25
conv strip1.0 --set sampling.strip_width=1.0
conv interval0.025 --set sampling.interval=0.025
conv interval0.1 --set sampling.interval=0.1
conv lx2 --set system.n=60000 --set system.aspect_ratio="$(/usr/bin/python3 -c "print(repr($ASPECT * 2))")"
RESULTS=${RESULTS:-paper/results-beyond}
log "reduce"
rm -rf "$RESULTS.new"
"$HS" reduce "$ROOT" "$RESULTS.new" >/dev/null
if [ "$ONLY" = '*' ]; then
  rm -rf "$RESULTS"
  mv "$RESULTS.new" "$RESULTS"
else  # replace only the runs made now
  (cd "$RESULTS.new" && find . -name summary.json -printf '%h\n') | while read -r d; do
    d=${d#./}
    # shellcheck disable=SC2053
    [[ $d == $ONLY ]] || continue
    log "replace $RESULTS/$d"
    rm -rf "${RESULTS:?}/$d"
    mkdir -p "$(dirname "$RESULTS/$d")"
    mv "$RESULTS.new/$d" "$RESULTS/$d"
  done
  rm -rf "$RESULTS.new"
fi
log "report"
/usr/bin/python3 python/beyond_report.py --paper paper/results --beyond "$RESULTS" --binary "$HS" \
  --out paper/BEYOND.md
MPLBACKEND=Agg /usr/bin/python3 python/fig_beyond.py --paper paper/results --beyond "$RESULTS" \
  --out paper/figures || log "figures skipped"
log "done: $ROOT, $RESULTS, paper/BEYOND.md"
