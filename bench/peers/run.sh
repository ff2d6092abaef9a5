#!/usr/bin/env bash
# Runs the peer-code versions of cdem's benchmark scenes (Debian's LIGGGHTS 3.8 for
# spheres_10k, Debian's YADE 2023.02a Polyhedra for cubes_2k and tetra_2k, Debian's
# Bullet 3.24 rigid-body solver for bullet_cubes in the bullet mode) and writes
# one JSON file per run, peers-<code>-<scene>-<threads>t.json, with the particle-steps
# per second to set beside cdem's own run reports. See README.md in this folder.
#
#   bench/peers/run.sh            bounded runs (the default step counts below)
#   bench/peers/run.sh full       the scenes' whole simulated time
#   bench/peers/run.sh bed        YADE and cdem from one and the same poured bed: cdem
#                                 pours the scene to BED_TIME, then YADE runs
#                                 YADE_STEPS from its last frame and cdem CDEM_STEPS
#                                 from its packing; writes bed-<code>-<scene>-<threads>t.json
#   bench/peers/run.sh bullet [--with-cdem]
#                                 Bullet's rigid-body solver (Debian's libbullet-dev) on
#                                 bullet_cubes: cdem writes the scene's initial state, Bullet
#                                 runs BULLET_STEPS from it and `cdem analyze` measures its
#                                 packing; with --with-cdem cdem also runs the scene (1.0 s)
#                                 and is measured the same way, on each process count of
#                                 RANKS. Writes peers-bullet-bullet_cubes-1t.json, and with
#                                 cdem peers-cdem-bullet_cubes-1t.json, ...-2p.json (2
#                                 processes), and prints the ratios
#
# Settings (environment variables; all optional):
#   MODE             bounded | full | bed | bullet (the first argument does the same)
#   STEPS            steps for every run (bounded mode); else the per-code defaults:
#   LIGGGHTS_STEPS   default 20000 (bounded), 160000 = 0.8 s (full)
#   YADE_STEPS       default 5000 (bounded), 480000 = 1.2 s (full)
#   PARTICLES        particle count for every run (for quick checks); else:
#   LIGGGHTS_PARTICLES  default 10000;  YADE_PARTICLES  default 2000
#   YADE_INSERT      once | batches; default once (bounded), batches (full)
#   CODES            default "liggghts yade"
#   YADE_SHAPES      default "cube tetra"
#   THREADS          default "1 2": 2 means mpirun -np 2 for LIGGGHTS, -j2 for YADE
#   THERMO           LIGGGHTS thermo interval and YADE progress interval (default 1000)
#   BED_TIME         bed mode: simulated s of cdem's pour (default 0.8: all five batches
#                    have landed)
#   YADE_STEPS       in bed mode: default 40 (a YADE step of the bed takes seconds)
#   CDEM_STEPS       bed mode: cdem's steps from the bed (default 4000, 10 ms); the bed
#                    is at rest, so a step costs the same early and late
#   BED_DIR          bed mode: where the pours are kept (default out/peers-bed); a pour
#                    already there is reused
#   CDEM             bed and bullet modes: the cdem executable (default build/release/app/cdem)
#   BULLET_STEPS     bullet mode: Bullet's steps of 1e-4 s (default 10000 = 1.0 s)
#   BULLET_WITH_CDEM bullet mode: 1 does what --with-cdem does
#   BULLET_CORE      bullet mode: the core's margins at the wall, the bottom and below the
#                    top, in cdem's mean equivalent diameters d (default 1.612: two cube
#                    edges, 4 mm, over d = 2.481 mm)
#   BULLET_DIR       bullet mode: initial state, packings and analyses (default out/peers-bullet)
#   BULLET_EXE       bullet mode: the peer executable; default the one in build/release if it
#                    is there, else built from bench/peers/bullet into BULLET_DIR/build
#   CDEM_END_TIME    bullet mode with cdem: cdem's simulated s (default the scene's 1.0 s)
#   RANKS            bullet mode with cdem: the process counts cdem runs on, one thread
#                    each (default "1 2"; more than 1 needs a cdem built with MPI)
#   RESULTS_DIR      default ../results next to this script (the JSON files)
#   LOG_DIR          default logs/ next to this script (each run's full output)
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
MODE="${1:-${MODE:-bounded}}"
case "$MODE" in
  bounded|full|bed|bullet) ;;
  -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "${BASH_SOURCE[0]}"; exit 0 ;;
  *) echo "run.sh: unknown mode '$MODE' (bounded, full, bed or bullet)" >&2; exit 2 ;;
