# YADE (Polyhedra module) counterpart of cdem's data/scenes/bench/cubes_2k.toml and
# tetra_2k.toml: convex polyhedra (cubes of edge 5 mm or regular tetrahedra of edge
# 7 mm, 2500 kg/m^3) poured into a cylinder of radius 0.04 m with a flat floor.
#
# Run it with YADE's launcher, without a GUI:
#   yade -n -x polyhedra.py SHAPE [PARTICLES] [STEPS]
#   yade -j2 -n -x polyhedra.py tetra 2000 5000      (two OpenMP threads)
# SHAPE is cube or tetra. Environment variables give the same settings and a few
# more (a command-line argument wins over its variable):
#   PEER_SHAPE      cube | tetra
#   PEER_PARTICLES  number of particles                      (default 2000)
#   PEER_STEPS      steps to run (default: the scene's end time, 1.2 s, in steps)
#   PEER_INSERT     batches: PARTICLES/5 at t = 0, 0.1, 0.2, 0.3, 0.4 s into the
#                   scene's region (as cdem does); once: all at t = 0 into a region
#                   made taller so that it holds them at the density of one batch
#                   (default once, so that a short run times all the particles);
#                   frame: the particles of a cdem ParaView frame (PEER_FRAME), placed
#                   exactly as cdem has them, with their velocities: both codes then
#                   run the same bed from the same state (run.sh's bed mode)
#   PEER_FRAME      a cdem particles_NNNNNN.vtp, for PEER_INSERT=frame
#   PEER_DT         time step in s                          (default 2.5e-6)
#   PEER_SEED       placement seed                          (default 1)
#   PEER_PRINT      steps between progress lines            (default 1000)
# The last line that starts with PEER_RESULT holds the measurement as JSON.
#
# How the parameters were matched (see also ../README.md):
# * Contact law: YADE's polyhedra use Law2_PolyhedraGeom_PolyhedraPhys_Volumetric.
#   Its normal force is F_n = k_v * V, V the volume common to the two bodies and
#   k_v = E_a E_b / (E_a + E_b) from the materials' "young" (here a stiffness per
#   volume, N/m^3, not a true elastic modulus). The tangential force is an
#   incremental spring k_s = (E_a nu_a)(E_b nu_b) / (E_a nu_a + E_b nu_b) (N/m; "poisson"
#   is a ratio of stiffnesses with units m^2, not Poisson's ratio) with a Coulomb cap
#   tan(frictionAngle) |F_n|.
# * Stiffness: cdem sets its linear spring from the collision time t_c = 1e-4 s of two
#   particles with e = 0.3: k = m* (tau / t_c)^2, m* = m/2, with tau = omega_0 t_c the
#   duration of its normal force, which is clamped at zero: tau = 2 acos(beta) /
#   sqrt(1 - beta^2) for the damping ratio beta that gives e (0.4972 for e = 0.3; cdem's
#   lib/cdem/contact/force_law.h). When two faces
#   meet flat, YADE's overlap volume is V = A delta (A the area in contact), so the
#   spring is k_v A. With A = one full face of the shape, k_v = k / A_face makes a flat
#   face-to-face contact exactly as stiff as cdem's (the damping below then stretches
#   such an impact to about 1.3e-4 s, against cdem's 1e-4 s). Partial faces, edges and
#   corners are softer than that in YADE (V grows faster than linearly with delta),
#   while cdem's spring is the same for every contact. The wall is made
#   (nearly) rigid, E_wall = 1e6 E, which doubles k_v against a wall, as cdem's wall
#   spring is twice its particle spring (reduced mass m rather than m/2).
# * Tangential spring: k_s = 2/7 k, cdem's default ratio; it needs nu = 2 A_face / 7.
# * Damping: the volumetric law has no dashpot. Dissipation comes from YADE's
#   non-viscous ("local") damping in NewtonIntegrator, which scales each component
#   of a body's force and torque by (1 - alpha sign(F v)). A contact then pushes with
#   (1 + alpha) times its force while it loads and (1 - alpha) while it unloads, so a
#   binary impact has e^2 = (1 - alpha) / (1 + alpha) whatever the force law:
#   alpha = (1 - e^2) / (1 + e^2) = 0.835 for e = 0.3. Gravity is left out of the
#   damping (dampGravity = False), so free fall is not slowed.
# * Vessel: the floor is an infinite YADE Wall at z = 0; the side is a 24-sided
#   polygon of fixed polyhedral slabs (trapezoidal prisms 5 mm thick whose inner faces
#   touch the circle of radius 0.04 m, the corners at 0.04 / cos(7.5 deg) = 0.0403 m).
# * Time step 2.5e-6 s, cdem's automatic step (0.025 t_c); a flat contact then lasts
#   about 50 steps. YADE's PWaveTimeStep() cannot stand in: it looks at spheres only
#   and, finding none, answers 1 s.
# * Insertion: bounding spheres (the circumscribed sphere of the shape) placed at
#   random without overlap, wholly inside the region, random orientation, at rest.

