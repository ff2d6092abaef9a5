#!/bin/sh
# Runs the reproduction scenes of data/scenes/papers and analyses each packing:
#   docs/papers/run.sh [NAME ...]     (from the project root; default: all, in this order)
# ParaView series and packings go to out/papers/NAME/; the analysis (JSON, CSV, PNG) and
# the run's report to docs/papers/NAME/. docs/papers/summarize.py then makes the tables
# and charts of docs/papers.md.
set -e
CDEM=${CDEM:-build/release/app/cdem}
THREADS=${THREADS:-2}
ALL="zhao_tetra_mu0.3 zhao_tetra_mu0 zhao_tetra_mu0.7 zhao_tetra_mu0.1 zhao_tetra_mu0.5
zhao_tetra_mu0.2 spheres seelen_cuboid_1 seelen_cuboid_0.5 seelen_cuboid_2
seelen_cylinder_0.9 seelen_cylinder_0.5 seelen_cylinder_2 seelen_ellipsoid_0.6
seelen_ellipsoid_1.8 seelen_ellipsoid_0.4 seelen_ellipsoid_3 seelen_sand zhao_tetra_e0.5
zhao_tetra_h0.5 zhao_tetra_e1 seelen_woodchips zhao_tetra_h2"
for name in ${@:-$ALL}; do
  echo "== $name"
  # A run that stops (exit 3) still leaves its last good state; analyse it and go on, the
  # report's status says what happened.
  $CDEM run "data/scenes/papers/$name.toml" --threads "$THREADS" --quiet || echo "== $name: stopped"
  $CDEM analyze "out/papers/$name/packing.toml" --out "docs/papers/$name"
  cp "out/papers/$name/report.json" "docs/papers/$name/run_report.json"
  # The commit of the sources the run was made from (its contact law), for the table.
  git describe --always --dirty --abbrev=7 > "docs/papers/$name/made_with.txt" 2>/dev/null || true
done
