#!/bin/sh
# The soak run: pours and settles 20 000 spheres (data/scenes/soak/spheres_20k.toml) with a
# log row every 500 steps, then checks the log (bench/soak_check.py): memory, the contact
# store and the broad phase's pairs flat once insertion ends, energy bounded.
#   bench/soak.sh [THREADS]          (from the project root; default 2 threads)
# Output in out/soak/spheres_20k/: log.csv, soak.png, the frames and the packing.
set -e
CDEM=${CDEM:-build/release/app/cdem}
THREADS=${1:-2}
OUT=out/soak/spheres_20k
# An interrupted run (Ctrl-C: exit 4) is checked too, on the rows it wrote.
status=0
$CDEM run data/scenes/soak/spheres_20k.toml --threads "$THREADS" --log-every 500 --out "$OUT" --quiet || status=$?
/usr/bin/python3 bench/soak_check.py "$OUT/log.csv" || exit 1
exit $status
