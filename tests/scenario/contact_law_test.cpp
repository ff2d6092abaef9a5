// Whole-world scenarios with analytic answers: binary impact, rolling, free fall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cdem/contact/force_law.h"
#include "cdem/geometry/shape.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

SceneDef twoMaterialScene(double tc, double e, double mu) {
  SceneDef s;
  s.sourceFile = "test";
  s.gravity = Vec3::Zero();
  s.materials = {MaterialDef{"glass", 2500.0}, MaterialDef{"steel", 7800.0}};
  for (auto [a, b] : {std::pair{"glass", "glass"}, std::pair{"glass", "steel"}}) {
    InteractionDef d;
    d.materialA = a;
    d.materialB = b;
    d.collisionTime = tc;
    d.restitution = e;
    d.friction = mu;
    s.interactions.push_back(d);
  }
  s.shapes.push_back(ShapeDef{});
  s.shapes[0].name = "ball";
  s.shapes[0].type = ShapeType::Sphere;
  s.shapes[0].radius = 0.005;
  s.timeStep = tc / 50;
  s.endTime = 1.0;
  return s;
}

ParticleDef ball(const Vec3& x, const Vec3& v, const Vec3& w = Vec3::Zero()) {
  ParticleDef p;
  p.shape = "ball";
  p.material = "glass";
  p.position = x;
  p.velocity = v;
  p.angularVelocity = w;
  return p;
}

struct ImpactResult {
  double restitution;
  double duration;
};

// Head-on impact of two equal spheres; the contact's start and end are located by linear
// interpolation of the gap between steps, so the duration is resolved well below dt.
// `phase` in [0, 1) shifts the moment of first contact within a time step.
ImpactResult binaryImpact(double e, double tc, double stepsPerTc, double phase) {
  SceneDef s = twoMaterialScene(tc, e, 0.0);
  s.timeStep = tc / stepsPerTc;
  const double R = 0.005, v = 0.5;
  const double gap = 0.4 * v * tc + 2 * v * s.timeStep * phase;
  s.particles = {ball(Vec3(0, 0, 0), Vec3(v, 0, 0)), ball(Vec3(2 * R + gap, 0, 0), Vec3(-v, 0, 0))};
  World w(s);
  auto surfaceGap = [&] { return (w.particles().position[1] - w.particles().position[0]).norm() - 2 * R; };
  double prevGap = surfaceGap(), start = -1, end = -1;
  while (end < 0 && w.time() < 20 * tc) {
    w.step();
    const double g = surfaceGap();
    const double crossing = w.time() - w.timeStep() * g / (g - prevGap);
    if (prevGap > 0 && g <= 0) start = crossing;
    if (prevGap <= 0 && g > 0) end = crossing;
    prevGap = g;
  }
  EXPECT_GT(start, 0);
  EXPECT_GT(end, 0);
  const double vOut = (w.particles().velocity[1] - w.particles().velocity[0]).x();
  return {vOut / (2 * v), end - start};
}

TEST(Scenario, BinaryImpactRestitutionAndDuration) {
  // dt = t_c/50, and contacts starting anywhere within a step (the phase), including
  // exactly on a step: restitution within 1% and duration within 2% for every e. The force
  // lasts t_c; the bodies then coast out of the overlap it leaves, 2 beta / omega0 more
  // (linearContactDuration), so the overlap lasts t_c (1 + 2 beta / tau).
  const double tc = 1e-4;
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.9, 1.0})
    for (double phase : {0.0, 0.25, 0.5, 0.75}) {
      const ImpactResult r = binaryImpact(e, tc, 50, phase);
      const double beta = dampingRatioFromRestitution(e);
      const double overlapTime = tc * (1 + 2 * beta / linearContactDuration(beta));
      EXPECT_NEAR(r.restitution, e, 0.01 * e) << "e = " << e << ", phase " << phase;
      EXPECT_NEAR(r.duration, overlapTime, 0.02 * tc) << "e = " << e << ", phase " << phase;
    }
}