import json
import math
import os
import random
import sys
import time

import yade
import yade.config
import yade.log
from yade import Quaternion, Vector3, polyhedra_utils, utils
from yade.wrapper import (Bo1_Polyhedra_Aabb, Bo1_Wall_Aabb, ForceResetter,
                          Ig2_Polyhedra_Polyhedra_PolyhedraGeom,
                          Ig2_Wall_Polyhedra_PolyhedraGeom, InsertionSortCollider,
                          InteractionLoop, Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys,
                          Law2_PolyhedraGeom_PolyhedraPhys_Volumetric, NewtonIntegrator,
                          Omega, PolyhedraMat, PyRunner)

O = Omega()

# The intersection test warns each time it meets a pair that has no separating plane
# cached yet, which is every new pair: thousands of lines a second, on the clock.
yade.log.setLevel("Polyhedra_support.cpp", yade.log.ERROR)


def setting(env, default, convert, index=None):
    """Positional script argument `index` (1-based) if given, else environment
    variable `env`, else `default`."""
    if index is not None and len(sys.argv) > index and sys.argv[index] != "":
        return convert(sys.argv[index])
    if os.environ.get(env, "") != "":
        return convert(os.environ[env])
    return default


SHAPE = setting("PEER_SHAPE", "", str, 1).lower()
if SHAPE not in ("cube", "tetra"):
    sys.exit("usage: yade -n -x polyhedra.py cube|tetra [PARTICLES] [STEPS]  "
             "(or set PEER_SHAPE)")
PARTICLES = setting("PEER_PARTICLES", 2000, int, 2)
DT = setting("PEER_DT", 2.5e-6, float)
END_TIME = 1.2
STEPS = setting("PEER_STEPS", int(round(END_TIME / DT)), int, 3)
INSERT = setting("PEER_INSERT", "once", str).lower()
SEED = setting("PEER_SEED", 1, int)
PRINT_EVERY = setting("PEER_PRINT", 1000, int)
FRAME = setting("PEER_FRAME", "", str)
if INSERT not in ("once", "batches", "frame"):
    sys.exit("PEER_INSERT must be once, batches or frame")
if INSERT == "frame" and not os.path.isfile(FRAME):
    sys.exit("PEER_INSERT=frame needs PEER_FRAME, a cdem particles_NNNNNN.vtp (got '%s')" % FRAME)
if PARTICLES < 1 or STEPS < 1 or DT <= 0:
    sys.exit("PARTICLES and STEPS must be positive, PEER_DT > 0")

# ---- the scene's numbers (cubes_2k.toml / tetra_2k.toml) ------------------------------
DENSITY = 2500.0
WALL_DENSITY = 7800.0     # irrelevant for fixed bodies, kept for the record
T_C = 1e-4                # cdem's collision time of a particle pair (s)
RESTITUTION = 0.3
FRICTION = 0.5
GRAVITY = (0.0, 0.0, -9.81)
VESSEL_RADIUS = 0.04
VESSEL_HEIGHT = 0.3
REGION_RADIUS = 0.036
REGION_ZMIN, REGION_ZMAX = 0.09, 0.23
BATCHES = 5
BATCH_INTERVAL = 0.1      # s
WALL_SIDES = 24
WALL_THICKNESS = 0.005

