#!/usr/bin/env bash
# Reproduces the paper: runs every experiment of paper/*.toml (reusing finished runs whose
# resolved config is unchanged), analyzes them, draws every figure, writes the reduced results
# paper/results/ (`hardshock reduce`) and from them paper/REPORT.md.
#   paper/run_paper.sh          quick mode: the paper's physics (N = 30,000, same parameters),
#                               2 realizations for the headline, 4 per cooling run, 1 for every
#                               other run (137 s on 2 cores, fffe626)
#   FULL=1 paper/run_paper.sh   the paper's 50-realization ensembles
# The shock runs' realizations share one pool of JOBS threads (`hardshock batch`); the outputs
# do not depend on JOBS, so it only changes the wall time.
set -euo pipefail
cd "$(dirname "$0")/.."
HS=${HS:-build/bin/hardshock}
ROOT=runs/paper  # paper/figures.json points here
RESULTS=${RESULTS:-paper/results}  # the reduced results, committed
FIGS=${FIGS:-paper/figures}
JOBS=${JOBS:-2}
FULL=${FULL:-0}
UPS=1,2,3,5,10,15,20,25,30  # the sweeps' piston speeds (u_rms1)
# Checkpoint cadence (wall seconds) of the cooling runs: on by default in FULL mode, so
# a killed `make paper FULL=1` resumes each unfinished run from its checkpoint when rerun.
if [ "$FULL" = 1 ]; then CKPT=${CKPT:-300}; else CKPT=${CKPT:-0}; fi
PY=/usr/bin/python3
# The runs of one gas share each realization's thermalized state (src/scenario/thermal_cache.hpp:
# the outputs are byte-identical without it); 1.3 MB per realization, removed at the end.
THERMAL=$ROOT/.thermal-cache
mkdir -p "$ROOT" "$FIGS"
log() { printf '[paper] %s\n' "$*" >&2; }
# realizations: the paper's 50 in FULL mode, else the quick count given.
real() { if [ "$FULL" = 1 ]; then echo 50; else echo "$1"; fi; }