TEST(Scenario, BinaryImpactRestitutionConvergesAtSecondOrder) {
  // The dashpot acts on the fraction of each step in contact, so the error in e falls
  // by 4 when dt halves (charging whole steps would make it first order, 2x).
  const double tc = 1e-4, e = 0.3;
  const double err50 = std::abs(binaryImpact(e, tc, 50, 0.3).restitution - e);
  const double err100 = std::abs(binaryImpact(e, tc, 100, 0.3).restitution - e);
  EXPECT_NEAR(err50 / err100, 4.0, 0.5);
}

TEST(Scenario, SlidingSphereEndsRollingAtFiveSeventhsOfV0) {
  // A sphere launched without spin slides, friction spins it up, and it rolls at
  // v = 5/7 v0 once v = omega R (angular momentum about the contact point is conserved).
  const double mu = 0.3, v0 = 1.0, R = 0.005, tc = 1e-4;
  SceneDef s = twoMaterialScene(tc, 0.5, mu);
  s.gravity = Vec3(0, 0, -9.81);
  s.planes.push_back(PlaneDef{Vec3::UnitZ(), Vec3::Zero(), "steel"});
  s.particles = {ball(Vec3(0, 0, R), Vec3(v0, 0, 0))};
  World w(s);
  const double tRoll = 2 * v0 / (7 * mu * 9.81);
  while (w.time() < 1.5 * tRoll) w.step();
  const Particles& p = w.particles();
  EXPECT_NEAR(p.velocity[0].x(), 5.0 / 7.0 * v0, 0.01 * 5.0 / 7.0 * v0);
  // Rolling without slip on a floor below: v = omega_y R.
  EXPECT_NEAR(w.particles().omegaWorld(0).y() * R, p.velocity[0].x(), 0.01 * v0);
  EXPECT_LT(std::abs(p.velocity[0].y()), 1e-9);
}

TEST(Scenario, FreeFallIsExact) {
  SceneDef s = twoMaterialScene(1e-4, 0.5, 0.3);
  s.gravity = Vec3(0, 0, -9.81);
  const Vec3 x0(0.01, 0.02, 1.0), v0(0.3, -0.1, 2.0);
  s.particles = {ball(x0, v0, Vec3(1.0, 2.0, 3.0))};
  s.timeStep = 0.4e-4;
  World w(s);
  for (int k = 0; k < 5000; ++k) w.step();
  const double t = w.time();
  const Vec3 x = x0 + v0 * t + 0.5 * s.gravity * t * t;
  EXPECT_LT((w.particles().position[0] - x).norm(), 1e-12 * x.norm());
  EXPECT_LT((w.particles().velocity[0] - (v0 + s.gravity * t)).norm(), 1e-12);
  // A sphere spins freely at constant angular velocity.
  EXPECT_LT((w.particles().omegaWorld(0) - Vec3(1.0, 2.0, 3.0)).norm(), 1e-12);
}

TEST(Scenario, TimeStepBeyondHalfTheCollisionTimeIsRefused) {
  SceneDef s = twoMaterialScene(1e-4, 0.5, 0.3);
  s.particles = {ball(Vec3::Zero(), Vec3::Zero())};
  s.timeStep = 0.49e-4;  // just below the bound: allowed, with the tenth's warning
  EXPECT_NO_THROW(World{s});
  s.timeStep = 0.51e-4;
  try {
    World w(s);
    ADD_FAILURE() << "a step of 0.51 t_c was accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("simulation.time_step"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("give at most 5e-05 s"), std::string::npos) << e.what();
  }
}

