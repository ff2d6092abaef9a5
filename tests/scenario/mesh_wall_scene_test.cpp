// [[wall]]s of triangles in whole runs, against the analytic walls they stand for: a floor
// cut into 2, 8 or 200 triangles gives a [[plane]]'s trajectories to the bit (its patch is
// the plane, touched by the plane's code), resting, sliding at and beyond the friction angle
// and rolling; two faces of a groove give two [[plane]]s' bits; a sphere dropped beside a
// ridge leaves along the ridge's normal, as from the analytic edge. Runs with mesh walls are
// the same bits on one and two threads, and continue bit for bit from a saved state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cdem/world/world.h"

namespace cdem {
namespace {

constexpr double kTc = 1e-3;  // s: a stiffness a bed of centimetre grains runs at

SceneDef baseScene(const Vec3& gravity, double mu, double e = 0.5) {
  SceneDef s;
  s.sourceFile = "test";
  s.gravity = gravity;
  s.materials = {MaterialDef{"grain", 2500.0}};
  InteractionDef d;
  d.materialA = d.materialB = "grain";
  d.collisionTime = kTc;
  d.restitution = e;
  d.friction = mu;
  s.interactions.push_back(d);
  ShapeDef cube;
  cube.name = "cube";
  cube.type = ShapeType::Cuboid;
  cube.edges = Vec3(0.01, 0.01, 0.01);
  ShapeDef ball;
  ball.name = "ball";
  ball.type = ShapeType::Sphere;
  ball.radius = 0.005;
  s.shapes = {cube, ball};
  s.timeStep = kTc / 40;
  return s;
}

// The square [-h, h]^2 of z = 0 cut into k x k squares of two triangles each, facing +z.
WallDef floorOfTriangles(int k, double h = 0.2) {
  WallDef w;
  w.sourceFile = "floor.obj";
  w.material = "grain";
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i) w.vertices.emplace_back(-h + 2 * h * i / k, -h + 2 * h * j / k, 0.0);
  auto at = [&](int i, int j) { return j * (k + 1) + i; };
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      w.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      w.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return w;
}

ParticleDef particle(const std::string& shape, const Vec3& x, const Vec3& v = Vec3::Zero(),
                     const Vec3& w = Vec3::Zero(), const Quat& q = Quat::Identity()) {
  ParticleDef p;
  p.shape = shape;
  p.material = "grain";
  p.position = x;
  p.velocity = v;
  p.angularVelocity = w;
  p.orientation = q;
  return p;
}

// The same scene on a [[plane]] z = 0 and on floors of 2, 8 and 200 triangles: the same
// state after every step, to the bit.
void expectFloorsGivePlaneBits(SceneDef scene, int steps) {
  SceneDef onPlane = scene;
  onPlane.planes.push_back(PlaneDef{Vec3::UnitZ(), Vec3::Zero(), "grain"});
  World plane(onPlane);
  std::vector<std::unique_ptr<World>> floors;
  for (int k : {1, 2, 10}) {
    SceneDef onMesh = scene;
    onMesh.meshWalls.push_back(floorOfTriangles(k));
    floors.push_back(std::make_unique<World>(onMesh));
  }
  for (int step = 0; step < steps; ++step) {
    plane.step();
    for (auto& f : floors) f->step();
    for (std::size_t k = 0; k < floors.size(); ++k)
      ASSERT_EQ(floors[k]->particles().stateHash(), plane.particles().stateHash())
          << "floor " << k << " left the plane's bits at step " << step;
  }
  ASSERT_GT(plane.contacts().size(), 0u) << "the bodies should end on the floor";
  const World& finest = *floors.back();
  ASSERT_EQ(finest.contacts().size(), plane.contacts().size());
  for (std::size_t c = 0; c < plane.contacts().size(); ++c) {
    EXPECT_EQ(finest.wallFeature(finest.contacts()[c].b).feature, 0) << "the one patch of the floor";
    EXPECT_EQ(finest.contacts()[c].force, plane.contacts()[c].force);
  }
}

TEST(MeshWallScene, CubeAndSphereDroppedSpinningOnFloorsOfTrianglesFollowThePlaneToTheBit) {
  SceneDef s = baseScene(Vec3(0, 0, -9.81), 0.5);
  // Dropped over vertices and shared edges of the 8- and 200-triangle floors, tumbling.
  s.particles = {particle("cube", Vec3(0.0, 0.0, 0.012), Vec3(0.1, 0.05, 0), Vec3(3, -2, 1),
                          Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()))),
                 particle("ball", Vec3(0.04, 0.04, 0.008), Vec3(-0.2, 0.0, 0), Vec3(0, 0, 5))};
  expectFloorsGivePlaneBits(s, 8000);  // 0.2 s: the fall, the bounces, sliding to rest
}

