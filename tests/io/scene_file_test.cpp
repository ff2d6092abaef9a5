// Scene files: a complete scene fills SceneDef; each kind of mistake gives an InputError
// that names the source, the line of the mistake and the key path.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <string>

#include "cdem/io/scene_file.h"
#include "cdem/io/study_file.h"

#include "support/helpers.h"

namespace cdem::io {
namespace {

using namespace cdem::test;

// Every table and nearly every key of the format, with values that differ from the
// defaults so that a key that is read into the wrong field shows.
const std::string kGood = R"(# A scene that uses every table.
[simulation]
gravity = [0, 0, -9.8]
time_step = 1e-6
time_step_fraction = 0.03
end_time = 2.5
threads = 2
skin_fraction = 0.2
max_overlap_fraction = 0.04
local_damping = 0.2

[contact]
point = "bullet_manifold"
centroid_weight = "area"
feature_angle = 0.02

[settle]
energy_ratio = 1e-6
speed_ratio = 0.005
min_time = 0.25

[output]
interval = 0.1
directory = "results/run1"
surfaces = "full"

[[material]]
name = "glass"
density = 2500.0

[[material]]
name = "steel"
density = 7800
youngs_modulus = "rigid"
poisson_ratio = 0.3

[[interaction]]
materials = ["glass", "glass"]
collision_time = 3e-5
restitution = 0.3
friction = 0.4
rolling_friction = 0.02
rolling_damping_ratio = 0.2
tangential_stiffness_ratio = 0.5
tangential_damping_ratio = 0.1

[[interaction]]
materials = ["steel", "glass"]
stiffness = 1e5

[[shape]]
name = "ball"
type = "sphere"
radius = 0.003

[[shape]]
name = "brick"
type = "cuboid"
edges = [0.004, 0.005, 0.006]
rounding = 0.0002

[[shape]]
name = "tet"
type = "tetrahedron"
edge = 0.007

[[shape]]
name = "wedge"
type = "polyhedron"
vertices = [[0, 0, 0], [0.004, 0, 0], [0, 0.004, 0], [0, 0, 0.004], [0.004, 0.004, 0]]

[vessel]
type = "cylinder"
radius = 0.04
height = 0.2
material = "steel"

[[plane]]
normal = [2, 0, 0]
point = [-0.035, 0, 0]
material = "steel"

[[particle]]
shape = "brick"
material = "glass"
position = [0, 0, 0.19]
orientation = { axis = [0, 0, 1], angle_deg = 90 }
velocity = [0, 0, -1]
angular_velocity = [0, 0, 3]

[[particle]]
shape = "ball"
material = "glass"
position = [0.01, 0, 0.195]
orientation = [2, 0, 0, 0]

[[insertion]]
count = 100
shapes = { tet = 1, ball = 2, brick = 1 }
material = "glass"
region = { radius = 0.02, z_min = 0.01, z_max = 0.15 }
velocity = [0, 0, -0.5]
seed = 42
random_orientation = false

[[insertion]]
count = 10
shapes = "wedge"
material = "glass"
region = { radius = 0.015, z_min = 0.155, z_max = 0.185 }
)";

/// Parses `text` as "test.toml" and checks the error's position and content.
void expectError(const std::string& text, int line, std::initializer_list<std::string> parts) {
  try {
    parseScene(text, "test.toml");
    ADD_FAILURE() << "no error; expected one at line " << line;
  } catch (const InputError& e) {
    checkError(e, "test.toml", line, parts);
  }
}

TEST(SceneFile, GoodSceneFillsEveryField) {
  const SceneDef s = parseScene(kGood, "test.toml");
  EXPECT_EQ(s.sourceFile, "test.toml");
  EXPECT_EQ(s.gravity, Vec3(0, 0, -9.8));
  EXPECT_DOUBLE_EQ(s.timeStep, 1e-6);
  EXPECT_DOUBLE_EQ(s.timeStepFraction, 0.03);
  EXPECT_DOUBLE_EQ(s.endTime, 2.5);
  EXPECT_EQ(s.threads, 2);
  EXPECT_DOUBLE_EQ(s.skinFraction, 0.2);
  EXPECT_DOUBLE_EQ(s.maxOverlapFraction, 0.04);
  EXPECT_DOUBLE_EQ(s.settleEnergyRatio, 1e-6);
  EXPECT_DOUBLE_EQ(s.settleSpeedRatio, 0.005);
  EXPECT_DOUBLE_EQ(s.settleMinTime, 0.25);
  EXPECT_DOUBLE_EQ(s.outputInterval, 0.1);
  EXPECT_EQ(s.outputDirectory, "results/run1");
  EXPECT_EQ(s.outputSurfaces, SurfaceOutput::Full);

  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "glass");
  EXPECT_DOUBLE_EQ(s.materials[0].density, 2500.0);
  EXPECT_EQ(s.materials[1].name, "steel");
  EXPECT_DOUBLE_EQ(s.materials[1].density, 7800.0);