TEST(Scenario, TimeStepAboveATenthOfTheCollisionTimeIsWarnedAbout) {
  SceneDef s = twoMaterialScene(1e-4, 0.5, 0.3);
  s.particles = {ball(Vec3::Zero(), Vec3::Zero())};
  s.timeStep = 1e-4 / 50;
  EXPECT_TRUE(World(s).warnings().empty());
  s.timeStep = 1e-4 / 5;
  const World w(s);
  ASSERT_EQ(w.warnings().size(), 1u);
  EXPECT_NE(w.warnings()[0].find("collision time"), std::string::npos);
  // The automatic step is the stated fraction of t_c.
  s.timeStep = 0;
  s.timeStepFraction = 0.02;
  EXPECT_NEAR(World(s).timeStep(), 0.02 * 1e-4, 1e-18);
}

TEST(ForceLaw, StiffnessAndDampingFromCollisionTime) {
  for (double e : {0.01, 0.3, 0.9, 1.0}) {
    const double m = 1e-3, tc = 1e-4;
    const double k = stiffnessFromCollisionTime(tc, m, e);
    const double beta = dampingRatioFromRestitution(e);
    EXPECT_NEAR(collisionTime(k, m, beta), tc, 1e-12 * tc);
    EXPECT_NEAR(restitutionFromDampingRatio(beta), e, 1e-12);
  }
  // Without a clamp e = 0.3 would need beta = 0.358; the clamp lets the bodies part sooner
  // and faster, so it takes more damping.
  EXPECT_NEAR(dampingRatioFromRestitution(0.3), 0.4972, 1e-4);
  EXPECT_EQ(dampingRatioFromRestitution(1.0), 0.0);
  EXPECT_NEAR(restitutionFromDampingRatio(1.0), std::exp(-2.0), 1e-12);
  // e = 0 is out of reach of a clamped dashpot; it is taken as the smallest e.
  EXPECT_EQ(dampingRatioFromRestitution(0.0), dampingRatioFromRestitution(kMinimumRestitution));
}

// The closed forms of the clamped linear law against its brute-force twin: the dimensionless
// impact x'' = min(-x - 2 beta x', 0) integrated with small RK4 steps, under-, critically
// and over-damped. tau is where the force ends, e the speed after it.
TEST(ForceLaw, ClampedLinearImpactMatchesItsIntegration) {
  for (double beta : {0.05, 0.3, 0.7, 1.0, 1.6, 6.0}) {
    auto acc = [beta](double x, double v) { return std::min(-x - 2 * beta * v, 0.0); };
    const double h = 1e-5;
    double x = 0, v = 1, t = 0;
    while (t < 1e-3 || acc(x, v) < 0) {  // until the force has ended
      const double k1x = v, k1v = acc(x, v);
      const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
      const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
      const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
      x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      t += h;
    }
    // The end is found to within a step h; the speed no longer changes after it.
    EXPECT_NEAR(t, linearContactDuration(beta), 1.5 * h) << "beta " << beta;
    EXPECT_NEAR(-v, restitutionFromDampingRatio(beta), 1e-6) << "beta " << beta;
    EXPECT_NEAR(x, -2 * beta * v, 1e-4) << "beta " << beta;  // the overlap left to coast out of
  }
}

// The normal force never pulls: a contact parting faster than its spring can push has
// no normal force, and so no friction either.
TEST(ForceLaw, NormalForceIsClampedAtZero) {
  for (const ContactModel model : {ContactModel::Linear, ContactModel::HertzMindlin}) {
    ContactLaw law;
    law.model = model;
    law.kn = 1e4;
    law.kt = 2e3;
    law.beta = dampingRatioFromRestitution(0.3);
    law.eStar = 1e8;
    law.gStar = 4e7;
    law.alpha = hertzDampingFromRestitution(0.3);
    law.mu = 0.5;
    ContactGeometry g;
    g.normal = Vec3::UnitZ();
    g.overlap = 1e-7;
    Vec3 xi = Vec3::Zero();
    const ContactKinematics parting{Vec3(0.01, 0, 1.0), 1e-3, 0.002};
    EXPECT_EQ(contactForce(law, g, parting, 1e-6, xi), Vec3::Zero());
    const ContactKinematics closing{Vec3(0.01, 0, -1.0), 1e-3, 0.002};
    EXPECT_GT(contactForce(law, g, closing, 1e-6, xi).z(), 0.0);
  }
}

