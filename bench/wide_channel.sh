#!/bin/sh
# The wide channel's cost against the headline's (issue 18, item 4b), with the host's memory
# latency beside each pair.
#
#   bench/wide_channel.sh [PAIRS] [CPU]      (make bench-wide PAIRS=5 BENCH_CPU=1)
#
# One pair is a headline realization (paper/headline.toml, 30,000 disks, Ly = 17 lambda1) and the
# wide channel (the same with N = 120,000 and aspect ratio 2.5125, Ly = 69 lambda1: 4.0x the
# collisions), whole process, one after the other, pinned to CPU (default 1) when taskset is
# there. Before and after each pair, `bench_engine --memory` measures one dependent load through
# 16 and 64 MiB. Prints a line per pair and the medians. What to read off it:
#   - the ratio comes near 4 (linear cost) only while the last-level cache serves the wide
#     channel's hot state (about 15 MB): then 16 MiB reads well below 64 MiB (4.4-4.6x on
#     2026-12-24; 5.42x in the pairs of 2026-12-25 where the cache served part of it);
#   - where 16 MiB costs as much as 64 MiB (this VM's neighbours hold the cache), the wide channel
#     runs from DRAM beyond the 1 MiB L2 while most of the headline's position records still fit
#     there: medians of 5.9-6.9x on this machine, single pairs 4.35-7.92x (README, "Measured").
# The wide channel is the one issue 18 names (aspect ratio 2.5125 as given there, Ly = 69
# lambda1).
# The medians are of the pairs' own ratios. Needs build/bin/hardshock and bench_engine (make
# build); writes only to a temporary directory, removed at the end.
set -eu
if [ $# -gt 2 ]; then
  echo "wide_channel.sh: $# arguments given: allowed at most 2 (PAIRS, CPU)" >&2
  exit 2
fi
PAIRS=${1:-5}
CPU=${2:-1}
case $PAIRS in '' | *[!0-9]* | 0* | ?????*)
  echo "wide_channel.sh: PAIRS = '$PAIRS' is out of range: allowed 1-9999" >&2
  exit 2
  ;;
esac
PIN=""
if command -v taskset >/dev/null 2>&1; then
  allowed=$(taskset -pc $$ | sed 's/.*: *//')
  case $CPU in '' | *[!0-9]* | ????*) ok=no ;; *) ok=yes ;; esac
  if [ $ok = no ] || ! taskset -c "$CPU" true 2>/dev/null; then
    echo "wide_channel.sh: CPU (BENCH_CPU) = '$CPU' is out of range: allowed $allowed" >&2
    exit 2
  fi
  PIN="taskset -c $CPU"
fi
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$ROOT/build/bin/hardshock
BENCH=$ROOT/build/bin/bench_engine
for b in "$BIN" "$BENCH"; do
  [ -x "$b" ] || { echo "wide_channel.sh: $b is missing (make build)" >&2; exit 2; }
done
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
trap 'exit 130' INT
trap 'exit 143' TERM HUP

# "X Y": the 16 and 64 MiB latencies (ns) of one probe.
probe() {
  out=$($PIN "$BENCH" --memory) || exit 1
  v=$(printf '%s\n' "$out" | sed -n 's/.*16 MiB \([0-9]*\) ns; 64 MiB \([0-9]*\) ns.*/\1 \2/p')
  if [ -z "$v" ]; then
    echo "wide_channel.sh: bench_engine --memory printed no 16 and 64 MiB latencies" >&2
    exit 1
  fi
  echo "$v"
}
# Wall seconds of one realization; the arguments are added to the headline's.
realization() {
  rm -rf "$TMP/out"
  t0=$(date +%s.%N)
  $PIN "$BIN" run "$ROOT/paper/headline.toml" --set run.realizations=1 "$@" --out "$TMP/out" \
    >/dev/null 2>"$TMP/err" || {
    echo "wide_channel.sh: this realization failed: hardshock run $*" >&2
    cat "$TMP/err" >&2
    exit 1
  }
  t1=$(date +%s.%N)
  echo "$t0 $t1" | awk '{printf "%.2f", $2 - $1}'
}

echo "$("$BIN" --version 2>/dev/null | head -n 1), ${PIN:-not pinned}, $PAIRS pair(s)"
echo "pair  16/64 MiB ns before  headline s  wide s  ratio  16/64 MiB ns after"
: >"$TMP/rows"
p=1
while [ "$p" -le "$PAIRS" ]; do
  before=$(probe)
  head=$(realization)
  wide=$(realization --set system.n=120000 --set system.aspect_ratio=2.5125)
  after=$(probe)
  ratio=$(echo "$head $wide" | awk '{printf "%.2f", $2 / $1}')
  echo "$p $before $head $wide $ratio $after" | awk \
    '{printf "%4d  %9s/%-9s  %10s  %6s  %5s  %11s/%s\n", $1, $2, $3, $4, $5, $6, $7, $8}'
  echo "$head $wide $ratio" >>"$TMP/rows"
  p=$((p + 1))
done
# Medians, column by column.
median() {
  sort -n | awk '{v[NR] = $1}
    END {printf "%.2f", NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'
}
col() { cut -d' ' -f"$1" "$TMP/rows" | median; }
echo "median: headline $(col 1) s, wide $(col 2) s, ratio $(col 3) (goal of issue 18: at most 4.5)"