esac
BULLET_WITH_CDEM="${BULLET_WITH_CDEM:-0}"
if [ "$MODE" = bullet ] && [ $# -gt 1 ]; then
  case "$2" in
    --with-cdem) BULLET_WITH_CDEM=1 ;;
    *) echo "run.sh: unknown bullet option '$2' (--with-cdem)" >&2; exit 2 ;;
  esac
fi

if [ "$MODE" = bullet ]; then
  BULLET_STEPS="${BULLET_STEPS:-10000}"
  BULLET_CORE="${BULLET_CORE:-1.612}"
  RANKS="${RANKS:-1 2}"
elif [ "$MODE" = bed ]; then
  YADE_STEPS="${YADE_STEPS:-40}"
  CDEM_STEPS="${CDEM_STEPS:-4000}"
  YADE_INSERT=frame
  CODES="${CODES:-yade}"
elif [ "$MODE" = full ]; then
  LIGGGHTS_STEPS="${LIGGGHTS_STEPS:-160000}"
  YADE_STEPS="${YADE_STEPS:-480000}"
  YADE_INSERT="${YADE_INSERT:-batches}"
else
  LIGGGHTS_STEPS="${LIGGGHTS_STEPS:-${STEPS:-20000}}"
  YADE_STEPS="${YADE_STEPS:-${STEPS:-5000}}"
  YADE_INSERT="${YADE_INSERT:-once}"
fi
LIGGGHTS_PARTICLES="${LIGGGHTS_PARTICLES:-${PARTICLES:-10000}}"
YADE_PARTICLES="${YADE_PARTICLES:-${PARTICLES:-2000}}"
CODES="${CODES:-liggghts yade}"
[ "$MODE" != bullet ] || CODES=""  # the bullet mode runs its own pair of codes, below
YADE_SHAPES="${YADE_SHAPES:-cube tetra}"
THREADS="${THREADS:-1 2}"
THERMO="${THERMO:-1000}"
ROOT="$(cd "$HERE/../.." && pwd)"
CDEM="${CDEM:-$ROOT/build/release/app/cdem}"
BED_TIME="${BED_TIME:-0.8}"
BED_DIR="${BED_DIR:-$ROOT/out/peers-bed}"
BULLET_DIR="${BULLET_DIR:-$ROOT/out/peers-bullet}"
[ "$MODE" != bullet ] || BULLET_DIR="$(mkdir -p "$BULLET_DIR" && cd "$BULLET_DIR" && pwd)"
RESULTS_DIR="${RESULTS_DIR:-$HERE/../results}"
LOG_DIR="${LOG_DIR:-$HERE/logs}"
mkdir -p "$RESULTS_DIR" "$LOG_DIR"
RESULTS_DIR="$(cd "$RESULTS_DIR" && pwd)"
LOG_DIR="$(cd "$LOG_DIR" && pwd)"

# ---- the Debian packages --------------------------------------------------------------
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
missing=()
for code in $CODES; do
  case "$code" in
    liggghts|yade) installed "$code" || missing+=("$code") ;;
    *) echo "run.sh: unknown code '$code' (liggghts or yade)" >&2; exit 2 ;;
  esac
done
[ "$MODE" != bullet ] || installed libbullet-dev || missing+=(libbullet-dev)
if [ "${#missing[@]}" -gt 0 ]; then
  as_root=()
  [ "$(id -u)" -eq 0 ] || as_root=(sudo)
  echo "installing ${missing[*]} from Debian"
  "${as_root[@]}" apt-get update
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y --no-install-recommends "${missing[@]}"
fi

# ---- the machine ----------------------------------------------------------------------
CPU_MODEL="$(grep -m1 '^model name' /proc/cpuinfo 2>/dev/null | sed 's/^[^:]*: *//' || true)"
NPROC="$(nproc)"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT

