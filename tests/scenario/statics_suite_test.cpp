// The statics suite with the default contact point (the crowned point). The comfortable cases
// (data/scenes/stability) at their own stiffness; the near-limit ones at the two stiffnesses
// a DEM user runs (t_c 5e-4 s and 1e-4 s for 10 mm glass): every block stands 0.5 degrees
// below its tipping or sliding angle and tips or slides 0.5 degrees above it, overhangs stand
// at 0.97 of the critical value and fall at 1.03, a cube settles from its edge onto a face, a
// cube on an inclined face stands and slides on either side of the friction angle, and towers
// stand and come to rest. The undamped bodies are tested as the step is refined, and the
// other methods where the suite tells them apart. `cdem stability` runs every method at three
// stiffnesses for the chart (docs/stability.md).
#include <gtest/gtest.h>

#include <cstdio>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cdem/validation/statics.h"

namespace cdem {
namespace {

using validation::Outcome;
using validation::StaticsCase;
using validation::StaticsResult;
using validation::StaticsRun;

const std::string kScenes = std::string(CDEM_SOURCE_DIR) + "/data/scenes/stability";

struct Param {
  StaticsCase c;
  double collisionTime;  // s; 0 for a scene file, which sets its own
};

void PrintTo(const Param& p, std::ostream* os) {
  *os << p.c.name;
  if (p.collisionTime > 0) *os << " at t_c " << p.collisionTime << " s";
}

void print(const StaticsResult& r) {
  std::printf("%s (%s) at t_c %g: %s, drift %.2e, tilt %.3f deg, motion %.2e, force %.2e, line %.2e, "
              "energy %.2e%s%s\n",
              r.statics.name.c_str(), validation::methodName(r.options).c_str(), r.collisionTime,
              r.passed ? "passed" : "FAILED", r.drift, r.tiltDegrees, r.motionError, r.forceError, r.lineOffset,
              r.energyError, r.failure.empty() ? "" : ": ", r.failure.c_str());
}

StaticsResult run(const StaticsCase& c, double collisionTime, ContactPointOptions options = {},
                  int stepsPerCollision = 0) {
  StaticsRun how;
  how.options = options;
  if (collisionTime > 0) how.collisionTime = collisionTime;
  how.stepsPerCollision = stepsPerCollision;
  const StaticsResult r = validation::runStaticsCase(c, how);
  print(r);
  return r;
}

// What statics says the watched body does, with the tolerances the suite is judged by
// (sizes are the cube root of the body's volume):
// - stands: moves less than 1 % of its size, turns less than 0.5 deg, and at the end its
//   contact forces balance its weight to 1 % and act on a line within 1 % of its size of
//   its centre of mass;
// - tips: turns past 30 deg;
// - slides: travels as at g (sin theta - mu cos theta), within 2 % from rest on the
//   comfortable incline (35 deg, mu = 0.5: 0.16 g), and 5 % from 0.05 s after gravity is
//   full at 0.5 deg past the friction angle (a hundredth of g, where the same error of the
//   friction force is about fifteen times larger);
// - stops: after v0^2 / (2 mu g) within 2 %;
// - slides and stops without turning 0.5 deg;
// - settles from an edge: comes to rest within 0.05 deg of face down, its forces balanced as
//   when it stands, and never holds more than 1 % of the potential energy it released;
// - a structure at rest: no body moves 1 % of its size, and its kinetic energy over the last
//   0.5 s stays below 1e-9 of its m g L.
void expectWhatStaticsSays(const StaticsCase& c, const StaticsResult& r) {
  ASSERT_EQ(r.failure.rfind("run stopped", 0), std::string::npos) << r.failure;
  switch (c.outcome) {
    case Outcome::Stand:
      EXPECT_LT(r.drift, 0.01) << "stands";
      EXPECT_LT(r.tiltDegrees, 0.5) << "stands";
      EXPECT_LT(r.forceError, 0.01) << "its weight is carried";
      EXPECT_LT(r.lineOffset, 0.01) << "under its centre of mass";
      break;
    case Outcome::Tip:
      EXPECT_GT(r.tiltDegrees, 30.0) << "tips";
      break;
    case Outcome::Slide:
      EXPECT_LT(r.motionError, c.family == "scene" ? 0.02 : 0.05) << "slides as Coulomb says";
      EXPECT_LT(r.tiltDegrees, 0.5) << "slides without tipping";
      break;
    case Outcome::Stop:
      EXPECT_LT(r.motionError, 0.02) << "stops where Coulomb says";
      EXPECT_LT(r.tiltDegrees, 0.5) << "without pitching";
      break;
    case Outcome::Settle:
      EXPECT_LT(r.tiltDegrees, 0.05) << "rests face down";
      EXPECT_LT(r.energyError, 0.01) << "never gains energy";
      EXPECT_LT(r.forceError, 0.01) << "its weight is carried";
      EXPECT_LT(r.lineOffset, 0.01) << "under its centre of mass";
      break;
    case Outcome::Rest:
      EXPECT_LT(r.drift, 0.01) << "no block moves 1 % of its size";
      EXPECT_LT(r.energyError, 1e-9) << "at rest: kinetic energy over the last 0.5 s below 1e-9 of m g L";
      break;
    case Outcome::Conserve:
      EXPECT_LT(r.energyError, 1e-3) << "keeps its mechanical energy";
      break;
  }
  // The suite's own verdict, which `cdem stability` tables, says the same.
  EXPECT_TRUE(r.passed) << r.failure;
}

std::string caseName(const Param& p) {
  std::string name = p.c.name;
  if (p.collisionTime > 0) name += p.collisionTime > 2e-4 ? "_tc5e4" : "_tc1e4";
  for (char& ch : name)
    if (ch == '.') ch = 'p';
  return name;
}

class StaticsSuite : public ::testing::TestWithParam<Param> {};

TEST_P(StaticsSuite, DoesWhatStaticsSays) {
  const Param& p = GetParam();
  const StaticsResult r = run(p.c, p.collisionTime);
  if (p.c.family == "tower") {
    // Statics: the least distance, over the blocks, of the load above from its support's edge.
    const double margin = validation::towerMargin(p.c.tower) / 0.01;
    std::printf("  margin %.3g of the edge\n", margin);
    if (p.c.outcome == Outcome::Tip) {
      EXPECT_LT(margin, 0.0) << "statics says it falls";
    } else {
      EXPECT_GT(margin, 0.0) << "statics says it stands";
    }
  }
  expectWhatStaticsSays(p.c, r);
  EXPECT_EQ(r.centroidFallbacks, 0) << "the crowned point never falls back to the centroid";
}

std::vector<Param> comfortableParams() {
  std::vector<Param> out;
  for (const StaticsCase& c : validation::comfortableCases(kScenes)) out.push_back({c, 0.0});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Comfortable, StaticsSuite, ::testing::ValuesIn(comfortableParams()),
                         [](const auto& p) { return caseName(p.param); });

// The undamped bodies are judged as the step is refined, below.
std::vector<Param> limitParams() {
  std::vector<Param> out;
  for (double tc : {5e-4, 1e-4})
    for (const StaticsCase& c : validation::limitCases())
      if (c.outcome != Outcome::Conserve) out.push_back({c, tc});
  return out;
}

INSTANTIATE_TEST_SUITE_P(NearLimit, StaticsSuite, ::testing::ValuesIn(limitParams()),
                         [](const auto& p) { return caseName(p.param); });

// The towers at the automatic step, run 2 s and judged over the last 0.5 s; the harmonic
// stacks at 1.03 of their critical overhang fall. Left out: the frictionless towers with
// offsets, which no soft contact holds (docs/method.md, and the test after this). Four tall
// ones come to rest after 2 s, on the slow sway of the tower that only the rocking dashpot
// damps, with nothing put in by the contacts: they are judged over the last 0.5 s of 4 s (at
// 2 s they keep 1e-8 to 3e-6 of m g L, at 4 s below 3e-10).
bool restsLate(const std::string& name, double tc) {
  if (tc > 2e-4) return name == "stack8_0.97";
  return name == "tower_spiral10" || name == "stack8_0.9" || name == "stack8_0.95" || name == "stack8_0.97";
}

// At t_c 1e-4 s, five times the steps of 5e-4 s: one of each kind here (a spiral, a turned
// random tower, crossed bricks, a harmonic stack inside its limit and one past it); all of them
// at both in `cdem stability --suite limits` (docs/stability.md).
bool stiffSubset(const std::string& name) {
  return name == "tower_spiral6" || name == "tower_turned1" || name == "tower_bricks5" ||
         name == "stack4_0.97" || name == "stack4_1.03";
}

std::vector<Param> towerParams() {
  std::vector<Param> out;
  for (double tc : {5e-4, 1e-4})
    for (StaticsCase c : validation::towerCases()) {
      if (c.tower.friction == 0) continue;
      if (tc < 2e-4 && !stiffSubset(c.name)) continue;
      if (restsLate(c.name, tc)) c.tower.duration = 4.0;
      out.push_back({c, tc});
    }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Towers, StaticsSuite, ::testing::ValuesIn(towerParams()),
                         [](const auto& p) { return caseName(p.param); });

// A case of the table by name; a name the table lacks fails the test.
StaticsCase caseNamed(const std::vector<StaticsCase>& cases, const std::string& name) {
  for (const StaticsCase& c : cases)
    if (c.name == name) return c;
  throw std::invalid_argument("the statics suite has no case " + name);
}

// The witness point puts the force at a corner of the touching area: a body on a flat face
// is pushed off balance, and the checks catch it where statics is exact. The run itself
// must go to its end, so that what fails is the statics (a force error or a tilt, the
// suite's bounds 1% and 0.5 deg), not a stopped run.
TEST(StaticsSuite, WitnessPointFailsFlatRestingContacts) {
  ContactPointOptions epa;
  epa.method = ContactPointMethod::Epa;
  for (const char* name : {"cube_on_plane", "tower_cubes", "tet_on_plane"}) {
    const StaticsResult r = run(caseNamed(validation::comfortableCases(kScenes), name), 0.0, epa);
    EXPECT_FALSE(r.passed) << name;
    EXPECT_EQ(r.failure.find("run stopped"), std::string::npos) << name << ": " << r.failure;
    EXPECT_TRUE(r.forceError >= 0.01 || r.tiltDegrees >= 0.5 || r.lineOffset >= 0.01)
        << name << ": force error " << r.forceError << ", tilt " << r.tiltDegrees << " deg";
  }
}

// A frictionless cube resting a fifth of its edge off another: its face must tilt to carry
// the load off centre, by about the offset over the crown's rocking radius rho / crownAngle,
// and the force square to the tilted face pushes it outwards, so that it drifts however
// stiff the contact (docs/method.md). The drift follows the compliance: halving the crown
// angle halves it.
TEST(StaticsSuite, FrictionlessTowersDriftInProportionToTheCrownAngle) {
  const StaticsCase c = caseNamed(validation::towerCases(), "tower_spiral2_frictionless");
  ContactPointOptions o;
  const StaticsResult wide = run(c, 5e-4, o);
  o.crownAngle *= 0.5;
  const StaticsResult narrow = run(c, 5e-4, o);
  std::printf("frictionless, a fifth of the edge off: drift %.3g of the edge at crown angle %g, %.3g at %g\n",
              wide.drift, 2 * o.crownAngle, narrow.drift, o.crownAngle);
  EXPECT_GT(wide.drift, 0.01) << "no soft contact holds it";
  EXPECT_NEAR(wide.drift / narrow.drift, 2.0, 0.4);
}

// A frictionless, undamped body rocking on a plane, and one landing on it at 1 m/s, keep
// their energy to 1e-3 as the step resolves the crowned point's sweep across a face (it
// crosses a face within a tilt of 2 crown angles, in a few steps of t_c / 50 when the body
// turns at 10 rad/s): at t_c = 5e-4 s with steps of t_c / 400 they drift by 1e-5 to 7e-5,
// and by 1e-3 to 5e-3 at t_c / 50 (docs/method.md). A model that puts energy in at feature
// changes does not converge: below.
TEST(StaticsSuite, UndampedBodiesKeepTheirEnergyAsTheStepIsRefined) {
  std::vector<StaticsCase> cases = validation::impactCases();
  for (const StaticsCase& c : validation::limitCases())
    if (c.outcome == Outcome::Conserve) cases.push_back(c);
  ASSERT_EQ(cases.size(), 4u);
  for (const StaticsCase& c : cases) {
    const StaticsResult r = run(c, 5e-4, {}, 400);
    EXPECT_LT(r.energyError, 1e-3) << c.name << ": keeps its mechanical energy";
    EXPECT_TRUE(r.passed) << c.name << ": " << r.failure;
  }
}

// The same rocking cube with the EPA point, whose point jumps where the support feature
// changes: 1e-2 of the rocking energy gained at t_c / 400 as at t_c / 50.
TEST(StaticsSuite, RockingCatchesEnergyPutInAtFeatureChanges) {
  ContactPointOptions epa;
  epa.method = ContactPointMethod::Epa;
  const StaticsResult r = run(caseNamed(validation::limitCases(), "rocking_cube"), 5e-4, epa, 400);
  EXPECT_GT(r.energyError, 3e-3);
}

// The suite tells the methods apart: the face-centroid's Winkler layer needs a tilt that
// grows with its softness to bring the point of action to an edge, and tips early.
TEST(StaticsSuite, FaceCentroidTipsBeforeStaticsSays) {
  ContactPointOptions faceCentroid;
  faceCentroid.method = ContactPointMethod::FaceCentroid;
  const StaticsResult r = run(caseNamed(validation::limitCases(), "block_0.5_below"), 5e-4, faceCentroid);
  EXPECT_FALSE(r.passed);
}

}  // namespace
}  // namespace cdem