if SHAPE == "cube":
    EDGE = 0.005
    h = EDGE / 2
    VERTICES = [(sx * h, sy * h, sz * h) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    VOLUME = EDGE ** 3
    FACE_AREA = EDGE ** 2
else:
    EDGE = 0.007
    s = EDGE / (2.0 * math.sqrt(2.0))   # the corners of a regular tetrahedron on a cube
    VERTICES = [(s, s, s), (s, -s, -s), (-s, s, -s), (-s, -s, s)]
    VOLUME = EDGE ** 3 / (6.0 * math.sqrt(2.0))
    FACE_AREA = math.sqrt(3.0) / 4.0 * EDGE ** 2
BOUNDING_RADIUS = max(math.sqrt(x * x + y * y + z * z) for x, y, z in VERTICES)
# cdem's skin: skin_fraction 0.1 of the volume-equivalent diameter.
SKIN = 0.1 * (6.0 * VOLUME / math.pi) ** (1.0 / 3.0)

MASS = DENSITY * VOLUME


def clamped_tau(e):
    """omega_0 times the duration of cdem's clamped linear normal force at restitution e
    (0.135 < e <= 1, the underdamped branch): bisection on e = exp(-beta tau(beta))."""
    def tau(beta):
        return 2.0 * math.acos(beta) / math.sqrt(1.0 - beta * beta)
    lo, hi = 0.0, 0.999
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if math.exp(-mid * tau(mid)) > e else (lo, mid)
    return tau(lo)


K_PAIR = 0.5 * MASS * (clamped_tau(RESTITUTION) / T_C) ** 2  # cdem's k_n (N/m)
K_VOLUME = K_PAIR / FACE_AREA                                # YADE's k_v, pair (N/m^3)
YOUNG = 2.0 * K_VOLUME            # two equal materials in series give K_VOLUME
WALL_YOUNG = 1e6 * YOUNG          # nearly rigid
POISSON = 2.0 * FACE_AREA / 7.0   # k_s = YOUNG * POISSON / 2 = 2/7 K_PAIR
ALPHA = (1.0 - RESTITUTION ** 2) / (1.0 + RESTITUTION ** 2)

# ---- materials, vessel, engines ----------------------------------------------------
glass = PolyhedraMat(density=DENSITY, young=YOUNG, poisson=POISSON,
                     frictionAngle=math.atan(FRICTION), label="glass")
steel = PolyhedraMat(density=WALL_DENSITY, young=WALL_YOUNG, poisson=POISSON,
                     frictionAngle=math.atan(FRICTION), label="steel")
O.materials.append(glass)
O.materials.append(steel)

if INSERT == "once":
    # All particles at once, at the number density of one batch in the scene's region.
    per_batch = max(1, PARTICLES // BATCHES)
    ZMIN = REGION_ZMIN
    ZMAX = REGION_ZMIN + (REGION_ZMAX - REGION_ZMIN) * PARTICLES / per_batch
else:
    ZMIN, ZMAX = REGION_ZMIN, REGION_ZMAX
WALL_HEIGHT = max(VESSEL_HEIGHT, ZMAX + 0.01)


# Collision masks: bodies meet when their masks share a bit, except two bodies of one
# and the same mask that shares a bit with the collider's avoidSelfInteractionMask.
# So particles (5) meet particles and the vessel (6, through bit 4), and the vessel's
# pieces, which touch each other, never meet (bit 2).
PARTICLE_MASK, VESSEL_MASK, SELF_AVOID_MASK = 5, 6, 2


def vessel():
    """Floor wall and the polygon of fixed slabs; returns their bodies."""
    bodies = [utils.wall(0.0, axis=2, material=steel, mask=VESSEL_MASK)]
    half = math.pi / WALL_SIDES
    r_in = VESSEL_RADIUS / math.cos(half)
    r_out = (VESSEL_RADIUS + WALL_THICKNESS) / math.cos(half)
    for k in range(WALL_SIDES):
        a0, a1 = (2 * k - 1) * half, (2 * k + 1) * half
        corners = [(r * math.cos(a), r * math.sin(a)) for r in (r_in, r_out) for a in (a0, a1)]
        v = [(x, y, z) for x, y in corners for z in (0.0, WALL_HEIGHT)]
        b = polyhedra_utils.polyhedra(steel, v=v, fixed=True, color=(0.5, 0.5, 0.5),
                                      mask=VESSEL_MASK)
        b.dynamic = False
        bodies.append(b)
    return bodies


O.bodies.append(vessel())
VESSEL_BODIES = len(O.bodies)

O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Polyhedra_Aabb(), Bo1_Wall_Aabb()], verletDist=SKIN,
                          avoidSelfInteractionMask=SELF_AVOID_MASK),
    InteractionLoop(
        [Ig2_Wall_Polyhedra_PolyhedraGeom(), Ig2_Polyhedra_Polyhedra_PolyhedraGeom()],
        [Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys()],
        [Law2_PolyhedraGeom_PolyhedraPhys_Volumetric()],
    ),
    NewtonIntegrator(damping=ALPHA, dampGravity=False, gravity=GRAVITY),
    PyRunner(iterPeriod=PRINT_EVERY, command="progress()", label="reporter"),
]
O.dt = DT