// A floor tilted by gravity: the cube rests just below the friction angle and slides just
// above it, on the plane as on the triangles; the plane's slide has the analytic
// acceleration g (sin theta - mu cos theta).
TEST(MeshWallScene, CubeAtTheFrictionAngleRestsOrSlidesAsOnThePlane) {
  const double mu = 0.5, g = 9.81;
  for (const double tilt : {0.97, 1.03}) {
    const double theta = tilt * std::atan(mu);
    SceneDef s = baseScene(g * Vec3(std::sin(theta), 0, -std::cos(theta)), mu);
    s.gravityRamp = 0.02;  // loaded quasi-statically, as statics assumes
    s.particles = {particle("cube", Vec3(0, 0, 0.005))};
    expectFloorsGivePlaneBits(s, 4000);  // 0.1 s
    SceneDef onPlane = s;
    onPlane.planes.push_back(PlaneDef{Vec3::UnitZ(), Vec3::Zero(), "grain"});
    World w(onPlane);
    while (w.time() < 0.1) w.step();
    const double v0 = w.particles().velocity[0].x();
    while (w.time() < 0.15) w.step();
    const double a = (w.particles().velocity[0].x() - v0) / 0.05;
    const double expected = g * (std::sin(theta) - mu * std::cos(theta));
    if (tilt < 1) {
      // At rest: what is left is the contact's elastic creep, far below the slide's.
      EXPECT_LT(std::abs(w.particles().velocity[0].x()), 1e-4) << "below the friction angle it rests";
    } else {
      // Within 2 %: the spring's tangential oscillation about the sliding state.
      EXPECT_NEAR(a, expected, 0.02 * expected) << "beyond the friction angle it slides";
    }
  }
}

TEST(MeshWallScene, SphereRollsOnFloorsOfTrianglesAsOnThePlane) {
  SceneDef s = baseScene(Vec3(0, 0, -9.81), 0.3, 0.3);
  s.particles = {particle("ball", Vec3(-0.05, 0.01, 0.0049995), Vec3(0.4, 0.1, 0), Vec3(0, 0, 0))};
  expectFloorsGivePlaneBits(s, 6000);
}

// A V of two strips meeting at z = 0 along y, faces at +-alpha from the horizontal, with
// the particles above: each face's patch is the plane of an analytic wall.
WallDef groove(double alpha, double h = 0.1) {
  WallDef w;
  w.sourceFile = "groove.obj";
  w.material = "grain";
  const double c = std::cos(alpha), sn = std::sin(alpha);
  w.vertices = {{-h * c, -h, h * sn}, {0, -h, 0}, {h * c, -h, h * sn},
                {-h * c, h, h * sn},  {0, h, 0},  {h * c, h, h * sn}};
  w.triangles = {{0, 1, 4}, {0, 4, 3}, {1, 2, 5}, {1, 5, 4}};
  return w;
}