  ASSERT_EQ(s.interactions.size(), 2u);
  const InteractionDef& gg = s.interactions[0];
  EXPECT_EQ(gg.materialA, "glass");
  EXPECT_EQ(gg.materialB, "glass");
  EXPECT_DOUBLE_EQ(gg.stiffness, 0.0);
  EXPECT_DOUBLE_EQ(gg.collisionTime, 3e-5);
  EXPECT_DOUBLE_EQ(gg.restitution, 0.3);
  EXPECT_DOUBLE_EQ(gg.friction, 0.4);
  EXPECT_DOUBLE_EQ(gg.tangentialStiffnessRatio, 0.5);
  EXPECT_DOUBLE_EQ(gg.tangentialDampingRatio, 0.1);
  const InteractionDef& sg = s.interactions[1];
  EXPECT_EQ(sg.materialA, "steel");
  EXPECT_EQ(sg.materialB, "glass");
  EXPECT_DOUBLE_EQ(sg.stiffness, 1e5);
  // Unset keys keep the SceneDef defaults.
  const InteractionDef defaults;
  EXPECT_DOUBLE_EQ(sg.restitution, defaults.restitution);
  EXPECT_DOUBLE_EQ(sg.friction, defaults.friction);
  EXPECT_DOUBLE_EQ(sg.tangentialStiffnessRatio, defaults.tangentialStiffnessRatio);

  ASSERT_EQ(s.shapes.size(), 4u);
  EXPECT_EQ(s.shapes[0].name, "ball");
  EXPECT_EQ(s.shapes[0].type, ShapeType::Sphere);
  EXPECT_DOUBLE_EQ(s.shapes[0].radius, 0.003);
  EXPECT_EQ(s.shapes[0].line, lineOf(kGood, "[[shape]]\nname = \"ball\""));
  EXPECT_EQ(s.shapes[1].type, ShapeType::Cuboid);
  EXPECT_EQ(s.shapes[1].edges, Vec3(0.004, 0.005, 0.006));
  EXPECT_DOUBLE_EQ(s.shapes[1].rounding, 0.0002);
  EXPECT_EQ(s.shapes[2].type, ShapeType::Tetrahedron);
  EXPECT_DOUBLE_EQ(s.shapes[2].edge, 0.007);
  EXPECT_LT(s.shapes[2].rounding, 0.0);  // default rounding
  EXPECT_EQ(s.shapes[3].type, ShapeType::Polyhedron);
  ASSERT_EQ(s.shapes[3].vertices.size(), 5u);
  EXPECT_EQ(s.shapes[3].vertices[4], Vec3(0.004, 0.004, 0));

  EXPECT_TRUE(s.vessel.present);
  EXPECT_DOUBLE_EQ(s.vessel.radius, 0.04);
  EXPECT_DOUBLE_EQ(s.vessel.height, 0.2);
  EXPECT_EQ(s.vessel.material, "steel");

  ASSERT_EQ(s.planes.size(), 1u);
  EXPECT_EQ(s.planes[0].normal, Vec3(1, 0, 0));  // normalised
  EXPECT_EQ(s.planes[0].point, Vec3(-0.035, 0, 0));
  EXPECT_EQ(s.planes[0].material, "steel");

