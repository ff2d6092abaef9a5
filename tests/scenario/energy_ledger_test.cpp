// The energy ledger (World::energy) and the contact-work diagnostic against what each must
// show: round-off for a linear spring that stays closed, a residual that falls as the step's
// square for a damped one, nothing put in by resting bodies, a checkpoint that continues the
// sums bit for bit, and, for a contact point that is not the gradient of a potential (EPA's
// witness), the contacts that put energy in.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "cdem/geometry/shape.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

constexpr double kEdge = 0.01;  // m

// One glass body on a glass floor, at collision time tc and step tc / stepsPerTc.
SceneDef bodyOnFloor(ShapeType type, double e, double mu, double tc, double stepsPerTc) {
  SceneDef s;
  s.sourceFile = "test";
  s.materials = {MaterialDef{"glass", 2500.0}};
  InteractionDef law;
  law.materialA = law.materialB = "glass";
  law.collisionTime = tc;
  law.restitution = e;
  law.friction = mu;
  s.interactions.push_back(law);
  ShapeDef d;
  d.name = "body";
  d.type = type;
  d.radius = 0.5 * kEdge;
  d.edges = Vec3::Constant(kEdge);
  s.shapes.push_back(d);
  PlaneDef floor;
  floor.material = "glass";
  s.planes.push_back(floor);
  s.timeStep = tc / stepsPerTc;
  s.outputInterval = 0;
  s.endTime = 1.0;
  return s;
}

ParticleDef body(const Vec3& x, const Vec3& v = Vec3::Zero()) {
  ParticleDef p;
  p.shape = "body";
  p.material = "glass";
  p.position = x;
  p.velocity = v;
  return p;
}

double mgL(const World& w) {
  double m = 0;
  for (double mass : w.particles().mass) m += mass;
  return m * 9.81 * kEdge;
}

// A linear spring that never opens, undamped and frictionless, with the crown's depth
// linear in the height (a face kept level): the leapfrog changes its own kinetic energy by
// exactly the trapezoidal work of its forces, and that work is the spring's and gravity's
// potential change to the last bit, so the residual is round-off of the energies summed.
TEST(EnergyLedger, ClosesToRoundOffForALinearSpringThatStaysClosed) {
  const double tc = 5e-4;
  // The law's stiffness refers to two bodies meeting (reduced mass m/2), e = 1: kn =
  // (m/2) (pi / tc)^2, so the body rests pressed in by m g / kn = 2 g (tc / pi)^2.
  const double resting = 2 * 9.81 * tc * tc / (kPi * kPi);
  for (ShapeType type : {ShapeType::Sphere, ShapeType::Cuboid}) {
    SceneDef s = bodyOnFloor(type, 1.0, 0.0, tc, 50);
    // At rest, pressed in by 1.5 times its resting depth: it bounces between 0.5 and 1.5 of it.
    s.particles.push_back(body(Vec3(0, 0, 0.5 * kEdge - 1.5 * resting)));
    World w(s);
    double worst = 0, scale = 0, least = 1e300;
    for (int i = 0; i < 20000; ++i) {
      w.step();
      const EnergyLedger e = w.energy();
      worst = std::max(worst, std::abs(e.residual));
      scale = std::max(scale, std::abs(e.potential) + e.kinetic + e.elastic());
      least = std::min(least, e.contacts.normalElastic);
    }
    std::printf("%s: largest |residual| %.3g J of energies up to %.3g J; the spring held at least %.3g J\n",
                type == ShapeType::Sphere ? "sphere" : "cube", worst, scale, least);
    // The spring never opened (it holds at least a tenth of its resting energy).
    EXPECT_GT(least, 0.1 * 0.5 * (9.81 * w.particles().mass[0]) * resting);
    EXPECT_LT(worst, 1e-14 * scale);
  }
}

// A damped, frictional body landing: the residual is the step's error in charging each
// loss at the step's velocities, second order in dt, against what was dissipated.
TEST(EnergyLedger, ResidualOfADampedLandingFallsAsTheStepSquared) {
  const double tc = 5e-4;
  double ratio[2];
  for (int k = 0; k < 2; ++k) {
    SceneDef s = bodyOnFloor(ShapeType::Cuboid, 0.3, 0.5, tc, 50 * (k + 1));
    s.particles.push_back(body(Vec3(0, 0, 0.5 * kEdge + 1e-4), Vec3(0.05, 0, 0)));
    World w(s);
    while (w.time() < 0.05) w.step();
    const EnergyLedger e = w.energy();
    ratio[k] = std::abs(e.residual) / e.dissipated();
    std::printf("t_c / %d: residual %.3g J, dissipated %.3g J (friction %.3g J), ratio %.3g\n", 50 * (k + 1),
                e.residual, e.dissipated(), e.contacts.friction, ratio[k]);
    EXPECT_GT(e.contacts.friction, 0.0) << "it slid";
  }
  EXPECT_LT(ratio[0], 1e-3);
  // Second order: about a quarter with half the step (a first-order error would halve).
  EXPECT_GT(ratio[0] / ratio[1], 3.0);
  EXPECT_LT(ratio[0] / ratio[1], 6.0);
}

