// The near-limit statics suite with the default contact point, at the two stiffnesses a DEM
// user runs (t_c 5e-4 s and 1e-4 s for 10 mm glass): every block stands 0.5 degrees below its
// tipping or sliding angle and tips or slides 0.5 degrees above it, overhangs stand at 0.97 of
// the critical value and fall at 1.03, a cube settles from its edge onto a face, and a cube on
// an inclined face stands and slides on either side of the friction angle. The undamped
// bodies (the suite's rocking cases and the hard landings beside it) are tested below as the
// step is refined. `cdem stability --suite limits` runs every method at three stiffnesses
// for the chart.
#include <gtest/gtest.h>

#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "cdem/analysis/limit_suite.h"

namespace cdem {
namespace {

struct Param {
  analysis::LimitCase c;
  double collisionTime;
};

std::vector<Param> params() {
  std::vector<Param> out;
  for (double tc : {5e-4, 1e-4})
    for (const analysis::LimitCase& c : analysis::limitSuite())
      if (c.expectation != analysis::LimitExpectation::Conserve) out.push_back({c, tc});
  return out;
}

void PrintTo(const Param& p, std::ostream* os) { *os << p.c.name << " at t_c " << p.collisionTime << " s"; }

// What statics says the watched body does, with the tolerances the suite is judged by
// (sizes are the cube root of the body's volume):
// - stands: moves less than 1 % of its size, turns less than 0.5 deg, and at the end its
//   contact forces balance its weight to 1 % and act on a line within 1 % of its size of
//   its centre of mass;
// - tips: turns past 30 deg;
// - slides: accelerates within 5 % of g (sin theta - mu cos theta);
// - settles from an edge: comes to rest within 0.05 deg of face down, its forces balanced as
//   when it stands, and never holds more than 1 % of the potential energy it released.
void expectWhatStaticsSays(const analysis::LimitCase& c, const analysis::LimitResult& r) {
  ASSERT_EQ(r.failure.rfind("run stopped", 0), std::string::npos) << r.failure;
  switch (c.expectation) {
    case analysis::LimitExpectation::Stand:
      EXPECT_LT(r.drift, 0.01) << "stands";
      EXPECT_LT(r.tiltDegrees, 0.5) << "stands";
      EXPECT_LT(r.forceError, 0.01) << "its weight is carried";
      EXPECT_LT(r.lineOffset, 0.01) << "under its centre of mass";
      break;
    case analysis::LimitExpectation::Tip:
      EXPECT_GT(r.tiltDegrees, 30.0) << "tips";
      break;
    case analysis::LimitExpectation::Slide:
      EXPECT_LT(r.motionError, 0.05) << "slides as Coulomb says";
      EXPECT_LT(r.tiltDegrees, 0.5) << "slides without tipping";
      break;
    case analysis::LimitExpectation::Settle:
      EXPECT_LT(r.tiltDegrees, 0.05) << "rests face down";
      EXPECT_LT(r.energyError, 0.01) << "never gains energy";
      EXPECT_LT(r.forceError, 0.01) << "its weight is carried";
      EXPECT_LT(r.lineOffset, 0.01) << "under its centre of mass";
      break;
    case analysis::LimitExpectation::Conserve:
    case analysis::LimitExpectation::Rest:
      ADD_FAILURE() << "judged by the tests below";
  }
  // The suite's own verdict, which `cdem stability` tables, says the same.
  EXPECT_TRUE(r.passed) << r.failure;
}

class LimitSuite : public ::testing::TestWithParam<Param> {};

TEST_P(LimitSuite, PassesWithTheDefaultPoint) {
  const Param& p = GetParam();
  const analysis::LimitResult r = analysis::runLimitCase(p.c, ContactPointOptions{}, p.collisionTime);
  std::printf("%s at t_c %g: %s, drift %.2e, tilt %.3f deg, motion %.2e, force %.2e, line %.2e, "
              "energy %.2e%s%s\n",
              p.c.name.c_str(), p.collisionTime, r.passed ? "passed" : "FAILED", r.drift, r.tiltDegrees,
              r.motionError, r.forceError, r.lineOffset, r.energyError, r.failure.empty() ? "" : ": ",
              r.failure.c_str());
  expectWhatStaticsSays(p.c, r);
}

std::string caseName(const Param& p) {
  std::string name = p.c.name + (p.collisionTime > 2e-4 ? "_tc5e4" : "_tc1e4");
  for (char& ch : name)
    if (ch == '.') ch = 'p';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Cases, LimitSuite, ::testing::ValuesIn(params()),
                         [](const auto& p) { return caseName(p.param); });

// The towers of the near-limit suite at the automatic step: every body stays within 1 % of its
// size and the structure is at rest (kinetic energy below 1e-9 of its m g L) over the last
// 0.5 s of 2 s; the harmonic stacks at 1.03 of their critical overhang fall. Left out: the
// frictionless towers with offsets, which no soft contact holds (docs/method.md, and the test
// after this). Four tall ones come to rest after 2 s, on the slow sway of the tower that
// only the rocking dashpot damps, with nothing put in by the contacts: they are judged over
// the last 0.5 s of 4 s (at 2 s they keep 1e-8 to 3e-6 of m g L, at 4 s below 3e-10).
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
    for (analysis::LimitCase c : analysis::towerCases()) {
      if (c.tower.friction == 0) continue;
      if (tc < 2e-4 && !stiffSubset(c.name)) continue;
      if (restsLate(c.name, tc)) c.tower.duration = 4.0;
      out.push_back({c, tc});
    }
  return out;
}

class Towers : public ::testing::TestWithParam<Param> {};

TEST_P(Towers, StandWhereStaticsSaysAndComeToRest) {
  const Param& p = GetParam();
  const analysis::LimitResult r = analysis::runLimitCase(p.c, ContactPointOptions{}, p.collisionTime);
  // Statics: the least distance, over the blocks, of the load above from its support's edge.
  const double margin = analysis::towerMargin(p.c.tower) / 0.01;
  std::printf("%s at t_c %g: %s, margin %.3g of the edge, drift %.2e of the size, tilt %.3f deg, kinetic energy "
              "%.2e of m g L%s%s\n",
              p.c.name.c_str(), p.collisionTime, r.passed ? "passed" : "FAILED", margin, r.drift, r.tiltDegrees,
              r.energyError, r.failure.empty() ? "" : ": ", r.failure.c_str());
  if (p.c.expectation == analysis::LimitExpectation::Tip) {
    EXPECT_LT(margin, 0.0) << "statics says it falls";
    EXPECT_GT(r.tiltDegrees, 30.0) << "the stack past its limit falls";
  } else {
    EXPECT_GT(margin, 0.0) << "statics says it stands";
    EXPECT_LT(r.drift, 0.01) << "no block moves 1 % of its size";
    EXPECT_LT(r.energyError, 1e-9) << "at rest: kinetic energy over the last 0.5 s below 1e-9 of m g L";
  }
  EXPECT_TRUE(r.passed) << r.failure;  // the suite's own verdict says the same
}

INSTANTIATE_TEST_SUITE_P(Cases, Towers, ::testing::ValuesIn(towerParams()),
                         [](const auto& p) { return caseName(p.param); });

// A frictionless cube resting a fifth of its edge off another: its face must tilt to carry
// the load off centre, by about the offset over the crown's rocking radius rho / crownAngle,
// and the force square to the tilted face pushes it outwards, so that it drifts however
// stiff the contact (docs/method.md). The drift follows the compliance: halving the crown
// angle halves it.
TEST(LimitSuite, FrictionlessTowersDriftInProportionToTheCrownAngle) {
  analysis::LimitCase c;
  for (const analysis::LimitCase& t : analysis::towerCases())
    if (t.name == "tower_spiral2_frictionless") c = t;
  ASSERT_EQ(c.name, "tower_spiral2_frictionless");
  ContactPointOptions o;
  const analysis::LimitResult wide = analysis::runLimitCase(c, o, 5e-4);
  o.crownAngle *= 0.5;
  const analysis::LimitResult narrow = analysis::runLimitCase(c, o, 5e-4);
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
TEST(LimitSuite, UndampedBodiesKeepTheirEnergyAsTheStepIsRefined) {
  std::vector<analysis::LimitCase> cases = analysis::impactCases();
  for (const analysis::LimitCase& c : analysis::limitSuite())
    if (c.expectation == analysis::LimitExpectation::Conserve) cases.push_back(c);
  ASSERT_EQ(cases.size(), 4u);
  for (const analysis::LimitCase& c : cases) {
    const analysis::LimitResult r = analysis::runLimitCase(c, ContactPointOptions{}, 5e-4, 400);
    std::printf("%s at t_c 5e-4, dt = t_c / 400: energy %.2e%s%s\n", c.name.c_str(), r.energyError,
                r.failure.empty() ? "" : ": ", r.failure.c_str());
    EXPECT_LT(r.energyError, 1e-3) << c.name << ": keeps its mechanical energy";
    EXPECT_TRUE(r.passed) << c.name << ": " << r.failure;
  }
}

// The same rocking cube with the EPA point, whose point jumps where the support feature
// changes: 1e-2 of the rocking energy gained at t_c / 400 as at t_c / 50.
TEST(LimitSuite, RockingCatchesEnergyPutInAtFeatureChanges) {
  ContactPointOptions epa;
  epa.method = ContactPointMethod::Epa;
  for (const analysis::LimitCase& c : analysis::limitSuite()) {
    if (c.name != "rocking_cube") continue;
    const analysis::LimitResult r = analysis::runLimitCase(c, epa, 5e-4, 400);
    std::printf("epa %s at t_c 5e-4, dt = t_c / 400: energy %.2e\n", c.name.c_str(), r.energyError);
    EXPECT_GT(r.energyError, 3e-3);
  }
}

// The suite tells the methods apart: the face-centroid's Winkler layer needs a tilt that
// grows with its softness to bring the point of action to an edge, and tips early.
TEST(LimitSuite, FaceCentroidTipsBeforeStaticsSays) {
  ContactPointOptions faceCentroid;
  faceCentroid.method = ContactPointMethod::FaceCentroid;
  for (const analysis::LimitCase& c : analysis::limitSuite()) {
    if (c.name != "block_0.5_below") continue;
    const analysis::LimitResult r = analysis::runLimitCase(c, faceCentroid, 5e-4);
    std::printf("face_centroid %s: %s (%s)\n", c.name.c_str(), r.passed ? "passed" : "failed", r.failure.c_str());
    EXPECT_FALSE(r.passed);
  }
}

}  // namespace
}  // namespace cdem
