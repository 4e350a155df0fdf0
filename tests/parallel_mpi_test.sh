#!/usr/bin/env bash
# Two MPI ranks give the same files as one process (shock: fields.h5, snapshots.h5; equilibrium:
# the physics of summary.json and observables.h5; cooling: cooling.h5 and observables.h5). Every
# scenario splits its realizations over the ranks through the one driver (scenario/driver.hpp).
set -euo pipefail
HS=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
A="--set system.n=2000 --set run.thermalize=1 --set run.piston_displacement=20 --set run.realizations=3 --set sampling.snapshot_realizations=2"
MPI="mpirun --allow-run-as-root --oversubscribe -np 2"
"$HS" run $A --out "$T/one" >/dev/null
$MPI "$HS" run $A --out "$T/two" >/dev/null
cmp "$T/one/fields.h5" "$T/two/fields.h5"
cmp "$T/one/snapshots.h5" "$T/two/snapshots.h5"
E="--set scenario=equilibrium --set system.n=500 --set system.aspect_ratio=1 --set run.duration=2 --set run.realizations=3 --set observe.list=pair_correlation,velocity_distribution"
"$HS" run $E --out "$T/eq1" >/dev/null
$MPI "$HS" run $E --out "$T/eq2" >/dev/null
cmp "$T/eq1/observables.h5" "$T/eq2/observables.h5"
for k in collisions compressibility collision_frequency_ratio velocity_kurtosis temperature \
  pair_correlation_contact velocity_distribution_a2; do
  a=$(grep "\"$k\":" "$T/eq1/summary.json"); b=$(grep "\"$k\":" "$T/eq2/summary.json")
  [ "$a" = "$b" ] || { echo "equilibrium $k differs: $a vs $b"; exit 1; }
done
C="--set scenario=cooling --set system.n=400 --set system.packing_fraction=0.1 --set collision.restitution=0.9 --set run.thermalize=1 --set run.duration=4 --set run.realizations=3"
"$HS" run $C --out "$T/co1" >/dev/null
$MPI "$HS" run $C --out "$T/co2" >/dev/null
cmp "$T/co1/cooling.h5" "$T/co2/cooling.h5"
cmp "$T/co1/observables.h5" "$T/co2/observables.h5"
[ ! -e "$T/co2/.rank0" ] && [ ! -e "$T/co2/.rank1" ] || { echo "cooling: rank parts left behind"; exit 1; }
echo "mpi: 2 ranks = 1 process"
