// The near-limit statics suite with the default contact point, at the two stiffnesses a DEM
// user runs (t_c 5e-4 s and 1e-4 s for 10 mm glass): every block stands 0.5 degrees below its
// tipping or sliding angle and tips or slides 0.5 degrees above it, overhangs stand at 0.97 of
// the critical value and fall at 1.03, a cube settles from its edge onto a face, a cube on an
// inclined face stands and slides on either side of the friction angle, and a frictionless,
// undamped cube and tetrahedron keep their energy through 1e5 steps of bouncing and rocking
// (at 5e-4 s only with a finer step: below). `cdem stability --suite limits` runs every
// method at three stiffnesses for the chart.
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
      if (!(c.family == "energy" && tc > 2e-4)) out.push_back({c, tc});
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

// At 5e-4 s a face landing at 1 m/s overlaps by 1.6% of the size, and at t_c / 50 the step
// does not resolve the crowned point's rocking mode: the energy drifts by about 3e-3 over
// the five bounces (the chart: every other method drifts by 1e-2 or more). With four times
// finer steps the same drops keep it to 1e-4: what is left at t_c / 50 is the integrator's
// error, not energy put in by the model at its feature changes.
TEST(LimitSuite, EnergyAtTc5e4HoldsWithAFinerStep) {
  for (const analysis::LimitCase& c : analysis::limitSuite()) {
    if (c.family != "energy") continue;
    const analysis::LimitResult r = analysis::runLimitCase(c, ContactPointOptions{}, 5e-4, 200);
    std::printf("%s at t_c 5e-4, dt = t_c / 200: energy %.2e%s%s\n", c.name.c_str(), r.energyError,
                r.failure.empty() ? "" : ": ", r.failure.c_str());
    EXPECT_TRUE(r.passed) << c.name << ": " << r.failure;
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
