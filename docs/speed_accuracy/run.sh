#!/usr/bin/env bash
# Runs the speed-against-accuracy study (README.md beside this script), from the project
# root: the studies of studies/ with `cdem sweep`, the stability suites with
# `cdem stability`, each into its folder of out/speed_accuracy, then chart.py, which
# measures the errors and writes results.csv, speed_accuracy.png and recommended.md.
#
#   bash docs/speed_accuracy/run.sh                  # every sweep
#   bash docs/speed_accuracy/run.sh dt skin facets   # some: dt stiffness stiffness_cubes
#                                                    #   facets contact limits skin
#   CDEM=path/to/cdem JOBS=1 bash docs/speed_accuracy/run.sh dt
#
# Running it again continues: cdem sweep skips the cases that finished, and a suite whose
# CSV is there is not run again (remove a folder to run it anew).
set -euo pipefail

CDEM=${CDEM:-build/release/app/cdem}
JOBS=${JOBS:-2}
PYTHON=${PYTHON:-/usr/bin/python3}
HERE=docs/speed_accuracy
OUT=out/speed_accuracy

studies_of() {
  case $1 in
    dt) echo dt_sphere_pair dt_cube_face dt_cube_oblique ;;
    stiffness) echo stiffness stiffness_seed_floor ;;
    stiffness_cubes) echo stiffness_cubes stiffness_cubes_gjk ;;
    facets) echo facets_rest_cylinder facets_cost_cylinder facets_rest_ellipsoid facets_cost_ellipsoid ;;
    skin) echo skin ;;
    contact | limits) ;;
    *) echo "run.sh: unknown sweep '$1' (dt stiffness stiffness_cubes facets contact limits skin)" >&2
       return 2 ;;
  esac
}

failed=()
sweep() {
  local rc=0
  echo "== cdem sweep $HERE/studies/$1.toml"
  nice -n 19 "$CDEM" sweep "$HERE/studies/$1.toml" --jobs "$JOBS" --no-charts || rc=$?
  case $rc in
    0) ;;
    3) failed+=("$1") ;;   # a case failed or stopped: the others ran, and chart.py says which
    *) exit "$rc" ;;       # an input error, or interrupted: the same command continues
  esac
}

# The suites write their CSVs at the end: one that is there is a finished suite.
suite() {
  local folder=$1 csv=$2
  shift 2
  if [ -f "$OUT/$folder/$csv" ]; then
    echo "== $OUT/$folder/$csv is there: not run again"
    return
  fi
  echo "== cdem stability $* --out $OUT/$folder"
  nice -n 19 "$CDEM" stability "$@" --out "$OUT/$folder"
}

sweeps=("$@")
[ ${#sweeps[@]} -gt 0 ] || sweeps=(dt stiffness stiffness_cubes facets contact limits skin)
for s in "${sweeps[@]}"; do studies_of "$s" > /dev/null; done

for s in "${sweeps[@]}"; do
  case $s in
    contact) suite stability stability.csv --suite comfortable ;;
    limits) suite limits limits.csv --suite limits --jobs "$JOBS" ;;
    *) for study in $(studies_of "$s"); do sweep "$study"; done ;;
  esac
done

nice -n 19 "$PYTHON" "$HERE/chart.py" --cdem "$CDEM" --only "$(IFS=,; echo "${sweeps[*]}")"
if [ ${#failed[@]} -gt 0 ]; then
  echo "cases failed or stopped in: ${failed[*]} (see above; chart.py measured what finished)" >&2
  exit 3
fi
