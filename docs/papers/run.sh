#!/bin/sh
# Runs the reproduction studies of data/scenes/papers/studies with `cdem sweep` and keeps
# each case's analysis in docs/papers/NAME/, NAME being its scene in data/scenes/papers:
#   docs/papers/run.sh [STUDY ...]   (from the project root; default: all three, in this order)
# Runs, packings and the studies' results.csv, summary.csv and charts go to
# out/papers/STUDY/; calling it again continues what did not finish (docs/sweeps.md).
# docs/papers/summarize.py then makes the tables and charts of docs/papers.md.
set -e
CDEM=${CDEM:-build/release/app/cdem}
JOBS=${JOBS:-2}
for study in ${@:-zhao_friction zhao_shape seelen_shapes}; do
  echo "== $study"
  # A case that stops (exit 3) is analysed at its last good state and the others go on;
  # its status in results.csv says what happened.
  "$CDEM" sweep "data/scenes/papers/studies/$study.toml" --out "out/papers/$study" --jobs "$JOBS" ||
    echo "== $study: not every case finished"
  for dir in out/papers/"$study"/runs/*; do
    [ -f "$dir/analysis/analysis.json" ] || continue
    # zhao_tetra__mu=0.3 -> zhao_tetra_mu0.3, seelen__shape=cuboid_1 -> seelen_cuboid_1.
    name=$(basename "$dir" | sed -e 's/__shape=/_/' -e 's/__\([a-z]*\)=/_\1/' -e 's/^seelen_spheres$/spheres/')
    mkdir -p "docs/papers/$name"
    cp "$dir"/analysis/*.json "$dir"/analysis/*.csv "docs/papers/$name/"
    cp "$dir"/analysis/*.png "docs/papers/$name/" 2>/dev/null || true
    cp "$dir/report.json" "docs/papers/$name/run_report.json"
    # The commit of the sources the run was made from (its contact law), for the table.
    git describe --always --dirty --abbrev=7 > "docs/papers/$name/made_with.txt" 2>/dev/null || true
  done
done