// A body of edge 1 cm falling at 0.5 m/s, frictionless, on a corner that lies off the
// vertical through its centre; dt 0: the automatic step.
SceneDef cornerScene(ShapeType type, double e, double dt) {
  SceneDef s;
  s.sourceFile = "test";
  s.gravity = Vec3::Zero();
  s.materials = {MaterialDef{"glass", 2500.0}};
  InteractionDef d;
  d.materialA = d.materialB = "glass";
  d.collisionTime = 1e-4;
  d.restitution = e;
  d.friction = 0.0;
  s.interactions.push_back(d);
  ShapeDef body;
  body.name = "body";
  body.type = type;
  body.edges = Vec3::Constant(0.01);
  body.edge = 0.01;
  s.shapes.push_back(body);
  s.planes.push_back(PlaneDef{Vec3::UnitZ(), Vec3::Zero(), "glass"});
  s.timeStep = dt;
  s.endTime = 0.01;
  const Quat q = Quat(Eigen::AngleAxisd(0.5, Vec3::UnitX())) * Quat(Eigen::AngleAxisd(0.3, Vec3::UnitY()));
  ParticleDef p;
  p.shape = "body";
  p.material = "glass";
  p.orientation = q;
  p.velocity = Vec3(0, 0, -0.5);
  s.particles.push_back(p);
  {
    // Place the lowest point 1e-5 m above the plane.
    World probe(s);
    const geometry::Shape& shape = probe.shapes()[0];
    const Vec3 corner = q * shape.support(q.conjugate() * Vec3(0, 0, -1));
    s.particles[0].position = Vec3(0, 0, 1e-5 - corner.z());
  }
  return s;
}

// The corner's velocity along the normal after the impact, as a fraction of its impact speed.
double cornerImpact(const SceneDef& s) {
  World w(s);
  const Particles& ps = w.particles();
  bool touched = false;
  while (w.time() < s.endTime && !(touched && w.contacts().empty())) {
    w.step();
    touched = touched || !w.contacts().empty();
  }
  EXPECT_TRUE(touched);
  const geometry::Shape& shape = w.shapes()[0];
  const Vec3 r = ps.orientation[0] * shape.support(ps.orientation[0].conjugate() * Vec3(0, 0, -1));
  return (ps.velocity[0] + ps.omegaWorld(0).cross(r)).z() / 0.5;
}

// A cube falling on a corner that lies off the vertical through its centre: the impact turns
// it, so the corner meets a body much lighter than the cube. The dashpot, set from that
// effective mass, gives the corner the restitution e along the normal (frictionless, so
// that only the normal impulse acts); set from the cube's mass, it overdamped the corner,
// which left at 0.23, 0.42 and 0.76 of its impact speed for e = 0.3, 0.5 and 0.8 (its
// effective mass is 0.57 of the cube's). The bound, 0.01 of the impact speed, allows for the
// cube turning during the impact, which changes the corner's arm and so its effective mass.
TEST(ContactLaw, CornerImpactHasTheRestitutionAtTheCorner) {
  for (double e : {0.3, 0.5, 0.8}) {
    const double after = cornerImpact(cornerScene(ShapeType::Cuboid, e, 1e-4 / 50));
    std::printf("e = %.2f: the corner leaves at %.4f of its impact speed\n", e, after);
    EXPECT_NEAR(after, e, 0.01) << e;
  }
}

