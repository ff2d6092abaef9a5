// VtkSeriesWriter on a running World: two frames of a tiny pour, read back with VTK.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cdem/io/vtk_output.h"
#include "cdem/io/vtk_read.h"
#include "cdem/world/world.h"

#include "support/helpers.h"

namespace cdem::io {
namespace {

using namespace cdem::test;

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

TEST(VtkSeriesWriter, TwoFramesOfATinyWorld) {
  const fs::path dir = fs::path(CDEM_BINARY_DIR) / "test_output" / "io" / "series";
  fs::remove_all(dir);

  SceneDef scene = tinyScene();
  scene.outputSurfaces = SurfaceOutput::Full;
  World world(scene);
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
  // The vessel as ParaView draws it: 96 quads round its side and a fan of 96 triangles for
  // its floor, every side point on the radius (to float precision) and the floor at z = 0.
  const VtpContents walls = readVtp((dir / "walls.vtp").string());
  EXPECT_EQ(walls.cells, 192);
  EXPECT_EQ(std::count(walls.cellSizes.begin(), walls.cellSizes.end(), 4), 96);
  EXPECT_EQ(std::count(walls.cellSizes.begin(), walls.cellSizes.end(), 3), 96);
  for (const Vec3& x : walls.points) {
    const double rho = std::hypot(x.x(), x.y());
    EXPECT_TRUE(std::abs(rho - scene.vessel.radius) < 1e-6 * scene.vessel.radius || rho == 0.0) << rho;
    EXPECT_TRUE(x.z() == 0.0 || std::abs(x.z() - scene.vessel.height) < 1e-6 * scene.vessel.height) << x.z();
  }

  const std::string pvd = readText(writer.pvdPath());
  EXPECT_EQ(countOf(pvd, "part=\"0\""), 2u) << pvd;
  EXPECT_EQ(countOf(pvd, "part=\"1\""), 2u);
  EXPECT_EQ(countOf(pvd, "file=\"walls.vtp\""), 2u);
  EXPECT_NE(pvd.find("timestep=\"0\""), std::string::npos);
  EXPECT_NE(pvd.find("tiny_particles_000001.vtp"), std::string::npos);

  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
  // The glyphing files belong to compact frames only.
  EXPECT_FALSE(fs::exists(dir / "shapes.vtp"));
  EXPECT_FALSE(fs::exists(dir / "tiny_view.py"));
}

// The default: particles as points carrying the world's state, each shape's surface once,
// and the script that glyphs them.
TEST(VtkSeriesWriter, CompactFramesHoldTheWorldsState) {
  const fs::path dir = fs::path(CDEM_BINARY_DIR) / "test_output" / "io" / "compact_series";
  fs::remove_all(dir);
  World world(tinyScene());
  ASSERT_EQ(world.scene().outputSurfaces, SurfaceOutput::Compact);
  VtkSeriesWriter writer(dir.string(), "series");
  writer.writeFrame(world);
  for (int k = 0; k < 50; ++k) world.step();
  writer.writeFrame(world);

  const Particles& p = world.particles();
  ASSERT_EQ(p.size(), 6u);
  const VtpContents frame = readVtp((dir / "particles_000001.vtp").string());
  ASSERT_EQ(frame.points.size(), p.size());
  EXPECT_EQ(frame.cells, 6);
  const VtpArray& q = frame.pointData.at("orientation");
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Floats: half an ulp of 0.02 m is 9e-10 m, of a quaternion component 3e-8.
    EXPECT_LT((frame.points[i] - p.position[i]).norm(), 2e-9) << i;
    EXPECT_EQ(frame.pointData.at("id").values[i], static_cast<double>(i));
    EXPECT_EQ(frame.pointData.at("shape").values[i], p.shape[i]);
    const Quat& qi = p.orientation[i];
    const double expect[4] = {qi.w(), qi.x(), qi.y(), qi.z()};
    for (std::size_t c = 0; c < 4; ++c) EXPECT_NEAR(q.values[4 * i + c], expect[c], 1e-7) << i;
    EXPECT_NEAR(frame.pointData.at("velocity").values[3 * i + 2], p.velocity[i].z(),
                1e-7 * (1 + std::abs(p.velocity[i].z())));
  }
  EXPECT_DOUBLE_EQ(frame.fieldData.at("TimeValue").values[0], world.time());

  const VtpContents shapes = readVtp((dir / "shapes.vtp").string());
  std::int64_t triangles = 0;
  for (const auto& s : world.shapes()) triangles += static_cast<std::int64_t>(s.surface.triangles.size());
  EXPECT_EQ(shapes.cells, triangles);
  EXPECT_EQ(shapes.cellData.at("volume").values.front(), world.shapes()[0].volume);
  EXPECT_EQ(shapes.cellData.at("volume").values.back(), world.shapes().back().volume);

  // The script names this series, and the .pvd the frames as before.
  const std::string script = readText(dir / "view.py");
  EXPECT_NE(script.find("SERIES = \"series.pvd\""), std::string::npos);
  EXPECT_EQ(script.find("__SERIES_PVD__"), std::string::npos);
  const std::string pvd = readText(writer.pvdPath());
  EXPECT_EQ(countOf(pvd, "part=\"0\""), 2u) << pvd;
  EXPECT_EQ(pvd.find("shapes.vtp"), std::string::npos);
}

}  // namespace
}  // namespace cdem::io
