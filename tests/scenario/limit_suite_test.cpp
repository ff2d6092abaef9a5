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

class LimitSuite : public ::testing::TestWithParam<Param> {};

TEST_P(LimitSuite, PassesWithTheDefaultPoint) {
  const Param& p = GetParam();
  const analysis::LimitResult r = analysis::runLimitCase(p.c, ContactPointOptions{}, p.collisionTime);
  std::printf("%s at t_c %g: %s, drift %.2e, tilt %.3f deg, motion %.2e, force %.2e, line %.2e, "
              "energy %.2e%s%s\n",
              p.c.name.c_str(), p.collisionTime, r.passed ? "passed" : "FAILED", r.drift, r.tiltDegrees,
              r.motionError, r.forceError, r.lineOffset, r.energyError, r.failure.empty() ? "" : ": ",
              r.failure.c_str());
  EXPECT_TRUE(r.passed) << r.failure;
}

INSTANTIATE_TEST_SUITE_P(Cases, LimitSuite, ::testing::ValuesIn(params()), [](const auto& p) {
  std::string name = p.param.c.name + (p.param.collisionTime > 2e-4 ? "_tc5e4" : "_tc1e4");
  for (char& ch : name)
    if (ch == '.') ch = 'p';
  return name;
});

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