  ASSERT_EQ(s.insertions.size(), 2u);
  const InsertionDef& a = s.insertions[0];
  EXPECT_EQ(a.count, 100);
  // In file order, normalised.
  ASSERT_EQ(a.shapes.size(), 3u);
  EXPECT_EQ(a.shapes[0].shape, "tet");
  EXPECT_DOUBLE_EQ(a.shapes[0].fraction, 0.25);
  EXPECT_EQ(a.shapes[1].shape, "ball");
  EXPECT_DOUBLE_EQ(a.shapes[1].fraction, 0.5);
  EXPECT_EQ(a.shapes[2].shape, "brick");
  EXPECT_DOUBLE_EQ(a.shapes[2].fraction, 0.25);
  EXPECT_EQ(a.material, "glass");
  EXPECT_DOUBLE_EQ(a.regionRadius, 0.02);
  EXPECT_DOUBLE_EQ(a.regionZMin, 0.01);
  EXPECT_DOUBLE_EQ(a.regionZMax, 0.15);
  EXPECT_EQ(a.velocity, Vec3(0, 0, -0.5));
  EXPECT_EQ(a.seed, 42u);
  EXPECT_FALSE(a.randomOrientation);
  ASSERT_EQ(s.particles.size(), 2u);
  const ParticleDef& p0 = s.particles[0];
  EXPECT_EQ(p0.shape, "brick");
  EXPECT_EQ(p0.material, "glass");
  EXPECT_EQ(p0.position, Vec3(0, 0, 0.19));
  EXPECT_NEAR((p0.orientation * Vec3::UnitX() - Vec3::UnitY()).norm(), 0.0, 1e-12);
  EXPECT_EQ(p0.velocity, Vec3(0, 0, -1));
  EXPECT_EQ(p0.angularVelocity, Vec3(0, 0, 3));
  EXPECT_NEAR(s.particles[1].orientation.angularDistance(Quat::Identity()), 0.0, 1e-12);
  EXPECT_EQ(s.particles[1].velocity, Vec3::Zero());

  const InsertionDef& b = s.insertions[1];
  ASSERT_EQ(b.shapes.size(), 1u);
  EXPECT_EQ(b.shapes[0].shape, "wedge");
  EXPECT_DOUBLE_EQ(b.shapes[0].fraction, 1.0);
  EXPECT_EQ(b.seed, 1u);
  EXPECT_TRUE(b.randomOrientation);
  EXPECT_EQ(b.velocity, Vec3::Zero());
}

TEST(SceneFile, ContactModelsRollingResistanceAndLocalDamping) {
  const SceneDef s = parseScene(kGood, "good.toml");
  EXPECT_DOUBLE_EQ(s.localDamping, 0.2);
  EXPECT_TRUE(std::isinf(s.materials[1].youngsModulus));
  EXPECT_DOUBLE_EQ(s.materials[1].poissonRatio, 0.3);
  EXPECT_EQ(s.interactions[0].model, ContactModelDef::Linear);
  EXPECT_DOUBLE_EQ(s.interactions[0].rollingFriction, 0.02);
  EXPECT_DOUBLE_EQ(s.interactions[0].rollingDampingRatio, 0.2);
  // Hertz-Mindlin takes its springs from the materials (each needs its modulus: the scene
  // does not compile without glass's): a stiffness is refused, by name.
  const std::string hertz =
      replaced(replaced(kGood, "stiffness = 1e5", "model = \"hertz_mindlin\"\nimpact_speed = 2.0"),
               "density = 2500.0", "density = 2500.0\nyoungs_modulus = 6e10");
  const SceneDef h = parseScene(hertz, "hertz.toml");
  EXPECT_DOUBLE_EQ(h.materials[0].youngsModulus, 6e10);
  test::expectThrowsWith(
      [&] { parseScene(replaced(kGood, "stiffness = 1e5", "model = \"hertz_mindlin\""), "h.toml"); },
      "material 'glass': a Hertz-Mindlin interaction needs youngs_modulus");
  EXPECT_EQ(h.interactions[1].model, ContactModelDef::HertzMindlin);
  EXPECT_DOUBLE_EQ(h.interactions[1].impactSpeed, 2.0);
  expectError(replaced(hertz, "impact_speed = 2.0", "collision_time = 1e-4"),
              lineOf(hertz, "impact_speed = 2.0"), {"collision_time", "not used by a hertz_mindlin"});
  expectError(replaced(kGood, "stiffness = 1e5", "model = \"hertz\""), lineOf(kGood, "stiffness = 1e5"),
              {"model", "valid: linear, hertz_mindlin"});
  expectError(replaced(kGood, "youngs_modulus = \"rigid\"", "youngs_modulus = -1"),
              lineOf(kGood, "youngs_modulus = \"rigid\""), {"youngs_modulus", "> 0"});
  expectError(replaced(kGood, "poisson_ratio = 0.3", "poisson_ratio = 0.5"),
              lineOf(kGood, "poisson_ratio = 0.3"), {"poisson_ratio"});
  expectError(replaced(kGood, "local_damping = 0.2", "local_damping = 1"),
              lineOf(kGood, "local_damping = 0.2"), {"local_damping"});
}

