// The stability suite (data/scenes/stability): every case passes with the default contact
// point (the crowned point); the witness point of EPA is run beside it to show that the suite
// tells them apart. `cdem stability` runs every method and writes the table that
// docs/stability.md charts.
#include <gtest/gtest.h>

#include <cstdio>

#include "cdem/analysis/stability.h"

namespace cdem {
namespace {

const std::string kScenes = std::string(CDEM_SOURCE_DIR) + "/data/scenes/stability";

class StabilitySuite : public ::testing::TestWithParam<analysis::StabilityCase> {};

void print(const analysis::StabilityResult& r) {
  std::printf("%-16s %-15s %s drift %.2e tilt %.3f deg motion %.2e force %.2e line %.2e%s%s\n",
              r.caseName.c_str(), analysis::methodName(r.options).c_str(),
              r.passed ? "passed" : "FAILED", r.drift, r.tiltDegrees, r.motionError,
              r.forceError, r.lineOffset, r.failure.empty() ? "" : ": ", r.failure.c_str());
}

// What the case's physics says, with the suite's tolerances (sizes are the cube root of
// the body's volume):
// - rests: moves less than 1 % of its size, turns less than 0.5 deg, its contact forces
//   balance its weight to 1 % on a line within 1 % of its size of its centre of mass;
// - slides down the incline: travels g (sin theta - mu cos theta) T^2 / 2 within 2 %,
//   without tipping;
// - stops: after v0^2 / (2 mu g) within 2 %, without pitching 0.5 deg;
// - tips: turns past 30 deg.
TEST_P(StabilitySuite, PassesWithTheDefaultPoint) {
  const analysis::StabilityCase& c = GetParam();
  const analysis::StabilityResult r = analysis::runStabilityCase(c, kScenes, {});
  print(r);
  ASSERT_EQ(r.failure.rfind("run stopped", 0), std::string::npos) << r.failure;
  switch (c.expectation) {
    case analysis::Expectation::Rest:
      EXPECT_LT(r.drift, 0.01) << "rests";
      EXPECT_LT(r.tiltDegrees, 0.5) << "rests";
      EXPECT_LT(r.forceError, 0.01) << "its weight is carried";
      EXPECT_LT(r.lineOffset, 0.01) << "under its centre of mass";
      break;
    case analysis::Expectation::Slide:
    case analysis::Expectation::Stop:
      EXPECT_LT(r.motionError, 0.02) << "travels as Coulomb says";
      EXPECT_LT(r.tiltDegrees, 0.5) << "without tipping";
      break;
    case analysis::Expectation::Tip:
      EXPECT_GT(r.tiltDegrees, 30.0) << "tips";
      break;
  }
  EXPECT_TRUE(r.passed) << r.failure;  // the suite's own verdict says the same
  EXPECT_EQ(r.centroidFallbacks, 0);
}

INSTANTIATE_TEST_SUITE_P(Cases, StabilitySuite, ::testing::ValuesIn(analysis::stabilitySuite()),
                         [](const auto& p) { return p.param.name; });

// The witness point puts the force at a corner of the touching area: a body on a flat face
// is pushed off balance, and the checks catch it where statics is exact. The run itself
// must go to its end, so that what fails is the statics (a force error or a tilt, the
// suite's bounds 1% and 0.5 deg), not a stopped run.
TEST(StabilitySuite, WitnessPointFailsFlatRestingContacts) {
  ContactPointOptions epa;
  epa.method = ContactPointMethod::Epa;
  for (const char* name : {"cube_on_plane", "tower_cubes", "tet_on_plane"}) {
    const analysis::StabilityResult r =
        analysis::runStabilityCase({name, analysis::Expectation::Rest}, kScenes, epa);
    print(r);
    EXPECT_FALSE(r.passed) << name;
    EXPECT_EQ(r.failure.find("run stopped"), std::string::npos) << name << ": " << r.failure;
    EXPECT_TRUE(r.forceError >= 0.01 || r.tiltDegrees >= 0.5 || r.lineOffset >= 0.01)
        << name << ": force error " << r.forceError << ", tilt " << r.tiltDegrees << " deg";
  }
}

}  // namespace
}  // namespace cdem
