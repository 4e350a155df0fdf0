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
#   - the ratio is near 4 (linear cost) only while the wide channel's state (about 23 MB)
#     is served by the last-level cache: then 16 MiB reads well below 64 MiB;
#   - where 16 MiB costs as much as 64 MiB (this VM's neighbours hold the cache), the wide channel
#     runs from DRAM beyond the 1 MiB L2 while most of the headline's position records still fit
#     there, and the ratio is 5.5-6.5 on this machine (README, "Measured").
# The medians are of the pairs' own ratios. Needs build/bin/hardshock and bench_engine (make
# build); writes only to a temporary directory, removed at the end.
set -eu
PAIRS=${1:-5}
CPU=${2:-1}
case $PAIRS in '' | *[!0-9]* | 0)
  echo "wide_channel.sh: PAIRS = '$PAIRS' is not allowed (a whole number >= 1)" >&2
  exit 2
  ;;
esac
case $CPU in '' | *[!0-9]*)
  echo "wide_channel.sh: CPU = '$CPU' is not allowed (a processor number, 0-$(($(nproc) - 1)))" >&2
  exit 2
  ;;
esac
if [ "$CPU" -ge "$(nproc)" ]; then
  echo "wide_channel.sh: CPU = $CPU is not allowed (a processor number, 0-$(($(nproc) - 1)))" >&2
  exit 2
fi
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=$ROOT/build/bin/hardshock
BENCH=$ROOT/build/bin/bench_engine
for b in "$BIN" "$BENCH"; do
  [ -x "$b" ] || { echo "wide_channel.sh: $b is missing (make build)" >&2; exit 2; }
done
PIN=""
command -v taskset >/dev/null 2>&1 && PIN="taskset -c $CPU"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# "16 MiB X ns; 64 MiB Y ns" of one probe.
probe() {
  $PIN "$BENCH" --memory | sed -n 's/.*16 MiB \([0-9]*\) ns; 64 MiB \([0-9]*\) ns.*/\1 \2/p'
}
# Wall seconds of one realization; the arguments are added to the headline's.
realization() {
  rm -rf "$TMP/out"
  t0=$(date +%s.%N)
  $PIN "$BIN" run "$ROOT/paper/headline.toml" --set run.realizations=1 "$@" --out "$TMP/out" \
    >/dev/null 2>"$TMP/err" || { cat "$TMP/err" >&2; exit 1; }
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
    '{printf "%4d  %8s/%-12s  %10s  %6s  %5s  %8s/%s\n", $1, $2, $3, $4, $5, $6, $7, $8}'
  echo "$head $wide $ratio" >>"$TMP/rows"
  p=$((p + 1))
done
# Medians, column by column.
median() {
  sort -g | awk '{v[NR] = $1} END {printf "%.2f", NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'
}
echo "median: headline $(cut -d' ' -f1 "$TMP/rows" | median) s, wide $(cut -d' ' -f2 "$TMP/rows" | median) s," \
  "ratio $(cut -d' ' -f3 "$TMP/rows" | median) (goal of issue 18: at most 4.5)"