# Every shock run and every sweep point in one batch (`hardshock batch`, src/cli/batch_command.cpp):
# runs that differ only in where they end and what they observe share their trajectories (the
# grid runs at eps 0.95 and 0.90 with the Hugoniot and D(u_p) points at the same u_p; the
# headline with grid_r2.0_eps0.95 and eq_ratio_up20_us10), each writing what it writes alone,
# and the realizations of all runs share one pool of JOBS threads. Finished runs of the same
# config are kept; a batch keeps no checkpoints (a killed one, rerun, redoes the unfinished runs).
SHOCKS=(headline)
PLAN=$ROOT/.plan
{
  echo "paper/headline.toml --set run.realizations=$(real 2) --out $ROOT/headline"
  for pair in "10 5" "20 10" "40 20"; do
    set -- $pair
    SHOCKS+=("eq_ratio_up$1_us$2")
    echo "paper/eq_ratio_up$1_us$2.toml --set run.realizations=$(real 1) --out $ROOT/eq_ratio_up$1_us$2"
  done
  for r in 1.0 1.5 2.0 2.5 3.0; do
    for e in 0.80 0.90 0.95; do
      SHOCKS+=("grid_r${r}_eps${e}")
      echo "paper/grid_r${r}_eps${e}.toml --set run.realizations=$(real 1) --out $ROOT/grid_r${r}_eps${e}"
    done
  done
  # Hugoniot (eps = 0.95) and D(u_p) (eps = 0.90): u_p/u* from 0.1 to 3 with u* = 10; each point
  # as `hardshock sweep --vary piston.speed=...` resolves it (the sweeps below find them done).
  for sw in hugoniot velocity; do
    for up in ${UPS//,/ }; do
      echo "paper/$sw.toml --set run.realizations=$(real 1) --set piston.speed=$up --set scenario=shock --out $ROOT/$sw/piston.speed=$up"
    done
  done
} >"$PLAN"
for name in "${SHOCKS[@]}"; do  # an older script checkpointed shock runs; a batch keeps none
  if [ -d "$ROOT/$name/checkpoint" ]; then
    log "$name: the checkpoint of an older unfinished run is dropped (the batch makes it anew)"
    rm -rf "${ROOT:?}/$name/checkpoint"
  fi
done
log "batch: ${#SHOCKS[@]} shock runs and the sweep points"
"$HS" batch "$PLAN" --overwrite --jobs "$JOBS" --progress=lines --thermal-cache "$THERMAL" >/dev/null
rm -f "$PLAN"
for name in "${SHOCKS[@]}"; do
  d=$ROOT/$name
  if [ ! -f "$d/analysis.json" ] || [ "$d/fields.h5" -nt "$d/analysis.json" ] || [ "$HS" -nt "$d/analysis.json" ]; then
    log "analyze $name"
    "$HS" analyze "$d" >/dev/null
  fi
done
sweep() {  # the points are done above; an unchanged sweep.csv keeps its time (figures are kept)
  local csv="$ROOT/$1/sweep.csv" prev="$ROOT/$1/.sweep.csv.prev"
  log "sweep $1"
  if [ -f "$csv" ]; then cp -p "$csv" "$prev"; fi
  "$HS" sweep "paper/$1.toml" --overwrite --vary piston.speed=$UPS --set run.realizations="$(real 1)" \
    --out "$ROOT/$1" --jobs "$JOBS" --thermal-cache "$THERMAL" >/dev/null
  if [ -f "$prev" ] && cmp -s "$csv" "$prev"; then touch -r "$prev" "$csv"; fi
  rm -f "$prev"
}
for sw in hugoniot velocity; do sweep "$sw"; done
rm -rf "$THERMAL"  # every shock run is done
# Homogeneous cooling: tau_clust at eta 0.05-0.25 for each eps (N = 10,000; about a second each).
# (The config text is read whole before grep: `HS config | grep -q` under pipefail failed at
# random, as grep's early exit could kill the writer with SIGPIPE, and a FULL run skipped cooling.)
if grep -Eq '^# what to simulate.*Allowed: one of .*\bcooling\b' <<<"$("$HS" config)"; then
  cool() {
    log "cooling eta=$1 eps=$2"
    local d="$ROOT/cooling/eta$1_eps$2"
    if [ -f "$d/checkpoint/config.toml" ]; then
      "$HS" run --resume "$d" --jobs "$JOBS" --progress=lines >/dev/null
    else
      "$HS" run paper/cooling.toml --out "$d" --skip-if-done --overwrite --jobs "$JOBS" \
        --progress=lines --set system.packing_fraction=$1 --set collision.restitution=$2 \
        --set run.realizations="$(real 4)" --set run.checkpoint_interval="$CKPT" >/dev/null
    fi
  }
  for eta in 0.05 0.10 0.15 0.20 0.25; do
    for e in 0.80 0.90 0.95; do cool "$eta" "$e"; done
  done
else
  log "cooling scenario not available in this build: skipped"
fi

# The continuum model beside the MD (issue 16, docs/HYDRO.md): Euler and Navier-Stokes on the
# config of four MD runs (eps = 0.95; u_p/u* = 0.2 is the Hugoniot point u_p = 2), a few seconds
# each, analyzed with the MD's detectors and compared with the MD run (`compare --brief`: the
# scalars only). They live under $ROOT/hydro/<case>/<model>/, so the reduce below carries
# compare.json, summary.json and analysis.json into $RESULTS/hydro/ for the report's section
# "Continuum model against MD"; figure hydro_compare draws the headline case.
hydro_case() {  # name md_dir
  local name=$1 md=$2 model d
  if [ ! -f "$md/fields.h5" ]; then log "hydro $name: no MD run $md, skipped"; return 0; fi
  if [ ! -f "$md/analysis.json" ] || [ "$md/fields.h5" -nt "$md/analysis.json" ] ||
    [ "$HS" -nt "$md/analysis.json" ]; then
    "$HS" analyze "$md" >/dev/null  # sweep points are not analyzed above
  fi
  for model in euler navier-stokes; do
    d="$ROOT/hydro/$name/$model"
    log "hydro $name $model"
    # A failure is reported and skipped (the section then says "not measured"), not fatal.
    { "$HS" hydro "$md/config.toml" --set hydro.model="$model" --out "$d" >/dev/null &&
      "$HS" analyze "$d" >/dev/null &&
      "$HS" compare "$md" "$d" --brief --out "$d/compare.json" >/dev/null; } ||
      { log "hydro $name $model failed (see above)"; rm -f "$d/compare.json"; }
  done
}
for c in headline grid_r1.0_eps0.95 grid_r3.0_eps0.95; do hydro_case "$c" "$ROOT/$c"; done
hydro_case hugoniot_up2 "$ROOT/hugoniot/piston.speed=2"

log "figures"
$PY python/make_figures.py paper/figures.json --out "$FIGS" --binary "$HS" || log "some figures were skipped"
# The compact results the report reads (committed: `hardshock report paper/results` regenerates
# paper/REPORT.md byte for byte without any run); the report is made from them.
log "reduce"
rm -rf "$RESULTS.new"
"$HS" reduce "$ROOT" "$RESULTS.new"
rm -rf "$RESULTS"
mv "$RESULTS.new" "$RESULTS"
log "report"
"$HS" report "$RESULTS" --out paper/REPORT.md
# paper/BEYOND.md and its figures read the paper's channel from paper/results too (beside the
# committed paper/results-beyond, paper/run_beyond.sh): new results here make them anew.
if [ "$RESULTS" = paper/results ] && [ -d paper/results-beyond ]; then
  log "beyond report"
  $PY python/beyond_report.py --paper paper/results --beyond paper/results-beyond --binary "$HS" \
    --out paper/BEYOND.md
  MPLBACKEND=Agg $PY python/fig_beyond.py --paper paper/results --beyond paper/results-beyond \
    --out "$FIGS" >/dev/null || log "beyond figures skipped"
fi
log "done: $FIGS, $RESULTS, paper/REPORT.md"