TEST(SceneFile, ContactPointMethodIsReadAndChecked) {
  const SceneDef s = parseScene(kGood, "good.toml");
  EXPECT_EQ(s.contactPoint.method, ContactPointMethod::BulletManifold);
  EXPECT_EQ(s.contactPoint.weight, CentroidWeight::Area);
  EXPECT_DOUBLE_EQ(s.contactPoint.featureAngle, 0.02);
  expectError(replaced(kGood, "point = \"bullet_manifold\"", "point = \"face_centriod\""),
              lineOf(kGood, "point = \"bullet_manifold\""),
              {"contact.point", "did you mean 'face_centroid'?", "face_centroid, epa, bullet_manifold"});
  expectError(replaced(kGood, "feature_angle = 0.02", "feature_angle = 0.5"),
              lineOf(kGood, "feature_angle = 0.02"), {"contact.feature_angle"});
}

TEST(SceneFile, OutputSurfacesAreCompactByDefaultAndChecked) {
  EXPECT_EQ(parseScene(replaced(kGood, "surfaces = \"full\"\n", ""), "test.toml").outputSurfaces,
            SurfaceOutput::Compact);
  EXPECT_EQ(parseScene(replaced(kGood, "surfaces = \"full\"", "surfaces = \"compact\""), "test.toml")
                .outputSurfaces,
            SurfaceOutput::Compact);
  expectError(replaced(kGood, "surfaces = \"full\"", "surfaces = \"compcat\""),
              lineOf(kGood, "surfaces = \"full\""),
              {"output.surfaces", "unknown value 'compcat'", "did you mean 'compact'?",
               "valid: compact, full"});
  expectError(replaced(kGood, "surfaces = \"full\"", "surfaces = true"),
              lineOf(kGood, "surfaces = \"full\""), {"output.surfaces", "expected a string"});
}

TEST(SceneFile, CrownAngleIsReadAndCheckedAgainstTheFeatureAngle) {
  const std::string crowned = replaced(kGood, "point = \"bullet_manifold\"", "point = \"crowned\"\ncrown_angle = 0.001");
  const SceneDef s = parseScene(crowned, "crowned.toml");
  EXPECT_EQ(s.contactPoint.method, ContactPointMethod::Crowned);
  EXPECT_DOUBLE_EQ(s.contactPoint.crownAngle, 0.001);
  // The feature angle is 0.02 here: a crown must stay below a quarter of it.
  expectError(replaced(crowned, "crown_angle = 0.001", "crown_angle = 0.006"), lineOf(crowned, "crown_angle = 0.001"),
              {"contact.crown_angle", "0.005"});
  expectError(replaced(crowned, "crown_angle = 0.001", "crown_angle = 0"), lineOf(crowned, "crown_angle = 0.001"),
              {"contact.crown_angle"});
  EXPECT_EQ(parseScene(R"(
[[material]]
name = "m"
density = 1000
)", "min.toml").contactPoint.method, ContactPointMethod::Crowned);
}

TEST(SceneFile, GravityRampIsReadAndChecked) {
  const std::string ramped = replaced(kGood, "local_damping = 0.2", "local_damping = 0.2\ngravity_ramp = 0.1");
  const SceneDef s = parseScene(ramped, "ramped.toml");
  EXPECT_DOUBLE_EQ(s.gravityRamp, 0.1);
  EXPECT_EQ(s.gravityAt(0.0), Vec3::Zero());
  EXPECT_LT((s.gravityAt(0.05) - 0.5 * s.gravity).norm(), 1e-12 * s.gravity.norm());
  EXPECT_EQ(s.gravityAt(0.1), s.gravity);
  expectError(replaced(ramped, "gravity_ramp = 0.1", "gravity_ramp = -1"), lineOf(ramped, "gravity_ramp = 0.1"),
              {"simulation.gravity_ramp", ">= 0"});
}

TEST(SceneFile, MinimalSceneUsesDefaults) {
  const SceneDef s = parseScene(R"(
[[material]]
name = "m"
density = 1000
)",
                                "min.toml");
  const SceneDef d;
  EXPECT_EQ(s.gravity, d.gravity);
  EXPECT_EQ(s.timeStep, 0.0);
  EXPECT_EQ(s.endTime, d.endTime);
  EXPECT_EQ(s.settleEnergyRatio, 0.0);  // no [settle]: never settles early
  EXPECT_EQ(s.settleSpeedRatio, 0.0);
  EXPECT_EQ(s.outputDirectory, d.outputDirectory);
  EXPECT_FALSE(s.vessel.present);
  EXPECT_TRUE(s.insertions.empty());
}