// The automatic step is a fraction of the shortest contact, at the least mass a surface
// point presents: on a plane, a cube's corner meets the contact as 0.26 of the cube (1/4 if
// sharp), a tetrahedron's as 0.14, so their contacts last sqrt of that of the nominal t_c
// and the step is 0.05 of that. Their corners keep the restitution of t_c/50 (it hardly
// depends on the step: within 0.01 up to 0.05 t_c). A sphere's step is 0.05 of its
// collision time, where the head-on restitution is within 0.005 (0.0011 at the former
// 0.025 of t_c): that bound sets the fraction.
TEST(ContactLaw, AutomaticStepResolvesTheShortestContact) {
  for (ShapeType type : {ShapeType::Cuboid, ShapeType::Tetrahedron})
    for (double e : {0.3, 0.5, 0.8}) {
      const SceneDef s = cornerScene(type, e, 0.0);
      const World w(s);
      const double ratio = geometry::surfaceMassRatio(w.shapes()[0]);
      EXPECT_LT(ratio, type == ShapeType::Cuboid ? 0.27 : 0.15);
      EXPECT_NEAR(w.minCollisionTime(), 1e-4 * std::sqrt(ratio), 1e-12);
      EXPECT_NEAR(w.timeStep(), 0.05 * w.minCollisionTime(), 1e-18);
      EXPECT_NEAR(cornerImpact(s), e, 0.01) << (type == ShapeType::Cuboid ? "cube" : "tetrahedron") << ", e = " << e;
    }
  SceneDef s = twoMaterialScene(1e-4, 0.5, 0.0);
  s.timeStep = 0;
  s.particles = {ball(Vec3::Zero(), Vec3::Zero())};
  const World w(s);
  EXPECT_NEAR(w.timeStep(), 0.05 * w.minCollisionTime(), 1e-18);
  EXPECT_NEAR(w.minCollisionTime(), 1e-4, 1e-12);  // spheres: the nominal time
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.9})
    for (double phase : {0.0, 0.25, 0.5, 0.75})
      EXPECT_NEAR(binaryImpact(e, 1e-4, 20, phase).restitution, e, 0.005) << "e = " << e << ", phase " << phase;
}


// A fixed particle is a support: it does not move, and a ball dropped on it bounces off it
// with the restitution of a wall (its partner counts as infinitely heavy).
TEST(ContactLaw, FixedParticleIsAnImmovableSupport) {
  const double tc = 1e-4, e = 0.6;
  SceneDef s = twoMaterialScene(tc, e, 0.0);
  ParticleDef support = ball(Vec3::Zero(), Vec3(0.3, 0, 0));
  support.fixed = true;
  s.particles = {support, ball(Vec3(0, 0, 0.0105), Vec3(0, 0, -0.5))};
  World w(s);
  while (w.time() < 0.01) w.step();
  EXPECT_EQ(w.particles().position[0], Vec3::Zero());
  EXPECT_EQ(w.particles().velocity[0], Vec3::Zero());
  // e from the rebound speed; the stiffness was set for a pair of equal balls, so the
  // contact with the fixed one is longer but the restitution is the same.
  EXPECT_NEAR(w.particles().velocity[1].z() / 0.5, e, 0.01);
}

// Rolling resistance: a sphere rolling on a plane meets the torque mu_r R m g, and with
// friction enough to keep it rolling decelerates at a = mu_r g / (1 + I / (m R^2)) =
// 5/7 mu_r g; it then stops and stays.
TEST(ContactLaw, RollingResistanceDeceleratesARollingSphereAtFiveSeventhsMuRG) {
  const double tc = 1e-3, R = 0.005, v0 = 0.5, muR = 0.05, g = 9.81;
  SceneDef s = twoMaterialScene(tc, 0.5, 0.5);
  for (InteractionDef& d : s.interactions) d.rollingFriction = muR;
  s.gravity = Vec3(0, 0, -g);
  PlaneDef floor;
  floor.material = "steel";
  s.planes = {floor};
  s.particles = {ball(Vec3(0, 0, R), Vec3(v0, 0, 0), Vec3(0, v0 / R, 0))};
  World w(s);
  auto speedAt = [&](double t) {
    while (w.time() < t - 0.5 * w.timeStep()) w.step();
    return w.particles().velocity[0].x();
  };
  const double v1 = speedAt(0.2), v2 = speedAt(0.8);
  const double expected = 5.0 / 7.0 * muR * g;
  EXPECT_NEAR((v1 - v2) / 0.6, expected, 0.02 * expected);
  // Stopped by v0 / a = 1.43 s; at rest it does not creep.
  speedAt(2.0);
  const double x = w.particles().position[0].x();
  speedAt(2.5);
  EXPECT_LT(std::abs(w.particles().velocity[0].x()), 1e-4);
  EXPECT_LT(std::abs(w.particles().position[0].x() - x), 1e-6);
}

