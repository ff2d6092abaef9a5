// The .vtp and .pvd building blocks, on hand-made state (no World needed): files are
// read back with VTK's reader and their geometry and fields compared with the input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>

#include "cdem/io/vtk_frames.h"
#include "cdem/io/atomic_file.h"
#include "cdem/io/vtk_output.h"
#include "cdem/io/vtk_read.h"

#include "support/helpers.h"

namespace cdem::io {
namespace {

using namespace cdem::test;

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::path(CDEM_BINARY_DIR) / "test_output" / "io" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// A shape whose surface is a small closed mesh; the rest of Shape is not used by output.
geometry::Shape meshShape(const std::string& name, std::vector<Vec3> points,
                          std::vector<std::array<int, 3>> triangles) {
  geometry::Shape s;
  s.name = name;
  s.kind = geometry::ShapeKind::Polyhedron;
  s.surface.points = std::move(points);
  s.surface.triangles = std::move(triangles);
  return s;
}

std::vector<geometry::Shape> testShapes() {
  const double a = 0.001;
  std::vector<geometry::Shape> shapes;
  shapes.push_back(meshShape("tet", {{a, a, a}, {a, -a, -a}, {-a, a, -a}, {-a, -a, a}},
                             {{{0, 1, 2}}, {{0, 3, 1}}, {{0, 2, 3}}, {{1, 3, 2}}}));
  shapes.push_back(meshShape("oct",
                             {{a, 0, 0}, {-a, 0, 0}, {0, a, 0}, {0, -a, 0}, {0, 0, a}, {0, 0, -a}},
                             {{{0, 2, 4}}, {{2, 1, 4}}, {{1, 3, 4}}, {{3, 0, 4}},
                              {{2, 0, 5}}, {{1, 2, 5}}, {{3, 1, 5}}, {{0, 3, 5}}}));
  return shapes;
}

/// Appends a particle directly to the arrays (the output reads nothing else).
void addParticle(Particles& p, ShapeId shape, const Vec3& x, const Quat& q, const Vec3& v,
                 const Vec3& omegaBody) {
  p.position.push_back(x);
  p.velocity.push_back(v);
  p.velocityHalf.push_back(v);
  p.orientation.push_back(q);
  p.omegaBody.push_back(omegaBody);
  p.omegaBodyHalf.push_back(omegaBody);
  p.force.push_back(Vec3::Zero());
  p.torque.push_back(Vec3::Zero());
  p.shape.push_back(shape);
  p.material.push_back(0);
  p.mass.push_back(1e-5);
  p.inertiaBody.push_back(Vec3::Constant(1e-12));
  p.boundingRadius.push_back(0.0018);
}

Particles testParticles() {
  Particles p;
  const Quat quarterTurnZ(Eigen::AngleAxisd(0.5 * std::acos(-1.0), Vec3::UnitZ()));
  addParticle(p, 0, Vec3(0, 0, 0.01), Quat::Identity(), Vec3(1, 2, 3), Vec3(0, 0, 5));
  addParticle(p, 1, Vec3(0.01, 0, 0.01), quarterTurnZ, Vec3(-1, 0, 0), Vec3(1, 0, 0));
  addParticle(p, 0, Vec3(0, 0.01, 0.02), quarterTurnZ, Vec3::Zero(), Vec3::Zero());
  return p;
}

TEST(VtkFrames, ParticlesRoundTrip) {
  const fs::path dir = freshDir("particles");
  const std::string path = (dir / "particles.vtp").string();
  const Particles particles = testParticles();
  writeParticlesVtp(path, particles, testShapes(), {3, 1, 0}, 0.25);
  EXPECT_FALSE(fs::exists(path + ".tmp"));

  // Compressed appended raw binary, as the header says.
  const std::string text = readText(path);
  EXPECT_NE(text.find("format=\"appended\""), std::string::npos);
  EXPECT_NE(text.find("<AppendedData encoding=\"raw\">"), std::string::npos);
  EXPECT_NE(text.find("vtkZLibDataCompressor"), std::string::npos);

  const VtpContents c = readVtp(path);
  EXPECT_EQ(c.points.size(), 4u + 6u + 4u);
  ASSERT_EQ(c.cells, 4 + 8 + 4);
  for (int size : c.cellSizes) EXPECT_EQ(size, 3);

  // World coordinates: the octahedron's +x tip, turned a quarter about z, points along +y.
  const Vec3 tip = c.points[4];
  EXPECT_NEAR((tip - Vec3(0.01, 0.001, 0.01)).norm(), 0.0, 1e-8);

  ASSERT_EQ(c.cellData.count("id"), 1u);
  const VtpArray& id = c.cellData.at("id");
  EXPECT_EQ(id.components, 1);
  EXPECT_EQ(id.values[0], 0);
  EXPECT_EQ(id.values[4], 1);
  EXPECT_EQ(id.values[15], 2);
  EXPECT_EQ(c.cellData.at("shape").values[4], 1);
  EXPECT_EQ(c.cellData.at("coordination").values[0], 3);
  EXPECT_EQ(c.cellData.at("coordination").values[11], 1);

  const VtpArray& v = c.cellData.at("velocity");
  ASSERT_EQ(v.components, 3);
  EXPECT_EQ(v.values[0], 1);
  EXPECT_EQ(v.values[2], 3);
  EXPECT_EQ(v.values[3 * 4], -1);

  // Angular velocity in the world frame: body x turned a quarter about z is world y.
  const VtpArray& w = c.cellData.at("angular_velocity");
  EXPECT_NEAR(w.values[3 * 4 + 0], 0.0, 1e-12);
  EXPECT_NEAR(w.values[3 * 4 + 1], 1.0, 1e-12);
  EXPECT_NEAR(w.values[2], 5.0, 1e-12);

  ASSERT_EQ(c.fieldData.count("TimeValue"), 1u);
  EXPECT_EQ(c.fieldData.at("TimeValue").values[0], 0.25);
}

TEST(VtkFrames, ParticlesBadShapeIdThrows) {
  const fs::path dir = freshDir("bad_shape");
  Particles particles = testParticles();
  particles.shape[1] = 7;
  EXPECT_THROW(writeParticlesVtp((dir / "p.vtp").string(), particles, testShapes(), {}, 0.0),
               Error);
}

TEST(VtkFrames, CompactParticlesRoundTrip) {
  const fs::path dir = freshDir("compact");
  const std::string path = (dir / "particles.vtp").string();
  const Particles particles = testParticles();
  writeParticlePointsVtp(path, particles, testShapes().size(), {3, 1, 0}, 0.25,
                         {{"order", {0.5, -1.0, 2.0}}});
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const std::string text = readText(path);
  EXPECT_NE(text.find("<AppendedData encoding=\"raw\">"), std::string::npos);
  EXPECT_NE(text.find("vtkZLibDataCompressor"), std::string::npos);

  const VtpContents c = readVtp(path);
  ASSERT_EQ(c.points.size(), 3u);
  ASSERT_EQ(c.cells, 3);  // one vertex each, so that ParaView's Threshold can pick them
  EXPECT_EQ(c.cellSizes, (std::vector<int>{1, 1, 1}));
  // Single precision: 0.02 m to within half an ulp of a float, 9e-10 m.
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR((c.points[i] - particles.position[i]).norm(), 0.0, 1e-9) << i;
  EXPECT_TRUE(c.cellData.empty());

  const auto& pd = c.pointData;
  EXPECT_EQ(pd.at("id").values, (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(pd.at("shape").values, (std::vector<double>{0, 1, 0}));
  EXPECT_EQ(pd.at("coordination").values, (std::vector<double>{3, 1, 0}));
  // w x y z: a quarter turn about z is (cos 45 deg, 0, 0, sin 45 deg).
  const VtpArray& q = pd.at("orientation");
  ASSERT_EQ(q.components, 4);
  const double h = std::sqrt(0.5);
  const std::vector<double> expectQ = {1, 0, 0, 0, h, 0, 0, h, h, 0, 0, h};
  for (std::size_t k = 0; k < expectQ.size(); ++k) EXPECT_NEAR(q.values[k], expectQ[k], 1e-7) << k;
  EXPECT_NEAR(pd.at("bounding_radius").values[1], 0.0018, 1e-10);
  const VtpArray& v = pd.at("velocity");
  ASSERT_EQ(v.components, 3);
  EXPECT_EQ(v.values[0], 1);
  EXPECT_EQ(v.values[2], 3);
  EXPECT_EQ(v.values[3], -1);
  // World frame, as in the full frame: body x turned a quarter about z is world y.
  const VtpArray& w = pd.at("angular_velocity");
  EXPECT_NEAR(w.values[3 + 0], 0.0, 1e-7);
  EXPECT_NEAR(w.values[3 + 1], 1.0, 1e-7);
  EXPECT_NEAR(w.values[2], 5.0, 1e-7);
  EXPECT_EQ(pd.at("order").values, (std::vector<double>{0.5, -1.0, 2.0}));
  EXPECT_EQ(c.fieldData.at("TimeValue").values[0], 0.25);

  Particles bad = particles;
  bad.shape[2] = 2;
  EXPECT_THROW(writeParticlePointsVtp(path, bad, testShapes().size(), {}, 0.0), Error);
  EXPECT_THROW(writeParticlePointsVtp(path, particles, 2, {}, 0.0, {{"order", {1.0}}}), Error);
}

TEST(VtkFrames, ShapesRoundTrip) {
  const fs::path dir = freshDir("shapes");
  std::vector<geometry::Shape> shapes = testShapes();
  shapes[0].volume = 1.5e-9;
  shapes[1].volume = 2.5e-9;
  const std::string path = (dir / "shapes.vtp").string();
  writeShapesVtp(path, shapes);
  const VtpContents c = readVtp(path);
  ASSERT_EQ(c.points.size(), 4u + 6u);
  ASSERT_EQ(c.cells, 4 + 8);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(c.points[k], shapes[0].surface.points[k]);  // double
  for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(c.points[4 + k], shapes[1].surface.points[k]);
  const VtpArray& s = c.cellData.at("shape");
  const VtpArray& v = c.cellData.at("volume");
  for (std::size_t k = 0; k < 12; ++k) {
    EXPECT_EQ(s.values[k], k < 4 ? 0 : 1) << k;
    EXPECT_EQ(v.values[k], k < 4 ? 1.5e-9 : 2.5e-9) << k;
  }
}

/// Particles in a 0.1 m box, turned at random, moving and spinning at random: close to the
/// worst case for compression, since their fields have no order to exploit.
Particles randomParticles(std::size_t n, int shapes, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> box(-0.05, 0.05), unit(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Particles p;
  for (std::size_t i = 0; i < n; ++i) {
    const Quat q = Quat(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized();
    addParticle(p, static_cast<ShapeId>(i % static_cast<std::size_t>(shapes)),
                Vec3(box(rng), box(rng), box(rng)), q, 0.3 * Vec3(unit(rng), unit(rng), unit(rng)),
                50.0 * Vec3(unit(rng), unit(rng), unit(rng)));
  }
  return p;
}

// The geometry ParaView's glyphs draw from a compact frame (each shape's surface from
// shapes.vtp, turned by the frame's quaternion and moved to its point) is the full frame's.
TEST(VtkFrames, CompactGlyphsAreTheFullSurfaces) {
  const fs::path dir = freshDir("compact_twin");
  const std::vector<geometry::Shape> shapes = testShapes();
  const Particles particles = randomParticles(500, 2, 11);
  writeParticlesVtp((dir / "full.vtp").string(), particles, shapes, {}, 0.0);
  writeParticlePointsVtp((dir / "compact.vtp").string(), particles, shapes.size(), {}, 0.0);
  writeShapesVtp((dir / "shapes.vtp").string(), shapes);
  const VtpContents full = readVtp((dir / "full.vtp").string());
  const VtpContents compact = readVtp((dir / "compact.vtp").string());
  const VtpContents surfaces = readVtp((dir / "shapes.vtp").string());

  // Each shape's points in shapes.vtp, from its cells' shape field.
  std::vector<std::vector<Vec3>> shapePoints(shapes.size());
  std::size_t base = 0;
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    shapePoints[s].assign(surfaces.points.begin() + static_cast<std::ptrdiff_t>(base),
                          surfaces.points.begin() + static_cast<std::ptrdiff_t>(base + shapes[s].surface.points.size()));
    base += shapes[s].surface.points.size();
  }
  const VtpArray& q = compact.pointData.at("orientation");
  const VtpArray& shapeOf = compact.pointData.at("shape");
  double worst = 0.0;
  std::size_t fullPoint = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Quat qi(q.values[4 * i], q.values[4 * i + 1], q.values[4 * i + 2], q.values[4 * i + 3]);
    const Mat3 r = qi.normalized().toRotationMatrix();
    for (const Vec3& local : shapePoints[static_cast<std::size_t>(shapeOf.values[i])]) {
      ASSERT_LT(fullPoint, full.points.size());
      worst = std::max(worst, (r * local + compact.points[i] - full.points[fullPoint++]).norm());
    }
  }
  EXPECT_EQ(fullPoint, full.points.size());
  // Both files round to float once: a coordinate up to 0.05 m is off by at most half an ulp
  // (1.9e-9 m) in each, and the float quaternion turns a 1.7 mm point by ~1e-10 m more.
  EXPECT_LT(worst, 1e-8);
  std::cout << "compact glyphs vs full surfaces: largest difference " << worst << " m\n";
}

// The budget: at most 100 bytes per particle and frame, with every field filled.
TEST(VtkFrames, CompactFrameIsUnder100BytesPerParticle) {
  const fs::path dir = freshDir("compact_size");
  constexpr std::size_t kCount = 4000;
  const Particles particles = randomParticles(kCount, 3, 5);
  std::vector<int> coordination(kCount);
  for (std::size_t i = 0; i < kCount; ++i) coordination[i] = static_cast<int>((i * 7) % 11);
  const std::string path = (dir / "particles.vtp").string();
  writeParticlePointsVtp(path, particles, 3, coordination, 0.05);
  const double perParticle = static_cast<double>(fs::file_size(path)) / kCount;
  std::cout << "compact frame: " << perParticle << " bytes per particle\n";
  EXPECT_LE(perParticle, 100.0);
}

TEST(VtkFrames, ContactsRoundTrip) {
  const fs::path dir = freshDir("contacts");
  const Particles particles = testParticles();
  std::vector<ContactRecord> contacts(3);
  contacts[0].a = 0;
  contacts[0].b = 1;
  contacts[0].touching = true;
  contacts[0].geometry.normal = Vec3(1, 0, 0);
  contacts[0].geometry.overlap = 1e-5;
  contacts[0].force = Vec3(2, 0.5, 0);
  contacts[1].a = 0;
  contacts[1].b = 2;
  contacts[1].touching = false;  // near but apart: not drawn
  contacts[2].a = 2;
  contacts[2].b = kWallBase + 0;
  contacts[2].touching = true;
  contacts[2].geometry.normal = Vec3(0, 0, -1);
  contacts[2].geometry.point = Vec3(0, 0.01, 0.0185);
  contacts[2].geometry.overlap = 2e-6;
  contacts[2].force = Vec3(0, 0, -0.1);

  const std::string path = (dir / "contacts.vtp").string();
  writeContactsVtp(path, particles, contacts, 1.5);
  const VtpContents c = readVtp(path);
  ASSERT_EQ(c.cells, 2);
  ASSERT_EQ(c.points.size(), 4u);
  EXPECT_NEAR((c.points[0] - particles.position[0]).norm(), 0.0, 1e-8);
  EXPECT_NEAR((c.points[1] - particles.position[1]).norm(), 0.0, 1e-8);
  EXPECT_NEAR((c.points[2] - particles.position[2]).norm(), 0.0, 1e-8);
  EXPECT_NEAR((c.points[3] - contacts[2].geometry.point).norm(), 0.0, 1e-8);
  EXPECT_EQ(c.cellSizes, (std::vector<int>{2, 2}));

  const VtpArray& fn = c.cellData.at("normal_force");
  EXPECT_DOUBLE_EQ(fn.values[0], 2.0);
  EXPECT_DOUBLE_EQ(fn.values[1], 0.1);
  EXPECT_EQ(c.cellData.at("force").components, 3);
  EXPECT_DOUBLE_EQ(c.cellData.at("force").values[1], 0.5);
  EXPECT_DOUBLE_EQ(c.cellData.at("overlap").values[1], 2e-6);
}

TEST(VtkFrames, EmptyContactsFileIsValid) {
  const fs::path dir = freshDir("no_contacts");
  const std::string path = (dir / "contacts.vtp").string();
  writeContactsVtp(path, testParticles(), {}, 0.0);
  const VtpContents c = readVtp(path);
  EXPECT_EQ(c.cells, 0);
  EXPECT_EQ(c.cellData.count("force"), 1u);
}

TEST(VtkFrames, WallsHaveVesselAndPlanes) {
  const fs::path dir = freshDir("walls");
  SceneDef scene;
  scene.materials = {{"glass", 2500}, {"steel", 7800}};
  scene.vessel.present = true;
  scene.vessel.radius = 0.03;
  scene.vessel.height = 0.1;
  scene.vessel.material = "steel";
  PlaneDef plane;
  plane.normal = Vec3(0, 0, 1);
  plane.point = Vec3(0, 0, 0.05);
  plane.material = "glass";
  scene.planes.push_back(plane);

  const std::string path = (dir / "walls.vtp").string();
  writeWallsVtp(path, scene, testParticles());
  const VtpContents c = readVtp(path);
  // 96 side quads, 96 bottom triangles, one plane quad.
  ASSERT_EQ(c.cells, 96 + 96 + 1);
  EXPECT_EQ(c.cellSizes.front(), 4);
  EXPECT_EQ(c.cellSizes[96], 3);
  EXPECT_EQ(c.cellSizes.back(), 4);
  const VtpArray& m = c.cellData.at("material");
  EXPECT_EQ(m.values.front(), 1);
  EXPECT_EQ(m.values.back(), 0);

  double zMax = 0, rMax = 0;
  for (std::size_t i = 0; i + 4 < c.points.size(); ++i) {
    zMax = std::max(zMax, c.points[i].z());
    rMax = std::max(rMax, std::hypot(c.points[i].x(), c.points[i].y()));
  }
  EXPECT_NEAR(zMax, 0.1, 1e-7);
  EXPECT_NEAR(rMax, 0.03, 1e-7);
  // The plane patch lies in its plane and covers the vessel.
  for (std::size_t i = c.points.size() - 4; i < c.points.size(); ++i) {
    EXPECT_NEAR(c.points[i].z(), 0.05, 1e-7);
    EXPECT_GT(c.points[i].head<2>().cwiseAbs().minCoeff(), 0.03);
  }
}

TEST(VtkFrames, PvdText) {
  const std::string text = pvdText({{0.0, 0, "particles_000000.vtp"},
                                    {0.0, 2, "walls.vtp"},
                                    {0.05, 0, "a&b.vtp"}});
  EXPECT_EQ(countOf(text, "<DataSet "), 3u);
  EXPECT_NE(text.find("timestep=\"0.05\" group=\"\" part=\"0\" file=\"a&amp;b.vtp\""),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("type=\"Collection\""), std::string::npos);
}

TEST(WriteFileAtomic, WritesAndReplaces) {
  const fs::path dir = freshDir("atomic");
  const std::string path = (dir / "a.txt").string();
  writeFileAtomic(path, "first");
  EXPECT_EQ(readText(path), "first");
  writeFileAtomic(path, "second, longer");
  EXPECT_EQ(readText(path), "second, longer");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_THROW(writeFileAtomic((dir / "missing" / "a.txt").string(), "x"), Error);
}

TEST(ReadVtp, MissingFileThrows) {
  EXPECT_THROW(readVtp("no/such/file.vtp"), Error);
}

}  // namespace
}  // namespace cdem::io