TEST(SceneFile, AutoTimeStep) {
  const SceneDef s = parseScene(replaced(kGood, "time_step = 1e-6", "time_step = \"auto\""),
                                "test.toml");
  EXPECT_EQ(s.timeStep, 0.0);
  expectError(replaced(kGood, "time_step = 1e-6", "time_step = \"fast\""),
              lineOf(kGood, "time_step = 1e-6"), {"simulation.time_step", "\"auto\""});
}

TEST(SceneFile, UnknownKeySuggestsClosest) {
  expectError(replaced(kGood, "density = 2500.0", "densty = 2500.0"),
              lineOf(kGood, "density = 2500.0"),
              {"material[0].densty", "unknown key", "did you mean 'density'?", "name, density"});
  // Swapped letters count as one edit.
  expectError(replaced(kGood, "friction = 0.4", "firction = 0.4"),
              lineOf(kGood, "friction = 0.4"),
              {"interaction[0].firction", "did you mean 'friction'?"});
  expectError(replaced(kGood, "[vessel]", "[vessle]"), lineOf(kGood, "[vessel]"),
              {"vessle", "did you mean 'vessel'?"});
}

TEST(SceneFile, UnknownKeyWithoutCloseMatchListsValidKeys) {
  const std::string text = replaced(kGood, "seed = 42", "colour = \"red\"");
  expectError(text, lineOf(kGood, "seed = 42"),
              {"insertion[0].colour", "unknown key", "valid keys: count, shapes"});
  try {
    parseScene(text, "test.toml");
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
  }
}

TEST(SceneFile, WrongTypeNamesExpectedType) {
  expectError(replaced(kGood, "end_time = 2.5", "end_time = \"long\""),
              lineOf(kGood, "end_time = 2.5"),
              {"simulation.end_time", "expected a number", "got a string"});
  expectError(replaced(kGood, "count = 100", "count = 100.0"), lineOf(kGood, "count = 100"),
              {"insertion[0].count", "expected an integer", "floating-point"});
  expectError(replaced(kGood, "random_orientation = false", "random_orientation = 0"),
              lineOf(kGood, "random_orientation = false"),
              {"insertion[0].random_orientation", "expected a boolean"});
  expectError(replaced(kGood, "gravity = [0, 0, -9.8]", "gravity = [0, -9.8]"),
              lineOf(kGood, "gravity = [0, 0, -9.8]"),
              {"simulation.gravity", "3 numbers", "2 elements"});
  expectError(replaced(kGood, "[simulation]", "[[simulation]]"), lineOf(kGood, "[simulation]"),
              {"simulation", "expected a table", "[simulation]"});
}