# write_json FILE: the fields come from the environment (R_*).
write_json() {
  python3 - "$1" <<'PY'
import json, os, sys
e = os.environ
doc = {
    "code": e["R_CODE"],
    "version": e["R_VERSION"],
    "package_version": e["R_PACKAGE"],
    "scene": e["R_SCENE"],
    "particles": int(e["R_PARTICLES"]),
    "steps": int(e["R_STEPS"]),
    "threads": int(e["R_THREADS"]),
    "wall_s": float(e["R_WALL"]),
    "particle_steps_per_s": float(e["R_RATE"]),
    "time_step_s": float(e["R_DT"]),
    "simulated_s": float(e["R_DT"]) * int(e["R_STEPS"]),
    "mode": e["R_MODE"],
    "machine": {"cpu": e["R_CPU"], "nproc": int(e["R_NPROC"])},
    "date": e["R_DATE"],
    "command": e["R_COMMAND"],
}
if e.get("R_EXTRA"):
    doc.update(json.loads(e["R_EXTRA"]))
with open(sys.argv[1], "w") as f:
    json.dump(doc, f, indent=2)
    f.write("\n")
PY
}

failures=0

run_liggghts() {
  local threads="$1" scene=spheres_10k
  local name="peers-liggghts-$scene-${threads}t"
  local log="$LOG_DIR/$name.log"
  local cmd=(liggghts -in "$HERE/liggghts/spheres_10k.in" -log none
             -var N "$LIGGGHTS_PARTICLES" -var steps "$LIGGGHTS_STEPS" -var thermo "$THERMO")
  if [ "$threads" -gt 1 ]; then
    local mpi=(mpirun -np "$threads" --bind-to none)
    [ "$(id -u)" -ne 0 ] || mpi+=(--allow-run-as-root)
    cmd=("${mpi[@]}" "${cmd[@]}")
  fi
  echo "== LIGGGHTS $scene, $LIGGGHTS_PARTICLES spheres, $LIGGGHTS_STEPS steps, $threads rank(s)"
  if ! (cd "$WORK" && OMP_NUM_THREADS=1 "${cmd[@]}") >"$log" 2>&1; then
    echo "   failed; see $log"; failures=$((failures + 1)); return
  fi
  # The last "Loop time of T on P procs for S steps with A atoms" is the timed run.
  local loop
  loop="$(grep '^Loop time of' "$log" | tail -n 1)"
  if [ -z "$loop" ]; then
    echo "   no Loop time line; see $log"; failures=$((failures + 1)); return
  fi
  read -r wall steps atoms < <(echo "$loop" |
    sed -E 's/^Loop time of ([^ ]+) on [0-9]+ procs for ([0-9]+) steps with ([0-9]+) atoms.*/\1 \2 \3/')
  R_CODE=liggghts \
  R_VERSION="$(sed -nE 's/^LIGGGHTS \(Version LIGGGHTS-PUBLIC ([^,]+),.*/\1/p' "$log" | head -n 1)" \
  R_PACKAGE="$(dpkg-query -W -f='${Version}' liggghts)" \
  R_SCENE="$scene" R_PARTICLES="$atoms" R_STEPS="$steps" R_THREADS="$threads" R_WALL="$wall" \
  R_RATE="$(python3 -c "print($atoms * $steps / $wall if $wall > 0 else 0.0)")" \
  R_DT=5e-6 R_MODE="$MODE" R_CPU="$CPU_MODEL" R_NPROC="$NPROC" \
  R_DATE="$(date -u +%Y-%m-%dT%H:%M:%SZ)" R_COMMAND="${cmd[*]//"$HERE"/bench/peers}" R_EXTRA="" \
    write_json "$RESULTS_DIR/$name.json"
  echo "   $atoms atoms x $steps steps in $wall s -> $RESULTS_DIR/$name.json"
}

run_yade() {
  local threads="$1" shape="$2" scene
  case "$shape" in cube) scene=cubes_2k ;; tetra) scene=tetra_2k ;;
    *) echo "run.sh: unknown YADE shape '$shape'" >&2; exit 2 ;; esac
  local name="peers-yade-$scene-${threads}t" frame=""
  # The pour runs here, not inside $(...), so that its failure stops the script.
  [ "$MODE" != bed ] || { name="bed-yade-$scene-${threads}t"; bed_pour "$scene"; frame="$(bed_frame "$scene")"; }
  local log="$LOG_DIR/$name.log"
  local cmd=(yade -j "$threads" -n -x "$HERE/yade/polyhedra.py" "$shape" "$YADE_PARTICLES" "$YADE_STEPS")
  echo "== YADE $scene, $YADE_PARTICLES ${shape}s, $YADE_STEPS steps, insertion $YADE_INSERT, $threads thread(s)"
  if ! (cd "$WORK" && PEER_INSERT="$YADE_INSERT" PEER_FRAME="$frame" PEER_PRINT="$THERMO" "${cmd[@]}") >"$log" 2>&1; then
    echo "   failed; see $log"; failures=$((failures + 1)); return
  fi
  local line
  line="$(grep '^PEER_RESULT ' "$log" | tail -n 1 | sed 's/^PEER_RESULT //')"
  if [ -z "$line" ]; then
    echo "   no PEER_RESULT line; see $log"; failures=$((failures + 1)); return
  fi
  local fields
  fields="$(python3 -c '