// Cundall's local damping takes alpha |F| off each force component against the motion: in
// free fall the body accelerates at (1 - alpha) g.
TEST(ContactLaw, LocalDampingSlowsFreeFallToOneMinusAlphaG) {
  SceneDef s = twoMaterialScene(1e-4, 0.5, 0.3);
  s.gravity = Vec3(0, 0, -9.81);
  s.localDamping = 0.3;
  s.particles = {ball(Vec3(0, 0, 1), Vec3(0, 0, -0.1))};
  World w(s);
  while (w.time() < 0.1 - 0.5 * w.timeStep()) w.step();
  EXPECT_NEAR(w.particles().velocity[0].z(), -0.1 - 0.7 * 9.81 * w.time(), 1e-9);
}

// A cube spinning face down on a plane: friction over its face resists the turn with the
// moment mu m g 0.94 sqrt(J), J = w^2 / 6 the polar moment per area of the touching square of
// side w (the face less the rounding), so it stops after omega0 I_z / that moment, and stays
// stopped. Without the twisting friction (a force at one point, the centre) nothing slows it.
TEST(ContactLaw, TwistingFrictionStopsASpinningCubeAsCoulombSays) {
  const double L = 0.01, mu = 0.5, omega0 = 5.0;
  SceneDef s;
  s.sourceFile = "test";
  s.materials = {MaterialDef{"glass", 2500.0}};
  InteractionDef d;
  d.materialA = d.materialB = "glass";
  d.collisionTime = 1e-4;
  d.restitution = 0.3;
  d.friction = mu;
  s.interactions.push_back(d);
  ShapeDef body;
  body.name = "cube";
  body.type = ShapeType::Cuboid;
  body.edges = Vec3::Constant(L);
  s.shapes.push_back(body);
  s.planes.push_back(PlaneDef{Vec3::UnitZ(), Vec3::Zero(), "glass"});
  s.timeStep = 1e-4 / 50;
  s.endTime = 1.0;
  ParticleDef p;
  p.shape = "cube";
  p.material = "glass";
  p.angularVelocity = Vec3(0, 0, omega0);
  // Resting on its face, pressed in by its weight: m g / kn with kn from t_c (two cubes meet).
  const geometry::Shape cube = geometry::makeCuboid("cube", Vec3::Constant(L));
  const double mass = 2500.0 * cube.volume;
  const double kn = stiffnessFromCollisionTime(1e-4, 0.5 * mass, 0.3);
  p.position = Vec3(0, 0, 0.5 * L - mass * 9.81 / kn);
  s.particles.push_back(p);
  World w(s);
  const double w2 = L - 2 * cube.rounding;
  const double moment = mu * mass * 9.81 * 0.94 * std::sqrt(w2 * w2 / 6);
  const double iz = 2500.0 * cube.principalMoments.z();
  const double expected = omega0 * iz / moment;
  double stopped = -1;
  while (w.time() < 2 * expected) {
    w.step();
    if (stopped < 0 && w.particles().omegaWorld(0).z() <= 0) stopped = w.time();
  }
  std::printf("stopped at %.5f s, Coulomb's moment says %.5f s; turning at %.3g rad/s at %.3f s\n", stopped,
              expected, w.particles().omegaWorld(0).z(), w.time());
  EXPECT_NEAR(stopped, expected, 0.02 * expected);
  EXPECT_LT(std::abs(w.particles().omegaWorld(0).z()), 1e-3 * omega0);
}

}  // namespace
}  // namespace cdem
