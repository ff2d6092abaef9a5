// Hertz-Mindlin contacts against the benchmarks of Chung & Ooi (Granular Matter 13, 2011,
// 643-656), tests 1 to 3, and Tsuji's damping against its restitution.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "cdem/contact/force_law.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

SceneDef hertzScene(double E, double nu, double rho, double R, double e) {
  SceneDef s;
  s.sourceFile = "test";
  s.gravity = Vec3::Zero();
  MaterialDef m{"solid", rho, E, nu};
  MaterialDef wall{"rigid", 1.0, std::numeric_limits<double>::infinity(), 0.0};
  s.materials = {m, wall};
  for (const char* other : {"solid", "rigid"}) {
    InteractionDef d;
    d.materialA = "solid";
    d.materialB = other;
    d.model = ContactModelDef::HertzMindlin;
    d.restitution = e;
    d.friction = 0.0;
    s.interactions.push_back(d);
  }
  ShapeDef ball;
  ball.name = "ball";
  ball.type = ShapeType::Sphere;
  ball.radius = R;
  s.shapes = {ball};
  s.endTime = 1.0;
  return s;
}

ParticleDef ballAt(const Vec3& x, const Vec3& v) {
  ParticleDef p;
  p.shape = "ball";
  p.material = "solid";
  p.position = x;
  p.velocity = v;
  return p;
}

struct Impact {
  double peakForce = 0;    // N
  double peakOverlap = 0;  // m
  double duration = 0;     // s
  double restitution = 0;  // normal speed out / in
};

// Runs until the contact has ended; the force and overlap are those of the (only) contact,
// its start and end located by linear interpolation of the overlap between steps.
Impact run(SceneDef s, double dt, double speedIn, const std::function<double(const World&)>& normalSpeed) {
  s.timeStep = dt;
  World w(s);
  Impact r;
  double prev = -1, start = -1, end = -1;
  while (end < 0 && w.time() < 0.1) {
    w.step();
    double overlap = -1;
    for (const ContactRecord& c : w.contacts()) {
      overlap = c.geometry.overlap;
      r.peakForce = std::max(r.peakForce, c.force.norm());
    }
    if (overlap < 0) {  // no touching contact: the gap is not tracked, the end is
      if (prev > 0) end = w.time() - w.timeStep();
    } else {
      r.peakOverlap = std::max(r.peakOverlap, overlap);
      if (prev < 0) start = w.time() - w.timeStep();
    }
    prev = overlap;
  }
  EXPECT_GE(start, 0.0);
  EXPECT_GT(end, start);
  r.duration = end - start;
  r.restitution = normalSpeed(w) / speedIn;
  std::printf("peak force %.5g N, peak overlap %.5g m, duration %.5g s, restitution %.5f\n",
              r.peakForce, r.peakOverlap, r.duration, r.restitution);
  return r;
}

// Test 1: two glass spheres head on, R = 0.010 m, +-10 m/s, e = 1. Published: peak force
// 10.70 kN, total overlap 274 um, contact time 40.3 us. The contact's start and end are
// known to a step (dt = 40 ns, 1e-3 of the contact), well inside 1%.
TEST(HertzMindlin, ChungOoiTest1TwoSpheresHeadOn) {
  const double R = 0.010, v = 10.0;
  SceneDef s = hertzScene(48e9, 0.20, 2800, R, 1.0);
  s.particles = {ballAt(Vec3(-R - 1e-7, 0, 0), Vec3(v, 0, 0)), ballAt(Vec3(R + 1e-7, 0, 0), Vec3(-v, 0, 0))};
  const Impact r = run(s, 4e-8, 2 * v, [](const World& w) {
    return (w.particles().velocity[1] - w.particles().velocity[0]).x();
  });
  EXPECT_NEAR(r.peakForce, 10.70e3, 0.01 * 10.70e3);
  EXPECT_NEAR(r.peakOverlap, 274e-6, 0.01 * 274e-6);
  EXPECT_NEAR(r.duration, 40.3e-6, 0.01 * 40.3e-6);
  EXPECT_NEAR(r.restitution, 1.0, 0.01);
}

