#!/usr/bin/env bash
# Convergence of the 1D observables (issue 15, sec. 1; paper/BEYOND.md section 2): the paper's
# u_p/u* = 2, eps = 0.95 grid point in its own channel (Ly = 17.25 lambda1) with a box twice as
# long (Lx = 346.8 lambda1, N = 60,000: the far wall out of the picture) and with the sampling
# changed: strips 0.25 and 1 lambda1 wide (0.5 in the paper's runs), samples every 0.025 and
# 0.1 tau1 (0.05). Same seeds as the paper's runs, so the sampling variants see the very same
# dynamics (observing never changes a run) and differ only by the measurement.
#   paper/run_beyond_convergence.sh     (called by paper/run_beyond.sh; HS, ROOT, JOBS as there)
set -euo pipefail
cd "$(dirname "$0")/.."
HS=${HS:-build/bin/hardshock}
ROOT=${ROOT:-runs/beyond}
JOBS=${JOBS:-2}
CKPT=${CKPT:-300}
REAL_C=${REAL_C:-10}
ASPECT=10.052325581395349
log() { printf '[beyond] %s\n' "$*" >&2; }
conv() {  # name [--set ...]
  local d="convergence/$1"
  shift
  if [ -f "$ROOT/$d/summary.json" ] && [ ! -d "$ROOT/$d/checkpoint" ]; then
    log "kept $d"
  elif [ -f "$ROOT/$d/checkpoint/config.toml" ]; then
    log "resume $d"
    "$HS" run --resume "$ROOT/$d" --jobs "$JOBS" --progress=lines >/dev/null
  else
    log "run $d"
    "$HS" run paper/grid_r2.0_eps0.95.toml --out "$ROOT/$d" --skip-if-done --overwrite \
      --jobs "$JOBS" --progress=lines --set run.realizations="$REAL_C" \
      --set run.checkpoint_interval="$CKPT" "$@" >/dev/null
  fi
  if [ ! -f "$ROOT/$d/analysis.json" ] || [ "$ROOT/$d/fields.h5" -nt "$ROOT/$d/analysis.json" ]; then
    "$HS" analyze "$ROOT/$d" >/dev/null
  fi
}
conv reference
conv strip0.25 --set sampling.strip_width=0.25
conv strip1.0 --set sampling.strip_width=1.0
conv interval0.025 --set sampling.interval=0.025
conv interval0.1 --set sampling.interval=0.1
conv lx2 --set system.n=60000 --set system.aspect_ratio="$(/usr/bin/python3 -c "print(repr($ASPECT * 2))")"