import json, sys
r = json.loads(sys.argv[1])
print(r["version"], r["particles"], r["steps"], r["threads"], r["wall_s"], r["particle_steps_per_s"], r["time_step_s"])
extra = {k: r[k] for k in ("shape", "insertion", "particle_steps", "placement_wall_s", "lost_particles")}
print(json.dumps(extra))' "$line")"
  local version particles steps used wall rate dt extra
  read -r version particles steps used wall rate dt <<<"$(echo "$fields" | head -n 1)"
  extra="$(echo "$fields" | tail -n 1)"
  R_CODE=yade R_VERSION="$version" R_PACKAGE="$(dpkg-query -W -f='${Version}' yade)" \
  R_SCENE="$scene" R_PARTICLES="$particles" R_STEPS="$steps" R_THREADS="$used" R_WALL="$wall" \
  R_RATE="$rate" R_DT="$dt" R_MODE="$MODE" R_CPU="$CPU_MODEL" R_NPROC="$NPROC" \
  R_DATE="$(date -u +%Y-%m-%dT%H:%M:%SZ)" R_COMMAND="PEER_INSERT=$YADE_INSERT ${cmd[*]//"$HERE"/bench/peers}" \
  R_EXTRA="$extra" \
    write_json "$RESULTS_DIR/$name.json"
  echo "   $particles particles, $steps steps in $wall s -> $RESULTS_DIR/$name.json"
  [ "$MODE" != bed ] || run_cdem_bed "$threads" "$scene"
}

# bed_pour SCENE: cdem pours data/scenes/bench/SCENE.toml to BED_TIME into BED_DIR/SCENE
# (once; a finished pour is reused), on one thread. Its frames hold every surface
# (`surfaces = "full"`, a copy of the scene beside the pour): YADE reads the particles'
# triangles from the last one.
bed_pour() {
  local scene="$1" dir="$BED_DIR/$1" full="$BED_DIR/$1-full-surfaces.toml"
  if [ ! -f "$dir/packing.toml" ] || [ ! -f "$full" ]; then
    echo "== cdem pours $scene to $BED_TIME s for the bed (once; kept in $dir)"
    mkdir -p "$BED_DIR"
    grep -q '^\[output\]' "$ROOT/data/scenes/bench/$scene.toml" ||
      { echo "run.sh: $ROOT/data/scenes/bench/$scene.toml has no [output] table" >&2; exit 1; }
    sed 's/^\[output\]$/[output]\nsurfaces = "full"/' "$ROOT/data/scenes/bench/$scene.toml" >"$full.tmp"
    mv "$full.tmp" "$full"
    "$CDEM" run "$full" --threads 1 --quiet --overwrite \
      --end-time "$BED_TIME" --out "$dir" >"$LOG_DIR/bed-pour-$scene.log" 2>&1 ||
      { rm -f "$full"; echo "   the pour failed; see $LOG_DIR/bed-pour-$scene.log" >&2; exit 1; }
  fi
}

# bed_frame SCENE: the last particles frame of the pour.
bed_frame() {
  ls "$BED_DIR/$1"/particles_*.vtp | sort | tail -n 1
}