// Test 2: an aluminium-alloy sphere on a rigid plane, R = 0.10 m, 0.2 m/s. Published:
// 11.37 kN, 49.7 um, 732 us.
TEST(HertzMindlin, ChungOoiTest2SphereOnRigidPlane) {
  const double R = 0.10, v = 0.2;
  SceneDef s = hertzScene(70e9, 0.30, 2699, R, 1.0);
  PlaneDef plane;
  plane.material = "rigid";
  s.planes = {plane};
  s.particles = {ballAt(Vec3(0, 0, R + 1e-7), Vec3(0, 0, -v))};
  const Impact r = run(s, 5e-7, v, [](const World& w) { return w.particles().velocity[0].z(); });
  EXPECT_NEAR(r.peakForce, 11.37e3, 0.01 * 11.37e3);
  EXPECT_NEAR(r.peakOverlap, 49.7e-6, 0.01 * 49.7e-6);
  EXPECT_NEAR(r.duration, 732e-6, 0.01 * 732e-6);
}

// Test 3: normal impact on a plane with e_in from 0 to 1 gives e_out = e_in (within 1%; at
// e_in = 0 the rebound is below 1% of the impact speed). Glass sphere of test 1 at 3.9 m/s,
// the benchmark's speed.
TEST(HertzMindlin, ChungOoiTest3RestitutionOutEqualsIn) {
  const double R = 0.010, v = 3.9;
  for (double e : {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0}) {
    SceneDef s = hertzScene(48e9, 0.20, 2800, R, e);
    PlaneDef plane;
    plane.material = "rigid";
    s.planes = {plane};
    s.particles = {ballAt(Vec3(0, 0, R + 1e-7), Vec3(0, 0, -v))};
    const Impact r = run(s, 2e-8, v, [](const World& w) { return w.particles().velocity[0].z(); });
    if (e == 0.0) EXPECT_LT(r.restitution, 0.01);
    else EXPECT_NEAR(r.restitution, e, 0.01 * e) << "e = " << e;
  }
}

// Mindlin's tangential spring: at overlap delta a tangential displacement xi (below the
// Coulomb limit) gives F_t = -8 G* sqrt(R* delta) xi; beyond it |F_t| = mu F_n.
TEST(HertzMindlin, MindlinTangentialStiffnessAndCoulombLimit) {
  ContactLaw law;
  law.model = ContactModel::HertzMindlin;
  law.eStar = 25e9;
  law.gStar = 10e9;
  law.mu = 0.3;
  ContactGeometry g;
  g.normal = Vec3::UnitZ();
  g.overlap = 1e-6;
  const double rStar = 0.005, dt = 1e-7;
  const ContactKinematics k{Vec3(1e-3, 0, 0), 0.01, rStar};  // slides at 1 mm/s along x
  Vec3 xi = Vec3::Zero();
  const double kt = 8 * law.gStar * std::sqrt(rStar * g.overlap);
  const double fn = 4.0 / 3.0 * law.eStar * std::sqrt(rStar) * std::pow(g.overlap, 1.5);
  Vec3 f = contactForce(law, g, k, dt, xi);
  EXPECT_NEAR(f.z(), fn, 1e-9 * fn);
  EXPECT_NEAR(f.x(), -kt * 1e-3 * dt, 1e-9 * kt * 1e-3 * dt);
  for (int i = 0; i < 100000; ++i) f = contactForce(law, g, k, dt, xi);
  EXPECT_NEAR(f.x(), -law.mu * fn, 1e-9 * fn);
}

// Tsuji's alpha: 0 for e = 1, growing as e falls; e(alpha) is what the calibration inverts.
TEST(HertzMindlin, TsujiDampingFallsWithRestitution) {
  EXPECT_EQ(hertzDampingFromRestitution(1.0), 0.0);
  double previous = 0;
  for (double e : {0.9, 0.7, 0.5, 0.3, 0.1}) {
    const double a = hertzDampingFromRestitution(e);
    EXPECT_GT(a, previous) << e;
    previous = a;
  }
}

// The Hertz duration formula against test 1's published contact time.
TEST(HertzMindlin, CollisionTimeFormula) {
  const double m = 2800 * 4.0 / 3.0 * kPi * 1e-6;  // R = 0.010 m
  const double eStar = 48e9 / (2 * (1 - 0.04));
  EXPECT_NEAR(hertzCollisionTime(eStar, 0.005, 0.5 * m, 20.0), 40.3e-6, 0.005 * 40.3e-6);
}

}  // namespace
}  // namespace cdem