TEST(MeshWallScene, CubeInAGrooveOfTrianglesFollowsTwoPlanesToTheBit) {
  const double alpha = 0.25 * kPi;  // a right angle: a cube settles face to face on both
  SceneDef s = baseScene(Vec3(0, 0, -9.81), 0.4);
  s.particles = {particle("cube", Vec3(0.003, 0.0, 0.03), Vec3::Zero(), Vec3(0, 4, 0),
                          Quat(Eigen::AngleAxisd(0.5, Vec3::UnitY()))),
                 particle("ball", Vec3(-0.002, 0.03, 0.02))};
  SceneDef planes = s, mesh = s;
  mesh.meshWalls.push_back(groove(alpha));
  World b(mesh);
  // The planes of the mesh's two patches, to the bit (the cross product of a CAD file's
  // corners is not sin and cos to the last bit).
  const std::vector<collision::MeshWall::Patch>& patches = b.meshWalls()[0]->mesh.patches;
  ASSERT_EQ(patches.size(), 2u);
  for (const collision::MeshWall::Patch& p : patches) planes.planes.push_back(PlaneDef{p.normal, p.offset * p.normal, "grain"});
  Model model = compileModel(planes);
  for (std::size_t k = 0; k < 2; ++k) {
    model.walls[k].normal = patches[k].normal;
    model.walls[k].offset = patches[k].offset;
  }
  World a(std::move(model));
  std::size_t most = 0;  // wall contacts at once
  for (int step = 0; step < 8000; ++step) {
    a.step();
    b.step();
    ASSERT_EQ(b.particles().stateHash(), a.particles().stateHash()) << "step " << step;
    most = std::max(most, b.contacts().size());
  }
  EXPECT_GE(most, 3u) << "a body should have touched both faces at once";
  std::vector<int> touching(2, 0);
  for (const ContactRecord& c : b.contacts()) touching[static_cast<std::size_t>(c.a)] = 1;
  EXPECT_EQ(touching, std::vector<int>({1, 1})) << "both bodies should end in the groove";
}

// A roof: two strips meeting at a ridge z = 0 along y, faces falling at alpha each side.
WallDef roof(double alpha, double h = 0.1) {
  WallDef w = groove(alpha, h);
  for (Vec3& v : w.vertices) v.z() = -v.z();  // a mirror turns the winding: still facing up
  return w;
}

TEST(MeshWallScene, SphereDroppedBesideARidgeLeavesAsFromTheAnalyticEdge) {
  // Frictionless: the edge pushes along the line from the ridge to the centre, a central
  // force about the ridge line, so the angular momentum about that line is kept through the
  // impact (as the leapfrog keeps it for a central force, to round-off), while the face
  // beside it would have pushed along its own normal and changed it by about m v R. The
  // sphere leaves along the ridge's normal at first touch, turned by the turn of that normal
  // over the contact (its tangential speed times t_c over R, 0.03 rad here).
  const double R = 0.005, e = 0.5, v = 0.5, d = 0.3 * R;
  SceneDef s = baseScene(Vec3::Zero(), 0.0, e);
  s.particles = {particle("ball", Vec3(d, 0, 0.02), Vec3(0, 0, -v))};
  s.meshWalls.push_back(roof(0.6));  // faces steeper than where the sphere lands
  World w(s);
  const double m = w.particles().mass[0];
  auto momentAboutRidge = [&] {
    const Vec3& x = w.particles().position[0];
    const Vec3& u = w.particles().velocity[0];
    return m * (x.z() * u.x() - x.x() * u.z());
  };
  const double before = momentAboutRidge();
  std::size_t contactSteps = 0;
  while (w.time() < 0.1) {
    w.step();
    for (const ContactRecord& c : w.contacts()) {
      ++contactSteps;
      const collision::MeshWall& roofMesh = w.meshWalls()[0]->mesh;
      const int edge = w.wallFeature(c.b).feature - roofMesh.edgeFeature(0);
      ASSERT_TRUE(edge >= 0 && edge < static_cast<int>(roofMesh.edges.size())) << "only the ridge should hold it";
      EXPECT_EQ(roofMesh.edges[static_cast<std::size_t>(edge)].kind, collision::MeshWall::EdgeKind::Convex);
    }
  }
  ASSERT_GT(contactSteps, 20u);
  EXPECT_NEAR(momentAboutRidge(), before, 1e-9 * m * v * R);
  const Vec3 n = Vec3(d, 0, std::sqrt(R * R - d * d)) / R;
  const Vec3 in(0, 0, -v);
  const Vec3 out = w.particles().velocity[0];
  EXPECT_GT(out.dot(n), 0) << "it should have left the ridge";
  EXPECT_LT((out.normalized() - (in - (1 + e) * in.dot(n) * n).normalized()).norm(), 0.1) << out.transpose();
}

