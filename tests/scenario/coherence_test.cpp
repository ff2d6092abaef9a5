// Contact coherence against the full path, its brute-force twin: through a whole pour of
// polytopes, every touching pair that kept an axis is tested again at the next step's poses
// three ways: from its kept axis (as the step does), from nothing kept (GJK, then the
// features that certify its answer), and by GJK alone with coherence off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>

#include "cdem/collision/narrow_phase.h"
#include "cdem/io/scene_file.h"
#include "cdem/validation/exact_reference.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

// The normal of the cores' closest points by brute force (exact_reference.h: every vertex
// against every face, every edge against every edge), for cores apart.
Vec3 bruteNormal(const collision::Pose& a, const collision::Pose& b, double& distance) {
  const auto [pa, pb] = reference::closestPoints(reference::place(a.shape->core, a.position, a.orientation),
                                                 reference::place(b.shape->core, b.position, b.orientation));
  distance = (pb - pa).norm();
  return (pb - pa) / distance;
}

struct Deviation {
  double normal = 0, overlap = 0, point = 0;
  void take(const ContactGeometry& x, const ContactGeometry& y) {
    normal = std::max(normal, (x.normal - y.normal).norm());
    overlap = std::max(overlap, std::abs(x.overlap - y.overlap));
    point = std::max(point, (x.point - y.point).norm());
  }
};

TEST(Coherence, KeptAxesGiveTheFullPathsAnswerThroughAPour) {
  const SceneDef scene = io::loadScene(std::string(CDEM_SOURCE_DIR) + "/data/scenes/tests/coherent_pour.toml");
  ASSERT_TRUE(scene.contactPoint.coherence) << "coherence is on by default";
  World w(scene);
  double length = std::numeric_limits<double>::infinity();
  for (const auto& s : w.shapes()) length = std::min(length, s.equivalentDiameter);
  ContactPointOptions off = scene.contactPoint;
  off.coherence = false;
  const collision::NarrowPhase narrow(w.shapes(), length, scene.contactPoint);
  const collision::NarrowPhase gjkOnly(w.shapes(), length, off);
  const Particles& p = w.particles();
  auto pose = [&](ParticleId i) {
    return collision::Pose{&w.shapes()[static_cast<std::size_t>(p.shape[i])], p.position[i], p.orientation[i]};
  };
  // Pairs near touching, as the step's reach would include them.
  const double reach = 1e-3 * length;
  std::map<std::int64_t, ContactRecord> last;
  Deviation vsFull, vsGjk;
  long kept = 0, answered = 0, differentFeatures = 0, bruteChecks = 0;
  double worstBrute = 0;
  std::map<std::string, long> answeredByShapes;
  while (w.time() < 0.2) {
    w.step();
    for (const auto& [key, c] : last) {
      if (isWall(c.b) || c.geometry.kept.kind == KeptAxisKind::None) continue;
      ++kept;
      const collision::Pose a = pose(c.a), b = pose(c.b);
      ContactGeometry coherent, full, gjk;
      NarrowPhaseStats sc, sf, sg;
      const bool hitC = narrow.collide(p.shape[c.a], a, p.shape[c.b], b,
                                       collision::PairHistory{c.lastNormal, c.geometry.kept, c.geometry.support, false},
                                       reach, coherent, sc);
      const bool hitF = narrow.collide(p.shape[c.a], a, p.shape[c.b], b, c.lastNormal, reach, full, sf);
      const bool hitG = gjkOnly.collide(p.shape[c.a], a, p.shape[c.b], b, c.lastNormal, reach, gjk, sg);
      if (sc.keptAxisAnswers == 0) continue;  // the features changed: the step took the full path
      ++answered;
      std::string names = a.shape->name.substr(0, a.shape->name.find('#')) + "-" +
                          b.shape->name.substr(0, b.shape->name.find('#'));
      ++answeredByShapes[names];
      ASSERT_EQ(hitC, hitF) << c.a << "-" << c.b;
      ASSERT_EQ(hitC, hitG) << c.a << "-" << c.b;
      if (!hitC) continue;
      vsGjk.take(coherent, gjk);
      if (coherent.kept.kind != full.kept.kind) ++differentFeatures;
      if (full.kept.kind != KeptAxisKind::None) {
        vsFull.take(coherent, full);
        // Both paths certify an exact distance: they differ only where two feature pairs
        // certify the same one (faces parallel to rounding), by the checks' allowance of
        // 1e-9 of the length scale.
        EXPECT_LT((coherent.normal - full.normal).norm(), 1e-9) << names;
        EXPECT_NEAR(coherent.overlap, full.overlap, 2e-9 * length) << names;
        EXPECT_EQ(coherent.featureA, full.featureA) << names;
        EXPECT_EQ(coherent.featureB, full.featureB) << names;
      }
      // GJK alone stops on a relative duality gap (1e-4 in Bullet), which leaves its normal
      // loose wherever the closest features are an edge or a vertex at a rim: up to 4.3e-3
      // here (a cube against a prism), and the brute force below, run for every such pair,
      // shows the kept answer is the exact one. Its depth agrees to 1e-6 of the size (the
      // stored-contact twin's tolerance, all_shapes_test.cpp).
      EXPECT_LT((coherent.normal - gjk.normal).norm(), 5e-3) << names;
      EXPECT_NEAR(coherent.overlap, gjk.overlap, 1e-6 * length) << names;
      // Where the full path found no certificate, where GJK strays from the kept answer, and
      // at every 64th pair besides: the normal of the closest points by brute force, which
      // the kept answer must give to rounding.
      if (full.kept.kind == KeptAxisKind::None || (coherent.normal - gjk.normal).norm() > 1e-6 ||
          answered % 64 == 0) {
        double d;
        const Vec3 n = bruteNormal(a, b, d);
        ++bruteChecks;
        worstBrute = std::max(worstBrute, (n - coherent.normal).norm());
        EXPECT_LT((n - coherent.normal).norm(), 1e-9) << names;
        // The kept answer's distance is the gap along its normal, from the cores' supports.
        const Vec3 m = coherent.normal;
        const Vec3 da = a.orientation.conjugate() * m, db = b.orientation.conjugate() * (-m);
        const double gap = m.dot(b.position - a.position) - a.shape->core.support(da).dot(da) -
                           b.shape->core.support(db).dot(db);
        EXPECT_NEAR(gap, d, 1e-9 * length) << names;
      }
    }
    last.clear();
    for (const ContactRecord& c : w.contacts()) last[c.key] = c;
  }
  std::printf("kept %ld, answered %ld (%ld with other features than the full path's); deviation from the "
              "full path: normal %.3g, overlap %.3g m, point %.3g m; from GJK alone: normal %.3g, overlap "
              "%.3g m, point %.3g m; from the brute-force normal (%ld pairs): %.3g\n",
              kept, answered, differentFeatures, vsFull.normal, vsFull.overlap, vsFull.point, vsGjk.normal,
              vsGjk.overlap, vsGjk.point, bruteChecks, worstBrute);
  for (const auto& [names, n] : answeredByShapes) std::printf("  %s: %ld\n", names.c_str(), n);
  // The comparison means something only if the kept axes answer most touching pairs, of
  // every kind of shape.
  EXPECT_GT(answered, kept / 2);
  for (const char* s : {"cube-cube", "tet-tet", "sand-sand", "prism-prism"})
    EXPECT_GT(answeredByShapes[s], 100) << s;
  EXPECT_GT(w.narrowPhaseStats().keptAxisAnswers, w.narrowPhaseStats().gjkCalls);
}

}  // namespace
}  // namespace cdem