# ---- random placement ----------------------------------------------------------------
rng = random.Random(SEED)   # own generator: polyhedra_utils reseeds the module's one


def random_rotation():
    """Uniformly distributed rotation (Shoemake's method)."""
    u1, u2, u3 = rng.random(), rng.random(), rng.random()
    a, b = math.sqrt(1 - u1), math.sqrt(u1)
    return Quaternion(a * math.sin(2 * math.pi * u2), a * math.cos(2 * math.pi * u2),
                      b * math.sin(2 * math.pi * u3), b * math.cos(2 * math.pi * u3))


def particle_bodies():
    return [b for b in O.bodies if b is not None and b.id >= VESSEL_BODIES]


def place(count, zmin, zmax):
    """`count` new particles in the region, their bounding spheres clear of each other
    and of the particles already there; returns the bodies, not yet added."""
    rb = BOUNDING_RADIUS
    cell = 2.0 * rb
    grid = {}

    def key(p):
        return (int(math.floor(p[0] / cell)), int(math.floor(p[1] / cell)),
                int(math.floor(p[2] / cell)))

    for b in particle_bodies():
        p = b.state.pos
        grid.setdefault(key(p), []).append((p[0], p[1], p[2]))
    rho_max = REGION_RADIUS - rb
    z0, z1 = zmin + rb, zmax - rb
    if rho_max <= 0 or z1 <= z0:
        sys.exit("the insertion region is too small for the shape")
    made = []
    for n in range(count):
        for attempt in range(100000):
            rho = rho_max * math.sqrt(rng.random())
            phi = 2 * math.pi * rng.random()
            p = (rho * math.cos(phi), rho * math.sin(phi), z0 + (z1 - z0) * rng.random())
            i, j, k = key(p)
            clear = True
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    for dk in (-1, 0, 1):
                        for q in grid.get((i + di, j + dj, k + dk), ()):
                            if (p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2 < cell * cell:
                                clear = False
                                break
                        if not clear:
                            break
                    if not clear:
                        break
                if not clear:
                    break
            if clear:
                break
        else:
            sys.exit("placed only %d of %d particles: the region is too full" % (n, count))
        grid.setdefault((i, j, k), []).append(p)
        b = polyhedra_utils.polyhedra(glass, v=VERTICES, color=(0.2, 0.4, 0.8),
                                      mask=PARTICLE_MASK)
        b.state.pos = Vector3(*p)
        b.state.ori = random_rotation() * b.state.ori
        made.append(b)
    return made


def sharp_corners(pid, pts):
    """The sharp shape's corners in the pose of one of cdem's rounded particles. cdem draws
    the rounded body, whose surface points gather around the core's corners, a rounding
    radius (1 % of d) away; YADE should get the plain cube or tetrahedron of the scene,
    as in the other modes, not a hull of hundreds of points. So the points are grouped by
    corner (the groups lie an edge apart, the points of one within a few rounding radii),
    and each group's mean, pushed out from the centre to the shape's circumradius, is a
    corner."""
    centre = [sum(p[k] for p in pts) / len(pts) for k in range(3)]
    groups = []
    for p in pts:
        for g in groups:
            if sum((p[k] - g[0][k]) ** 2 for k in range(3)) < (0.3 * EDGE) ** 2:
                g.append(p)
                break
        else:
            groups.append([p])
    if len(groups) != len(VERTICES):
        sys.exit("particle %d of the frame has %d corners, a %s has %d: is the frame of this "
                 "scene?" % (pid, len(groups), SHAPE, len(VERTICES)))
    corners = []
    for g in groups:
        m = [sum(p[k] for p in g) / len(g) - centre[k] for k in range(3)]
        norm = math.sqrt(sum(x * x for x in m))
        corners.append(tuple(centre[k] + m[k] * BOUNDING_RADIUS / norm for k in range(3)))
    return corners


def frame_bodies(path):
    """The particles of a cdem ParaView frame: each one's surface triangles in world
    coordinates (cell field `id`), its velocity and angular velocity (cell fields). YADE
    builds each sharp polyhedron at its centroid (sharp_corners)."""
    import vtk
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    data = reader.GetOutput()
    cells = data.GetCellData()
    ids, vel, omega = cells.GetArray("id"), cells.GetArray("velocity"), cells.GetArray("angular_velocity")
    if ids is None or vel is None or omega is None:
        sys.exit("%s: not a cdem particles frame (cell fields id, velocity, angular_velocity)" % path)
    points = {}
    motion = {}
    corner_ids = vtk.vtkIdList()
    for c in range(data.GetNumberOfCells()):
        pid = int(ids.GetValue(c))
        data.GetCellPoints(c, corner_ids)
        mine = points.setdefault(pid, {})
        for k in range(corner_ids.GetNumberOfIds()):
            x = data.GetPoint(corner_ids.GetId(k))
            mine[tuple(round(v, 12) for v in x)] = x
        motion.setdefault(pid, (vel.GetTuple3(c), omega.GetTuple3(c)))
    made = []
    for pid in sorted(points):
        b = polyhedra_utils.polyhedra(glass, v=sharp_corners(pid, list(points[pid].values())),
                                      color=(0.2, 0.4, 0.8), mask=PARTICLE_MASK)
        b.state.vel = Vector3(*motion[pid][0])
        b.state.angVel = Vector3(*motion[pid][1])
        made.append(b)
    return made


def progress():
    ps = particle_bodies()
    vmax = max((b.state.vel.norm() for b in ps), default=0.0)
    print("step %d  t = %.5f s  particles %d  kinetic energy %.4e J  max speed %.3f m/s"
          % (O.iter, O.time, len(ps), utils.kineticEnergy(), vmax))
    sys.stdout.flush()


# ---- run -------------------------------------------------------------------------------
version = getattr(yade.config, "version", "unknown")
threads = getattr(O, "numThreads", 1)
print("peer-scene: %s, %d particles, %d steps, dt = %g s, insertion %s, %d thread(s)"
      % (SHAPE, PARTICLES, STEPS, DT, INSERT, threads))
print("peer-scene: m = %.4e kg, k_pair = %.4e N/m, k_v = %.4e N/m^3, young = %.4e, "
      "poisson = %.4e, k_s = %.4e N/m, local damping %.4f"
      % (MASS, K_PAIR, K_VOLUME, YOUNG, POISSON, YOUNG * POISSON / 2, ALPHA))

if INSERT == "frame":
    schedule = []   # the frame's particles go in before the first step (below)
elif INSERT == "once":
    schedule = [(0, PARTICLES)]
else:
    every = int(round(BATCH_INTERVAL / DT))
    base, extra = divmod(PARTICLES, BATCHES)
    schedule = [(k * every, base + (1 if k < extra else 0)) for k in range(BATCHES)]
schedule = [(step, n) for step, n in schedule if step < STEPS and n > 0]

wall_s = 0.0
insert_s = 0.0
if INSERT == "frame":
    t0 = time.perf_counter()
    O.bodies.append(frame_bodies(FRAME))
    insert_s = time.perf_counter() - t0
    print("peer-scene: %d particles from %s" % (len(particle_bodies()), FRAME))
particle_steps = 0
done = 0
for idx, (step, n) in enumerate(schedule):
    if step > done:       # run up to this batch
        t0 = time.perf_counter()
        O.run(step - done, True)
        wall_s += time.perf_counter() - t0
        particle_steps += len(particle_bodies()) * (step - done)
        done = step
    t0 = time.perf_counter()
    O.bodies.append(place(n, ZMIN, ZMAX))
    insert_s += time.perf_counter() - t0
if STEPS > done:
    t0 = time.perf_counter()
    O.run(STEPS - done, True)
    wall_s += time.perf_counter() - t0
    particle_steps += len(particle_bodies()) * (STEPS - done)
    done = STEPS

ps = particle_bodies()
lost = sum(1 for b in ps if b.state.pos[2] < -0.01 or
           math.hypot(b.state.pos[0], b.state.pos[1]) > VESSEL_RADIUS + 0.01)
progress()
if lost:
    print("WARNING: %d particles left the vessel" % lost)
result = {
    "code": "yade",
    "version": version,
    "scene": {"cube": "cubes_2k", "tetra": "tetra_2k"}[SHAPE],
    "shape": SHAPE,
    "particles": len(ps),
    "steps": done,
    "threads": threads,
    "time_step_s": DT,
    "simulated_s": done * DT,
    "insertion": INSERT,
    "wall_s": wall_s,
    "placement_wall_s": insert_s,
    "particle_steps": particle_steps,
    "particle_steps_per_s": particle_steps / wall_s if wall_s > 0 else 0.0,
    "lost_particles": lost,
}
print("PEER_RESULT " + json.dumps(result))
sys.stdout.flush()