// A lid of triangles taken away at `until` (an outlet that opens): the cube on it rests
// until then and falls freely after, and the energy its contact's spring held leaves the
// ledger as work from outside, not as a jump in the residual.
TEST(MeshWallScene, AWallTakenAwayLetsGoAndKeepsTheLedger) {
  const double until = 0.1, g = 9.81;
  SceneDef s = baseScene(Vec3(0, 0, -g), 0.5);
  s.gravityRamp = 0.02;
  s.localDamping = 0.0;
  s.particles = {particle("cube", Vec3(0, 0, 0.005))};
  WallDef lid = floorOfTriangles(2);
  lid.until = until;
  s.meshWalls.push_back(lid);
  World w(s);
  while (w.time() < until - 0.01) w.step();
  const double rest = w.particles().position[0].z();
  EXPECT_LT(w.particles().velocity[0].norm(), 1e-4) << "on the lid it rests";
  ASSERT_EQ(w.contacts().size(), 1u);
  // The spring's energy at rest, (m g)^2 / (2 k): what the ledger must not lose.
  const double held = w.energy().elastic();
  ASSERT_GT(held, 0);
  double before = 0;
  while (w.time() < until + 0.05) {
    if (w.time() < until) before = w.energy().residual;
    w.step();
  }
  EXPECT_TRUE(w.contacts().empty());
  const double fell = rest - w.particles().position[0].z();
  // Free fall for 0.05 s, give or take a step and the spring's push as it lets go.
  EXPECT_NEAR(fell, 0.5 * g * 0.05 * 0.05, g * 0.05 * 2 * w.timeStep() + 1e-6);
  EXPECT_LT(std::abs(w.energy().residual - before), 1e-3 * held) << "the ledger keeps the spring's energy";
}

// A floor moving at u carries a body as a still floor carries one moving u slower: the same
// motion relative to the floor, to round-off (Galilean invariance of the contact law), and
// the energy the moving floor puts in is in the ledger, which balances.
TEST(MeshWallScene, AMovingFloorCarriesABodyAsAStillOneSeenFromIt) {
  const Vec3 u(0.3, -0.1, 0.0);
  SceneDef s = baseScene(Vec3(0, 0, -9.81), 0.5);
  const Quat q(Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()));
  SceneDef still = s, moving = s;
  still.particles = {particle("cube", Vec3(0, 0, 0.012), Vec3(0.1, 0.05, 0) - u, Vec3(3, -2, 1), q)};
  moving.particles = {particle("cube", Vec3(0, 0, 0.012), Vec3(0.1, 0.05, 0), Vec3(3, -2, 1), q)};
  still.meshWalls.push_back(floorOfTriangles(10));
  WallDef belt = floorOfTriangles(10);
  belt.motion.velocity = u;
  moving.meshWalls.push_back(belt);
  World a(still), b(moving);
  double largest = 0;
  while (a.time() < 0.2) {
    a.step();
    b.step();
    const Vec3 seen = b.particles().position[0] - b.time() * u;
    largest = std::max(largest, (seen - a.particles().position[0]).norm());
  }
  ASSERT_EQ(b.contacts().size(), a.contacts().size());
  ASSERT_GT(a.contacts().size(), 0u) << "the cube should end on the floor";
  EXPECT_LT(largest, 1e-9) << "m: the motion relative to the floor";
  EXPECT_LT((b.particles().velocity[0] - u - a.particles().velocity[0]).norm(), 1e-9);
  // Carried at u in the end, the cube holds m u^2 / 2 more than on the still floor: work the
  // belt did, less what friction took while the cube caught up.
  const EnergyLedger e = b.energy();
  EXPECT_GT(e.externalWork, 0.0);
  // The residual is the still floor's (its impacts' step error), the belt's work all in the
  // ledger: left out, the residual would be that work.
  EXPECT_NEAR(e.residual, a.energy().residual, 1e-6 * e.externalWork) << "the belt's work is in the ledger";
}