// Four cubes, each offset by a fifth of the edge from the one below in a direction turning by
// a radian a level, loaded by gravity over 0.2 s.
SceneDef spiralTower(const ContactPointOptions& point) {
  SceneDef s = bodyOnFloor(ShapeType::Cuboid, 0.3, 0.5, 5e-4, 50);
  s.gravityRamp = 0.2;
  s.contactPoint = point;
  Vec3 at(0, 0, 0.5 * kEdge);
  for (int k = 0; k < 4; ++k) {
    if (k > 0) at += Vec3(0.2 * kEdge * std::cos(k), 0.2 * kEdge * std::sin(k), kEdge);
    s.particles.push_back(body(at));
  }
  return s;
}

// At rest, statics holds the tower with the contacts' springs alone: over the last window,
// no contact puts energy in beyond round-off (1e-11 of m g L, what 5e4 steps' sums of work
// that small leave), the residual stays, and the kinetic energy is gone.
TEST(EnergyLedger, ATowerAtRestPutsNoEnergyIn) {
  World w(spiralTower(ContactPointOptions{}));
  w.watchContactWork(0.5);
  while (w.time() < 1.0) w.step();
  const double before = w.energy().residual;
  while (w.time() < 1.5 - 0.5 * w.timeStep()) w.step();
  const World::ContactWorkWindow& win = w.contactWork();
  ASSERT_NEAR(win.start, 1.0, 1e-9);
  ASSERT_EQ(win.contacts.size(), 4u);  // the floor's and three between the cubes
  const double scale = mgL(w);
  for (const ContactWork& c : win.contacts) {
    EXPECT_LT(std::abs(c.injected()), 1e-11 * scale) << c.a << "-" << c.b;
    EXPECT_LT(std::abs(c.work), 1e-11 * scale) << c.a << "-" << c.b;
  }
  const EnergyLedger e = w.energy();
  std::printf("over [1, 1.5] s: residual %.3g of m g L, most injected by a contact %.3g, kinetic %.3g\n",
              (e.residual - before) / scale, win.contacts.front().injected() / scale, e.kinetic / scale);
  EXPECT_LT(std::abs(e.residual - before), 1e-12 * scale);
  EXPECT_LT(e.kinetic, 1e-12 * scale);
}

// EPA's witness point jumps between corners of the touching area, so its force is no
// potential's gradient: the same tower keeps moving, the residual grows, and the diagnostic
// names the contacts that put the energy in; what they put in is the residual's growth.
TEST(EnergyLedger, TheDiagnosticNamesTheContactsThatPutEnergyIn) {
  ContactPointOptions epa;
  epa.method = ContactPointMethod::Epa;
  World w(spiralTower(epa));
  w.watchContactWork(0.25);
  while (w.time() < 0.5) w.step();
  const double before = w.energy().residual;
  while (w.time() < 0.75 - 0.5 * w.timeStep()) w.step();
  const World::ContactWorkWindow& win = w.contactWork();
  ASSERT_NEAR(win.start, 0.5, 1e-9);
  const double scale = mgL(w);
  double sum = 0;
  for (const ContactWork& c : win.contacts) sum += c.injected();
  const double grown = w.energy().residual - before;
  std::printf("epa over [0.5, 0.75] s: the most injected by a contact %.3g of m g L (%d-%d), all %.3g, the "
              "residual grew by %.3g\n",
              win.contacts.front().injected() / scale, win.contacts.front().a, win.contacts.front().b,
              sum / scale, grown / scale);
  EXPECT_GT(win.contacts.front().injected(), 1e-4 * scale);
  EXPECT_NEAR(sum, grown, 0.01 * std::abs(grown));
}

// A checkpoint holds the ledger's sums: a restored world goes on to the same terms, bit for
// bit.
TEST(EnergyLedger, ARestartContinuesItsSumsBitForBit) {
  World a(spiralTower(ContactPointOptions{}));
  for (int i = 0; i < 3000; ++i) a.step();
  const std::string state = a.saveState();
  for (int i = 0; i < 3000; ++i) a.step();
  World b(spiralTower(ContactPointOptions{}));
  b.restoreState(state);
  for (int i = 0; i < 3000; ++i) b.step();
  const EnergyLedger ea = a.energy(), eb = b.energy();
  EXPECT_EQ(ea.residual, eb.residual);
  EXPECT_EQ(ea.dissipated(), eb.dissipated());
  EXPECT_EQ(ea.externalWork, eb.externalWork);
  EXPECT_EQ(ea.elastic(), eb.elastic());
}

}  // namespace
}  // namespace cdem
