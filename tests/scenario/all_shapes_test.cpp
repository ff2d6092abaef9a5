// Every shape type of the scene format: built, inserted in its fraction, and in contact.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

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
    EXPECT_GT(s.volume, 0) << s.name;
    // Sized near 5 mm; the woodchips are larger by design (8 mm mean, 20% spread).
    EXPECT_GT(s.equivalentDiameter, 0.002) << s.name;
    EXPECT_LT(s.equivalentDiameter, 0.015) << s.name;
  }
}

}  // namespace
}  // namespace cdem