TEST(SceneFile, OutOfRangeValues) {
  expectError(replaced(kGood, "density = 7800", "density = -5"), lineOf(kGood, "density = 7800"),
              {"material[1].density", "must be > 0", "got -5"});
  expectError(replaced(kGood, "density = 2500.0", "density = 0"),
              lineOf(kGood, "density = 2500.0"), {"material[0].density", "> 0"});
  expectError(replaced(kGood, "restitution = 0.3", "restitution = 1.5"),
              lineOf(kGood, "restitution = 0.3"),
              {"interaction[0].restitution", "in [0, 1]", "1.5"});
  expectError(replaced(kGood, "friction = 0.4", "friction = -0.1"),
              lineOf(kGood, "friction = 0.4"), {"interaction[0].friction", ">= 0"});
  expectError(replaced(kGood, "radius = 0.003", "radius = 0"), lineOf(kGood, "radius = 0.003"),
              {"shape[0].radius", "> 0"});
  expectError(replaced(kGood, "edges = [0.004, 0.005, 0.006]", "edges = [0.004, -0.005, 0.006]"),
              lineOf(kGood, "edges = [0.004"), {"shape[1].edges[1]", "> 0"});
  expectError(replaced(kGood, "count = 100", "count = 20000000"), lineOf(kGood, "count = 100"),
              {"insertion[0].count", "[1, 10000000]"});
  // An insertion of nothing is a slip, not a scene: it used to run silently to end_time.
  expectError(replaced(kGood, "count = 100", "count = 0"), lineOf(kGood, "count = 100"),
              {"insertion[0].count", "[1, 10000000]", "got 0"});
  expectError(replaced(kGood, "z_max = 0.15", "z_max = 0.005"), lineOf(kGood, "z_max = 0.15"),
              {"insertion[0].region.z_max", "> 0.01"});
  expectError(replaced(kGood, "rounding = 0.0002", "rounding = 0.001"),
              lineOf(kGood, "rounding = 0.0002"), {"shape[1].rounding", "in [0, 0.0005]"});
}

TEST(SceneFile, NegativeTimeStep) {
  expectError(replaced(kGood, "time_step = 1e-6", "time_step = -1e-6"),
              lineOf(kGood, "time_step = 1e-6"), {"simulation.time_step", ">= 0"});
}

TEST(SceneFile, NanAndInfinityRefused) {
  expectError(replaced(kGood, "end_time = 2.5", "end_time = inf"), lineOf(kGood, "end_time = 2.5"),
              {"simulation.end_time", "finite"});
  expectError(replaced(kGood, "point = [-0.035, 0, 0]", "point = [nan, 0, 0]"),
              lineOf(kGood, "point = [-0.035"), {"plane[0].point[0]", "finite"});
}

TEST(SceneFile, UndefinedMaterialReference) {
  const std::string insertionMaterial = "material = \"glass\"\nregion = { radius = 0.02";
  expectError(replaced(kGood, insertionMaterial, "material = \"glas\"\nregion = { radius = 0.02"),
              lineOf(kGood, insertionMaterial),
              {"insertion[0].material", "'glas' is not defined", "did you mean 'glass'?",
               "glass, steel"});
  expectError(replaced(kGood, "materials = [\"steel\", \"glass\"]",
                       "materials = [\"steel\", \"rubber\"]"),
              lineOf(kGood, "materials = [\"steel\""),
              {"interaction[1].materials[1]", "'rubber' is not defined"});
}

TEST(SceneFile, UndefinedShapeReference) {
  expectError(replaced(kGood, "shapes = \"wedge\"", "shapes = \"wegde\""),
              lineOf(kGood, "shapes = \"wedge\""),
              {"insertion[1].shapes", "shape 'wegde' is not defined", "did you mean 'wedge'?"});
  expectError(replaced(kGood, "tet = 1, ball", "tetra = 1, ball"), lineOf(kGood, "tet = 1, ball"),
              {"insertion[0].shapes.tetra", "not defined", "did you mean 'tet'?"});
  expectError(replaced(kGood, "tet = 1, ball = 2, brick = 1", "tet = 0, ball = 0"),
              lineOf(kGood, "tet = 1, ball"), {"insertion[0].shapes", "sum to more than 0"});
}