// A drum turning about its horizontal axis with a ball inside: the ball settles at the
// bottom rolling without slipping, its surface at the drum's speed, spinning at omega R / r
// the same way round as the drum.
TEST(MeshWallScene, ABallInATurningDrumRollsAtTheDrumsSurfaceSpeed) {
  const double R = 0.05, r = 0.005, omega = 2.0;
  SceneDef s = baseScene(Vec3(0, 0, -9.81), 0.5, 0.3);
  // A cylinder of 256 facets round the y axis, 0.04 m long, open at both ends, facing in.
  WallDef drum;
  drum.sourceFile = "drum.obj";
  drum.material = "grain";
  constexpr int kFacets = 256;
  for (int k = 0; k < kFacets; ++k) {
    const double a = 2 * kPi * k / kFacets;
    drum.vertices.emplace_back(R * std::cos(a), -0.02, R * std::sin(a));
    drum.vertices.emplace_back(R * std::cos(a), 0.02, R * std::sin(a));
  }
  for (int k = 0; k < kFacets; ++k) {
    const int a0 = 2 * k, a1 = 2 * k + 1, b0 = 2 * ((k + 1) % kFacets), b1 = b0 + 1;
    drum.triangles.push_back({a0, b0, b1});
    drum.triangles.push_back({a0, b1, a1});
  }
  drum.motion.angularVelocity = Vec3(0, omega, 0);
  s.meshWalls.push_back(drum);
  s.particles = {particle("ball", Vec3(0, 0, -R + r + 1e-4))};
  World w(s);
  ASSERT_EQ(w.meshWalls()[0]->mesh.patches.size(), static_cast<std::size_t>(kFacets)) << "facing in, one patch a facet";
  // It swings about the bottom as a rolling pendulum (a period of about 0.5 s, barely
  // damped while it rolls without slipping): its spin and place averaged over the last 0.5 s.
  while (w.time() < 1.0) w.step();
  double spin = 0, x = 0;
  int n = 0;
  for (; w.time() < 1.5; ++n) {
    w.step();
    spin += w.particles().omegaWorld(0).y();
    x += w.particles().position[0].x();
  }
  // The facets' flats lie within R (1 - cos(pi / 256)) = 4e-6 of the circle; the swing's
  // half-period average leaves a few per cent.
  EXPECT_NEAR(spin / n, omega * R / r, 0.03 * omega * R / r);
  EXPECT_LT(std::abs(x / n), 0.2 * r) << "about the bottom";
  // The drum's work is in the ledger: left out, the residual would be all of it. The ball
  // passes some 125 creases between facets, each held by one facet at a time
  // (mergeShallowCreases): pressed by two at once there, it left 10 % of the work.
  const EnergyLedger e = w.energy();
  EXPECT_GT(e.externalWork, e.kinetic);
  EXPECT_LT(std::abs(e.residual), 1e-3 * e.externalWork);
}

// A heap of cubes and spheres poured into a groove turning slowly about the vertical: many
// features, springs passed on from face to edge, a moving wall's frame.
SceneDef pourOnTriangles() {
  SceneDef s = baseScene(Vec3(0, 0, -9.81), 0.5);
  WallDef turning = groove(0.5, 0.06);
  turning.motion.angularVelocity = Vec3(0, 0, 0.5);
  s.meshWalls.push_back(turning);
  for (int k = 0; k < 24; ++k) {
    const double x = -0.02 + 0.04 * ((k * 7) % 24) / 23.0, y = -0.04 + 0.08 * ((k * 5) % 24) / 23.0;
    s.particles.push_back(particle(k % 2 ? "cube" : "ball", Vec3(x, y, 0.03 + 0.012 * (k % 3)), Vec3(0, 0, -0.2),
                                   Vec3(k % 5, 1, -2), Quat(Eigen::AngleAxisd(0.1 * k, Vec3(1, 1, 0).normalized()))));
  }
  return s;
}

TEST(MeshWallScene, RunsWithMeshWallsAreTheSameBitsOnOneAndTwoThreadsAndContinueFromASavedState) {
  const SceneDef s = pourOnTriangles();
  constexpr int kBefore = 3000, kAfter = 3000;
  World one(s), two(s);
  one.setThreads(1);
  two.setThreads(2);
  std::string saved;
  for (int k = 0; k < kBefore + kAfter; ++k) {
    if (k == kBefore) saved = one.saveState();
    one.step();
    two.step();
  }
  EXPECT_EQ(two.particles().stateHash(), one.particles().stateHash());
  std::size_t onWalls = 0;
  for (const ContactRecord& c : one.contacts()) onWalls += isMeshFeature(c.b) ? 1 : 0;
  EXPECT_GE(onWalls, 10u) << "the test needs contacts with the walls' springs";
  World continued(s);
  continued.restoreState(saved);
  for (int k = 0; k < kAfter; ++k) continued.step();
  EXPECT_EQ(continued.particles().stateHash(), one.particles().stateHash());
  EXPECT_EQ(continued.energy().residual, one.energy().residual);
}

}  // namespace
}  // namespace cdem
