// Every shape type of the scene format: built, inserted in its fraction, and in contact.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "cdem/collision/narrow_phase.h"
#include "cdem/collision/walls.h"
#include "cdem/io/scene_file.h"
#include "cdem/world/world.h"

namespace cdem {
namespace {

TEST(AllShapes, EveryTypeIsInsertedInItsFractionAndTakesPartInContacts) {
  const SceneDef scene = io::loadScene(std::string(CDEM_SOURCE_DIR) + "/data/scenes/tests/all_shapes.toml");
  World w(scene);
  // Ten entries, equal fractions, 100 particles: 10 of each, populations spread over members.
  std::map<std::string, int> perType;
  const Particles& p = w.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::string name = w.shapes()[p.shape[i]].name;
    name = name.substr(0, name.find('#'));
    ++perType[name];
  }
  ASSERT_EQ(perType.size(), 10u);
  for (const auto& [name, n] : perType) EXPECT_EQ(n, 10) << name;
  // The grains fall at most 10 cm and pile up within 0.2 s; run until every type has touched.
  std::map<std::string, bool> touched;
  while (w.time() < 0.25 && touched.size() < 10) {
    w.step();
    for (const ContactRecord& c : w.contacts()) {
      std::string name = w.shapes()[p.shape[c.a]].name;
      touched[name.substr(0, name.find('#'))] = true;
    }
  }
  EXPECT_EQ(touched.size(), 10u) << "some shape type never touched anything";
  EXPECT_LT(w.maxOverlapRatio(), 0.02);
  // The prism is a polyhedron with 12 + 2 faces, the analytic disc is not.
  for (const auto& s : w.shapes()) {
    if (s.name == "prism") {
      EXPECT_EQ(s.core.faces().size(), 14u);
    }
    if (s.name == "disc") {
      EXPECT_EQ(s.kind, geometry::ShapeKind::Cylinder);
    }
  }
}

// The world's store keeps a slim record per contact, with the face contacts' extras apart,
// and answers sphere pairs itself. Its brute-force twin: every touching pair of a mixed pile,
// tested again by the narrow phase alone at the same poses. Sphere pairs must agree to the
// bit. Other pairs were found from last step's normal and are tested here from this step's:
// GJK stops within about 1e-6 of the normal's direction (1e-3 for nearly parallel edges), so
// normals and depths are compared to that, and the features and the rocking tensor by what
// they are (which features touch, and whether the tensor is there).
TEST(AllShapes, StoredContactsAreTheNarrowPhasesAnswers) {
  const SceneDef scene = io::loadScene(std::string(CDEM_SOURCE_DIR) + "/data/scenes/tests/all_shapes.toml");
  World w(scene);
  w.setThreads(1);  // a pile of 100 gains nothing from a second thread
  // Until the pile holds both kinds of record, which the comparison needs (a sphere pair
  // touches by 0.2 s in most piles, not in all).
  auto spheresTouch = [&] {
    for (const ContactRecord& c : w.contacts())
      if (!isWall(c.b) && w.shapes()[w.particles().shape[c.a]].kind == geometry::ShapeKind::Sphere &&
          w.shapes()[w.particles().shape[c.b]].kind == geometry::ShapeKind::Sphere)
        return true;
    return false;
  };
  while (w.time() < 0.2) w.step();
  while (w.time() < 0.4 && !spheresTouch())
    for (int k = 0; k < 200; ++k) w.step();
  double length = std::numeric_limits<double>::infinity();
  for (const auto& s : w.shapes()) length = std::min(length, s.equivalentDiameter);
  const collision::NarrowPhase narrow(w.shapes(), length, scene.contactPoint);
  const Particles& p = w.particles();
  auto shapeOf = [&](ParticleId i) -> const geometry::Shape& {
    return w.shapes()[static_cast<std::size_t>(p.shape[i])];
  };
  int spherePairs = 0, faceOrEdge = 0;
  for (const ContactRecord& c : w.contacts()) {
    if (isWall(c.b)) continue;
    ContactGeometry g;
    NarrowPhaseStats stats;
    ASSERT_TRUE(narrow.collide(p.shape[c.a], collision::Pose{&shapeOf(c.a), p.position[c.a], p.orientation[c.a]},
                               p.shape[c.b], collision::Pose{&shapeOf(c.b), p.position[c.b], p.orientation[c.b]},
                               c.lastNormal, 0.0, g, stats));
    const ContactGeometry& s = c.geometry;
    EXPECT_EQ(c.lastNormal, s.normal);
    if (shapeOf(c.a).kind == geometry::ShapeKind::Sphere && shapeOf(c.b).kind == geometry::ShapeKind::Sphere) {
      ++spherePairs;
      EXPECT_EQ(s.normal, g.normal);
      EXPECT_EQ(s.overlap, g.overlap);
      EXPECT_EQ(s.point, g.point);
      EXPECT_EQ(contactType(s), ContactType::Point);
      EXPECT_EQ(s.springDepth, -1.0);
      EXPECT_TRUE(s.rocking.isZero(0.0));
      continue;
    }
    // Two edges across each other (edge-edge) that are nearly parallel fix the normal only
    // weakly: GJK's distance converges much faster than its direction there (a sand grain's
    // edges gave 2.5e-4 between two warm starts at one pose, with the depths equal to 1e-12).
    const double normalTolerance = contactType(s) == ContactType::EdgeEdge ? 1e-3 : 1e-5;
    EXPECT_LT((s.normal - g.normal).norm(), normalTolerance) << c.a << "-" << c.b;
    EXPECT_NEAR(s.overlap, g.overlap, 1e-6 * length) << c.a << "-" << c.b;
    EXPECT_EQ(s.featureA, g.featureA) << c.a << "-" << c.b;
    EXPECT_EQ(s.featureB, g.featureB) << c.a << "-" << c.b;
    EXPECT_EQ(s.springDepth >= 0, g.springDepth >= 0);
    EXPECT_EQ(s.rocking.isZero(0.0), g.rocking.isZero(0.0));
    if (contactType(s) != ContactType::Point) ++faceOrEdge;
  }
  // The pile must hold both kinds of record for the comparison to mean anything.
  EXPECT_GT(spherePairs, 0);
  EXPECT_GT(faceOrEdge, 0);
}

// The brute-force twin of the wall stage, whose sphere-on-the-side path skips collideCylinder:
// every touching wall contact of the pile must be what collidePlane or collideCylinder answer
// alone at the same pose, to the bit, features included.
TEST(AllShapes, StoredWallContactsAreTheWallTestsAnswers) {
  const SceneDef scene = io::loadScene(std::string(CDEM_SOURCE_DIR) + "/data/scenes/tests/all_shapes.toml");
  World w(scene);
  const Particles& p = w.particles();
  std::map<geometry::ShapeKind, int> onTheSide;
  // Compared every 0.05 s of the pour, until spheres and polyhedra have both met the side.
  for (double t = 0.1; t < 0.6 && (onTheSide[geometry::ShapeKind::Sphere] == 0 ||
                                   onTheSide[geometry::ShapeKind::Polyhedron] == 0);
       t += 0.05) {
    while (w.time() < t) w.step();
    for (const ContactRecord& c : w.contacts()) {
      if (!isWall(c.b)) continue;
      const WallInfo& wall = w.walls()[static_cast<std::size_t>(c.b - kWallBase)];
      const geometry::Shape& shape = w.shapes()[static_cast<std::size_t>(p.shape[c.a])];
      const collision::Pose pose{&shape, p.position[c.a], p.orientation[c.a]};
      ContactGeometry g;
      const bool cylinder = wall.kind == WallInfo::Kind::CylinderInside;
      ASSERT_TRUE(cylinder ? collision::collideCylinder(pose, collision::CylinderWall{wall.radius}, 0.0, g,
                                                        scene.contactPoint)
                           : collision::collidePlane(pose, collision::PlaneWall{wall.normal, wall.offset}, 0.0,
                                                     g, scene.contactPoint));
      const ContactGeometry& s = c.geometry;
      EXPECT_EQ(s.normal, g.normal) << c.a;
      EXPECT_EQ(s.overlap, g.overlap) << c.a;
      EXPECT_EQ(s.point, g.point) << c.a;
      EXPECT_EQ(s.featureA, g.featureA) << c.a;
      EXPECT_EQ(s.featureB, g.featureB) << c.a;
      EXPECT_EQ(s.springDepth, g.springDepth) << c.a;
      EXPECT_EQ(s.rocking, g.rocking) << c.a;
      EXPECT_EQ(s.centroidFallback, g.centroidFallback) << c.a;
      if (cylinder) ++onTheSide[shape.kind];
    }
  }
  // Spheres on the side take the stage's own path, the others collideCylinder: both must be
  // there for the comparison to mean anything.
  EXPECT_GT(onTheSide[geometry::ShapeKind::Sphere], 0);
  EXPECT_GT(onTheSide[geometry::ShapeKind::Polyhedron], 0);
}

// The surface mesh is inscribed in the rounded surface: its chords cut the rounded edges
// and corners of a polyhedron (1e-5 to 1.4e-4 of its volume here) and the curved sides of
// cylinders and ellipsoids (0.65 % and 0.86 %, their meshes' resolution). So it encloses a
// little less than the body, never more.
constexpr double kPolyhedronMeshDeficit = 5e-4, kCurvedMeshDeficit = 0.015;

TEST(AllShapes, ThePapersShapeCatalogueBuilds) {
  // shapes/papers.toml holds [[shape]] tables only; wrap it in a minimal scene.
  std::ifstream in(std::string(CDEM_SOURCE_DIR) + "/shapes/papers.toml");
  std::stringstream text;
  text << "[[material]]\nname = \"m\"\ndensity = 1000.0\n"
          "[[interaction]]\nmaterials = [\"m\", \"m\"]\ncollision_time = 1e-4\n"
       << in.rdbuf();
  // The mesh path in the catalogue is relative to shapes/.
  const SceneDef scene = io::parseScene(text.str(), std::string(CDEM_SOURCE_DIR) + "/shapes/papers.toml");
  const World w(scene);
  EXPECT_GE(w.shapes().size(), 14u + 50u + 50u - 2u);
  for (const auto& s : w.shapes()) {
    // The volume from the mass properties against the one its surface mesh encloses (the
    // divergence theorem over its triangles), two computations that share no code.
    double enclosed = 0;
    for (const auto& t : s.surface.triangles)
      enclosed += s.surface.points[t[0]].dot(s.surface.points[t[1]].cross(s.surface.points[t[2]])) / 6;
    const bool flat = s.kind == geometry::ShapeKind::Polyhedron;
    EXPECT_LE(enclosed, s.volume * (1 + 1e-12)) << s.name;
    EXPECT_GT(enclosed, s.volume * (1 - (flat ? kPolyhedronMeshDeficit : kCurvedMeshDeficit))) << s.name;
    // Sized near 5 mm; the woodchips are larger by design (8 mm mean, 20% spread).
    EXPECT_GT(s.equivalentDiameter, 0.002) << s.name;
    EXPECT_LT(s.equivalentDiameter, 0.015) << s.name;
  }
}

}  // namespace
}  // namespace cdem
