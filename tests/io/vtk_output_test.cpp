// VtkSeriesWriter on a running World: two frames of a tiny pour, read back with VTK.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cdem/io/vtk_output.h"
#include "cdem/io/vtk_read.h"
#include "cdem/world/world.h"

namespace cdem::io {
namespace {

namespace fs = std::filesystem;

SceneDef tinyScene() {
  SceneDef s;
  s.sourceFile = "tiny";
  s.materials = {{"glass", 2500.0}, {"steel", 7800.0}};
  InteractionDef gg;
  gg.materialA = gg.materialB = "glass";
  gg.collisionTime = 1e-4;
  InteractionDef gs = gg;
  gs.materialB = "steel";
  s.interactions = {gg, gs};
  ShapeDef ball;
  ball.name = "ball";
  ball.type = ShapeType::Sphere;
  ball.radius = 0.002;
  ShapeDef cube;
  cube.name = "cube";
  cube.type = ShapeType::Cuboid;
  cube.edges = Vec3::Constant(0.003);
  s.shapes = {ball, cube};
  s.vessel.present = true;
  s.vessel.radius = 0.01;
  s.vessel.height = 0.03;
  s.vessel.material = "steel";
  InsertionDef ins;
  ins.count = 6;
  ins.shapes = {{"ball", 0.5}, {"cube", 0.5}};
  ins.material = "glass";
  ins.regionRadius = 0.006;
  ins.regionZMin = 0.003;
  ins.regionZMax = 0.02;
  ins.seed = 3;
  s.insertions = {ins};
  s.endTime = 0.01;
  return s;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t countOf(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t pos = text.find(needle); pos != std::string::npos;
       pos = text.find(needle, pos + needle.size()))
    ++n;
  return n;
}

TEST(VtkSeriesWriter, TwoFramesOfATinyWorld) {
  const fs::path dir = fs::path(CDEM_BINARY_DIR) / "test_output" / "io" / "series";
  fs::remove_all(dir);

  World world(tinyScene());
  VtkSeriesWriter writer(dir.string(), "tiny");
  writer.writeFrame(world);
  for (int k = 0; k < 20; ++k) world.step();
  writer.writeFrame(world);
  EXPECT_EQ(writer.framesWritten(), 2);
  EXPECT_EQ(writer.pvdPath(), (dir / "tiny.pvd").string());

  // One triangle per cell, each particle's whole surface.
  const Particles& p = world.particles();
  ASSERT_EQ(p.size(), 6u);
  std::int64_t triangles = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    triangles += static_cast<std::int64_t>(world.shapes()[p.shape[i]].surface.triangles.size());
  ASSERT_GT(triangles, 0);

  const VtpContents last = readVtp((dir / "tiny_particles_000001.vtp").string());
  EXPECT_EQ(last.cells, triangles);
  for (const char* name : {"id", "shape", "velocity", "angular_velocity", "coordination"})
    EXPECT_EQ(last.cellData.count(name), 1u) << name;
  EXPECT_EQ(last.cellData.at("velocity").components, 3);
  EXPECT_DOUBLE_EQ(last.fieldData.at("TimeValue").values[0], world.time());

  const VtpContents first = readVtp((dir / "tiny_particles_000000.vtp").string());
  EXPECT_EQ(first.cells, triangles);
  const VtpContents contacts = readVtp((dir / "tiny_contacts_000001.vtp").string());
  EXPECT_EQ(contacts.cellData.count("normal_force"), 1u);
  const VtpContents walls = readVtp((dir / "walls.vtp").string());
  EXPECT_GT(walls.cells, 0);

  const std::string pvd = readText(writer.pvdPath());
  EXPECT_EQ(countOf(pvd, "part=\"0\""), 2u) << pvd;
  EXPECT_EQ(countOf(pvd, "part=\"1\""), 2u);
  EXPECT_EQ(countOf(pvd, "file=\"walls.vtp\""), 2u);
  EXPECT_NE(pvd.find("timestep=\"0\""), std::string::npos);
  EXPECT_NE(pvd.find("tiny_particles_000001.vtp"), std::string::npos);

  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
}

}  // namespace
}  // namespace cdem::io