# run_cdem_bed THREADS SCENE: cdem runs CDEM_STEPS steps on from the pour's packing.
run_cdem_bed() {
  local threads="$1" scene="$2" name="bed-cdem-$2-${1}t"
  local out="$WORK/$name" log="$LOG_DIR/$name.log"
  # A run from a packing starts its clock at 0 (the packing keeps the springs, not the time).
  local end
  end="$(python3 -c "
import json
r = json.load(open('$BED_DIR/$scene/report.json'))
print(repr($CDEM_STEPS * r['time_step_s']))")"
  local cmd=("$CDEM" run "$BED_DIR/$scene/packing.toml" --threads "$threads" --quiet --end-time "$end" --out "$out" --overwrite)
  echo "== cdem $scene from the same bed, $CDEM_STEPS steps, $threads thread(s)"
  if ! "${cmd[@]}" >"$log" 2>&1; then
    echo "   failed; see $log"; failures=$((failures + 1)); return
  fi
  local fields
  fields="$(python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))
print(r["particles"], r["run_steps"], r["run_wall_s"], r["time_step_s"])
print(json.dumps({"stage_seconds": r["stage_seconds"], "status": r["status"]}))' "$out/report.json")"
  local particles steps wall dt extra
  read -r particles steps wall dt <<<"$(echo "$fields" | head -n 1)"
  extra="$(echo "$fields" | tail -n 1)"
  local shown="${cmd[*]//"$WORK"/TMP}"
  R_CODE=cdem R_VERSION="$(git -C "$ROOT" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)" \
  R_PACKAGE="" R_SCENE="$scene" R_PARTICLES="$particles" R_STEPS="$steps" R_THREADS="$threads" \
  R_WALL="$wall" R_RATE="$(python3 -c "print($particles * $steps / $wall if $wall > 0 else 0.0)")" \
  R_DT="$dt" R_MODE="$MODE" R_CPU="$CPU_MODEL" R_NPROC="$NPROC" \
  R_DATE="$(date -u +%Y-%m-%dT%H:%M:%SZ)" R_COMMAND="${shown//"$ROOT/"/}" R_EXTRA="$extra" \
    write_json "$RESULTS_DIR/$name.json"
  echo "   $particles particles, $steps steps in $wall s -> $RESULTS_DIR/$name.json"
}

# ---- bullet mode ----------------------------------------------------------------------
BULLET_SCENE=bullet_cubes

# rel PATH: PATH relative to the repository, as the JSON files record commands.
rel() { python3 -c 'import os, sys; print(os.path.relpath(sys.argv[1], sys.argv[2]))' "$1" "$ROOT"; }

# find_bullet_exe: sets BULLET_BIN to BULLET_EXE, to the peer built with cdem, or to one
# built here with cmake (incremental: a changed rigid_cubes.cpp is rebuilt).
find_bullet_exe() {
  BULLET_BIN="${BULLET_EXE:-}"
  [ -n "$BULLET_BIN" ] && return
  BULLET_BIN="$ROOT/build/release/bench/peers/bullet/cdem_peer_bullet"
  [ -x "$BULLET_BIN" ] && return
  local dir="$BULLET_DIR/build" log="$LOG_DIR/peers-bullet-build.log"
  echo "== building cdem_peer_bullet in $dir"
  { cmake -S "$HERE/bullet" -B "$dir" -DCMAKE_BUILD_TYPE=Release &&
    cmake --build "$dir"; } >"$log" 2>&1 ||
    { echo "   the build failed; see $log" >&2; exit 1; }
  BULLET_BIN="$dir/cdem_peer_bullet"
}

# bullet_analyze PACKING LOG: `cdem analyze` with the same core for both codes; prints the
# measurement as JSON fields for the result file.
bullet_analyze() {
  local packing="$1" out
  out="$(dirname "$1")/analysis"
  local args=(analyze "$(rel "$packing")" --wall "$BULLET_CORE" --bottom "$BULLET_CORE"
              --top "$BULLET_CORE" --no-plots --out "$(rel "$out")")
  (cd "$ROOT" && "$CDEM" "${args[@]}") >"$2" 2>&1 || return 1
  python3 - "$out/analysis.json" "cdem ${args[*]}" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["summary"]
print(json.dumps({"core_solid_fraction": s["core_solid_fraction"],
                  "core_standard_error": s["core_standard_error"],
                  "core_excludes_diameters": s["core_excludes_diameters"],
                  "overall_solid_fraction": s["overall_solid_fraction"],
                  "bed_top_m": s["bed_top_m"], "mean_diameter_m": s["mean_diameter_m"],
                  "mean_coordination": s["mean_coordination"],
                  "analyze_command": sys.argv[2]}))
PY
}

# merge_json FILE FIELDS: adds the JSON object FIELDS to the result file FILE.
merge_json() {
  python3 - "$1" "$2" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
doc.update(json.loads(sys.argv[2]))
with open(sys.argv[1], "w") as f:
    json.dump(doc, f, indent=2)
    f.write("\n")
PY
}