TEST(SceneFile, TomlSyntaxError) {
  const int line = lineOf(kGood, "friction = 0.4");
  try {
    parseScene(replaced(kGood, "friction = 0.4", "friction = = 0.4"), "test.toml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("test.toml:" + std::to_string(line) + ":", 0), 0u);
    EXPECT_NE(std::string(e.what()).find("TOML syntax error"), std::string::npos);
  }
  // A key given twice is a syntax error in TOML.
  expectError(replaced(kGood, "friction = 0.4", "friction = 0.4\nfriction = 0.5"), line + 1,
              {"TOML syntax error", "friction"});
}

TEST(SceneFile, MissingRequiredKeyNamesTable) {
  const std::string text = replaced(kGood, "name = \"steel\"\ndensity = 7800\n", "name = \"steel\"\n");
  expectError(text, lineOf(kGood, "[[material]]\nname = \"steel\""),
              {"material[1]", "missing required key 'density'", "[[material]]"});
  expectError(replaced(kGood, "stiffness = 1e5", ""), lineOf(kGood, "[[interaction]]\nmaterials = [\"steel\""),
              {"interaction[1]", "collision_time", "stiffness"});
}

TEST(SceneFile, DuplicateNames) {
  expectError(replaced(kGood, "name = \"steel\"", "name = \"glass\""),
              lineOf(kGood, "name = \"steel\""),
              {"material[1].name", "duplicate material name 'glass'",
               "line " + std::to_string(lineOf(kGood, "name = \"glass\""))});
  expectError(replaced(kGood, "name = \"tet\"", "name = \"ball\""), lineOf(kGood, "name = \"tet\""),
              {"shape[2].name", "duplicate shape name 'ball'"});
  expectError(replaced(kGood, "materials = [\"steel\", \"glass\"]",
                       "materials = [\"glass\", \"glass\"]"),
              lineOf(kGood, "materials = [\"steel\""),
              {"interaction[1].materials", "second [[interaction]]"});
}

TEST(SceneFile, StiffnessAndCollisionTimeExclusive) {
  expectError(replaced(kGood, "stiffness = 1e5", "stiffness = 1e5\ncollision_time = 1e-5"),
              lineOf(kGood, "stiffness = 1e5") + 1, {"interaction[1]", "either stiffness"});
}

TEST(SceneFile, MissingInteractionForOccurringPair) {
  const std::string text = replaced(kGood, "materials = [\"steel\", \"glass\"]\nstiffness = 1e5",
                                    "materials = [\"steel\", \"steel\"]\nstiffness = 1e5");
  // Reported where the material is first given to a particle.
  expectError(text, lineOf(kGood, "material = \"glass\""),
              {"particle[0].material", "no [[interaction]]", "'glass' and 'steel'", "vessel"});
}

TEST(SceneFile, ShapeTypeChecks) {
  expectError(replaced(kGood, "type = \"cuboid\"", "type = \"cubiod\""),
              lineOf(kGood, "type = \"cuboid\""),
              {"shape[1].type", "unknown shape type 'cubiod'", "did you mean 'cuboid'?"});
  expectError(replaced(kGood, "radius = 0.003", "radius = 0.003\nedge = 0.002"),
              lineOf(kGood, "radius = 0.003") + 1,
              {"shape[0].edge", "not used by a shape of type 'sphere'"});
}

TEST(SceneFile, PolyhedronVertexChecks) {
  const std::string flat = "vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]";
  const std::string from =
      "vertices = [[0, 0, 0], [0.004, 0, 0], [0, 0.004, 0], [0, 0, 0.004], [0.004, 0.004, 0]]";
  expectError(replaced(kGood, from, flat), lineOf(kGood, "vertices = "),
              {"shape[3].vertices", "coplanar"});
  expectError(replaced(kGood, from, "vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]"),
              lineOf(kGood, "vertices = "), {"shape[3].vertices", "at least 4 points"});
  expectError(replaced(kGood, from, "vertices = [[0, 0, 0], [1, 0], [0, 1, 0], [0, 0, 1]]"),
              lineOf(kGood, "vertices = "), {"shape[3].vertices[1]", "3 numbers"});
}

TEST(SceneFile, RegionChecks) {
  // The region holds whole particles, so it may come closer to the vessel wall (and the
  // plane at x = -0.035) than a bounding radius, but not beyond.
  EXPECT_NO_THROW(parseScene(
      replaced(kGood, "radius = 0.02, z_min = 0.01", "radius = 0.035, z_min = 0.0"), "t.toml"));
  expectError(replaced(kGood, "radius = 0.02, z_min = 0.01", "radius = 0.041, z_min = 0.01"),
              lineOf(kGood, "radius = 0.02, z_min"),
              {"insertion[0].region.radius", "vessel radius 0.04"});
  expectError(replaced(kGood, "radius = 0.02, z_min = 0.01", "radius = 0.02, z_min = -0.001"),
              lineOf(kGood, "radius = 0.02, z_min"), {"insertion[0].region.z_min", "bottom"});
  // The plane at x = -0.035 facing +x: a region reaching x = -0.02 lies behind one at -0.01.
  expectError(replaced(kGood, "point = [-0.035, 0, 0]", "point = [-0.01, 0, 0]"),
              lineOf(kGood, "region = { radius = 0.02"), {"insertion[0].region", "plane[0]"});
  // The tetrahedron (bounding radius ~4.3 mm) must fit.
  expectError(replaced(kGood, "radius = 0.02, z_min = 0.01", "radius = 0.004, z_min = 0.01"),
              lineOf(kGood, "radius = 0.02, z_min"), {"insertion[0].region.radius", "fit"});
  expectError(replaced(kGood, "z_min = 0.01, z_max = 0.15", "z_min = 0.01, z_max = 0.016"),
              lineOf(kGood, "radius = 0.02, z_min"), {"insertion[0].region.z_max", "tall"});
  // Far more than random placement can fit.
  expectError(replaced(kGood, "count = 100", "count = 2000"), lineOf(kGood, "count = 100"),
              {"insertion[0].count", "region larger or the count smaller"});
}

TEST(SceneFile, ParticleChecks) {
  expectError(replaced(kGood, "position = [0, 0, 0.19]", "position = [0.05, 0, 0.19]"),
              lineOf(kGood, "position = [0, 0, 0.19]"),
              {"particle[0].position", "outside the vessel"});
  expectError(replaced(kGood, "orientation = [2, 0, 0, 0]", "orientation = [0, 0, 0, 0]"),
              lineOf(kGood, "orientation = [2, 0, 0, 0]"),
              {"particle[1].orientation", "must not be zero"});
  expectError(replaced(kGood, "orientation = [2, 0, 0, 0]", "orientation = [1, 0, 0]"),
              lineOf(kGood, "orientation = [2, 0, 0, 0]"),
              {"particle[1].orientation", "[w, x, y, z]"});
  expectError(replaced(kGood, "angle_deg = 90", "angel_deg = 90"), lineOf(kGood, "angle_deg = 90"),
              {"particle[0].orientation.angel_deg", "did you mean 'angle_deg'?"});
  expectError(replaced(kGood, "shape = \"brick\"", "shape = \"bricks\""),
              lineOf(kGood, "shape = \"brick\""),
              {"particle[0].shape", "'bricks' is not defined", "did you mean 'brick'?"});
  // A steel particle needs a steel-steel law, which the scene does not have.
  const std::string steelBall = replaced(
      kGood, "shape = \"ball\"\nmaterial = \"glass\"", "shape = \"ball\"\nmaterial = \"steel\"");
  expectError(steelBall, lineOf(kGood, "shape = \"ball\"\nmaterial = \"glass\"") + 1,
              {"particle[1].material", "'steel' and 'steel'"});
}

TEST(SceneFile, ArrayOfTablesWrittenAsTable) {
  const SceneDef s = parseScene("[[material]]\nname = \"a\"\ndensity = 1\n", "t.toml");
  EXPECT_EQ(s.materials.size(), 1u);
  expectError("[material]\nname = \"a\"\ndensity = 1\n", 1, {"material", "[[material]]"});
}

TEST(SceneFile, LoadMissingFile) {
  try {
    loadScene("no/such/scene.toml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "no/such/scene.toml");
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

// Every scene and study the project ships reads without an error: a key renamed in the
// reader, or a value it now refuses, is found here rather than by a user.
TEST(SceneFile, EveryShippedSceneAndStudyReads) {
  std::size_t scenes = 0, studies = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(CDEM_SOURCE_DIR "/data/scenes")) {
    if (e.path().extension() != ".toml") continue;
    const std::string path = e.path().string();
    SCOPED_TRACE(path);
    // A study names its base scene at its top; a scene has no such key.
    if (readText(e.path()).rfind("base = ", 0) == 0 || readText(e.path()).find("\nbase = ") != std::string::npos) {
      const Study study = readStudy(path);
      EXPECT_FALSE(makeCases(study, "out").empty());
      ++studies;
    } else {
      EXPECT_NO_THROW(loadScene(path));
      ++scenes;
    }
  }
  EXPECT_GE(scenes, 50u);
  EXPECT_GE(studies, 4u);
}

}  // namespace
}  // namespace cdem::io