# run_bullet: the initial state from cdem, Bullet's run from it, and the analysis.
run_bullet() {
  local scene="$BULLET_SCENE" name="peers-bullet-$BULLET_SCENE-1t"
  local init="$BULLET_DIR/initial" log="$LOG_DIR/peers-bullet-$BULLET_SCENE-1t.log"
  find_bullet_exe
  # A run of one step (5 us; the automatic step is 6.8 us) writes the placed cubes, at
  # rest but for that step's fall, as packing.toml.
  echo "== cdem writes the initial state of $scene to $init"
  rm -rf "$init"
  (cd "$ROOT" && "$CDEM" run "data/scenes/bench/$scene.toml" --threads 1 --quiet \
      --end-time 5e-6 --out "$(rel "$init")") >"$LOG_DIR/peers-bullet-initial.log" 2>&1 ||
    { echo "   failed; see $LOG_DIR/peers-bullet-initial.log"; failures=$((failures + 1)); return; }
  local cmd=("$BULLET_BIN" --steps "$BULLET_STEPS" --out "$(rel "$BULLET_DIR/bullet/packing.toml")"
             --json "$(rel "$RESULTS_DIR/$name.json")" "$(rel "$init/packing.toml")")
  echo "== Bullet $scene, $BULLET_STEPS steps of 1e-4 s, 1 thread"
  local rc=0
  (cd "$ROOT" && "${cmd[@]}") >"$log" 2>&1 || rc=$?
  # 3: finished, but some cubes ended outside the vessel (the packing is still written).
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 3 ]; then
    echo "   failed; see $log"; failures=$((failures + 1)); return
  fi
  [ "$rc" -eq 0 ] || { echo "   cubes left the vessel; see $log"; failures=$((failures + 1)); }
  local measured
  measured="$(bullet_analyze "$BULLET_DIR/bullet/packing.toml" "$LOG_DIR/peers-bullet-analyze.log")" ||
    { echo "   cdem analyze failed; see $LOG_DIR/peers-bullet-analyze.log"; failures=$((failures + 1)); return; }
  merge_json "$RESULTS_DIR/$name.json" "$measured"
  python3 - "$RESULTS_DIR/$name.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"   {r['particles']} cubes x {r['steps']} steps: {r['cpu_s']:.1f} s cpu, {r['wall_s']:.1f} s wall, "
      f"{r['particle_steps_per_s']:.3g} particle-steps/s; core solid fraction "
      f"{r['core_solid_fraction']:.4f} +- {r['core_standard_error']:.4f} -> {sys.argv[1]}")
PY
  [ "$BULLET_WITH_CDEM" = 1 ] || return 0
  local ranks ran=()
  for ranks in $RANKS; do run_cdem_bullet "$ranks" && ran+=("$(cdem_result "$ranks")"); done
  [ "${#ran[@]}" -eq 0 ] || bullet_ratios "${ran[@]}"
}

# cdem_result RANKS: cdem's result file on RANKS processes.
cdem_result() {
  if [ "$1" -eq 1 ]; then echo "$RESULTS_DIR/peers-cdem-$BULLET_SCENE-1t.json"
  else echo "$RESULTS_DIR/peers-cdem-$BULLET_SCENE-${1}p.json"; fi
}

# bullet_ratios RESULT...: cdem on each process count against Bullet, from the runs just
# made back to back; a run on several processes also against the first, and whether their
# checkpoints are the same bytes.
bullet_ratios() {
  (cd "$ROOT" && python3 - "$RESULTS_DIR/peers-bullet-$BULLET_SCENE-1t.json" "$@") <<'PY'
import json, sys
b = json.load(open(sys.argv[1]))
runs = [json.load(open(p)) for p in sys.argv[2:]]
first = runs[0]
for c in runs:
    n = c.get("processes", 1)
    line = (f"== cdem on {n} process{'es' if n > 1 else ''} / Bullet on {c['scene']}: cpu {c['cpu_s'] / b['cpu_s']:.2f}, "
            f"wall {c['wall_s'] / b['wall_s']:.2f}; core solid fraction {c['core_solid_fraction']:.4f} "
            f"against {b['core_solid_fraction']:.4f} (difference {c['core_solid_fraction'] - b['core_solid_fraction']:+.4f})")
    if c is not first:
        same = open(c["checkpoint"], "rb").read() == open(first["checkpoint"], "rb").read()
        line += (f"; {first['wall_s'] / c['wall_s']:.2f} times as fast as {first.get('processes', 1)}, "
                 f"checkpoint {'the same bytes' if same else 'DIFFERENT'}")
    print(line)
PY
}

# run_cdem_bullet RANKS: cdem runs the same scene for its whole time on RANKS processes of
# one thread and is measured the same way.
run_cdem_bullet() {
  local ranks="$1" scene="$BULLET_SCENE" name out launch=()
  name="$(basename "$(cdem_result "$ranks")" .json)"
  out="$BULLET_DIR/cdem"
  [ "$ranks" -eq 1 ] || { out="$BULLET_DIR/cdem-${ranks}p"; launch=(mpirun -np "$ranks"); }
  local log="$LOG_DIR/$name.log"
  local args=(run "data/scenes/bench/$scene.toml" --threads 1 --quiet --out "$(rel "$out")")
  [ -z "${CDEM_END_TIME:-}" ] || args+=(--end-time "$CDEM_END_TIME")
  echo "== cdem $scene, to ${CDEM_END_TIME:-its end, 1.0} s, $ranks process(es) of 1 thread (many minutes)"
  # Open MPI refuses root unless told.
  [ "$(id -u)" -ne 0 ] || export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  # The processes' CPU time (setup included), from the children's resource usage.
  local cpu
  cpu="$(cd "$ROOT" && python3 -c '
import resource, subprocess, sys
with open(sys.argv[1], "w") as log:
    rc = subprocess.call(sys.argv[2:], stdout=log, stderr=subprocess.STDOUT)
u = resource.getrusage(resource.RUSAGE_CHILDREN)
print(u.ru_utime + u.ru_stime)
sys.exit(rc)' "$log" "${launch[@]}" "$CDEM" "${args[@]}")" ||
    { echo "   failed; see $log"; failures=$((failures + 1)); return; }
  local measured
  measured="$(bullet_analyze "$out/packing.toml" "$LOG_DIR/peers-cdem-analyze.log")" ||
    { echo "   cdem analyze failed; see $LOG_DIR/peers-cdem-analyze.log"; failures=$((failures + 1)); return; }
  local fields
  fields="$(python3 - "$out/report.json" "$cpu" "$measured" "$ranks" "$(rel "$out/checkpoint.bin")" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
extra = {"cpu_s": float(sys.argv[2]), "step_time_s": r["run_wall_s"] / r["run_steps"],
         "processes": int(sys.argv[4]), "checkpoint": sys.argv[5],
         "status": r["status"], "largest_overlap_fraction": r["largest_overlap_fraction"],
         "stage_seconds": r["stage_seconds"]}
extra.update(json.loads(sys.argv[3]))
print(r["particles"], r["run_steps"], r["run_wall_s"], r["time_step_s"])
print(json.dumps(extra))
PY
)"
  local particles steps wall dt
  read -r particles steps wall dt <<<"$(echo "$fields" | head -n 1)"
  R_CODE=cdem R_VERSION="$(git -C "$ROOT" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)" \
  R_PACKAGE="" R_SCENE="$scene" R_PARTICLES="$particles" R_STEPS="$steps" R_THREADS=1 \
  R_WALL="$wall" R_RATE="$(python3 -c "print($particles * $steps / $wall if $wall > 0 else 0.0)")" \
  R_DT="$dt" R_MODE="$MODE" R_CPU="$CPU_MODEL" R_NPROC="$NPROC" \
  R_DATE="$(date -u +%Y-%m-%dT%H:%M:%SZ)" R_COMMAND="${launch[*]}${launch:+ }cdem ${args[*]}" \
  R_EXTRA="$(echo "$fields" | tail -n 1)" \
    write_json "$RESULTS_DIR/$name.json"
  python3 - "$RESULTS_DIR/$name.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"   {r['particles']} cubes x {r['steps']} steps: {r['cpu_s']:.1f} s cpu, {r['wall_s']:.1f} s wall, "
      f"{r['step_time_s'] * 1e3:.2f} ms a step; core solid fraction "
      f"{r['core_solid_fraction']:.4f} +- {r['core_standard_error']:.4f} -> {sys.argv[1]}")
PY
}

[ "$MODE" != bullet ] || run_bullet

for code in $CODES; do
  for threads in $THREADS; do
    case "$code" in
      liggghts) run_liggghts "$threads" ;;
      yade) for shape in $YADE_SHAPES; do run_yade "$threads" "$shape"; done ;;
    esac
  done
done

if [ "$failures" -gt 0 ]; then
  echo "$failures run(s) failed" >&2
  exit 1
fi
