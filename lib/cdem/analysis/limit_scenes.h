#pragma once
// What the near-limit suite's scenes share: 10 mm glass, the suite's step, a floor, blocks
// placed upright. Internal to the suite (limit_suite.cpp, limit_towers.cpp).
#include <string>

#include "cdem/geometry/shape.h"
#include "cdem/world/scene_def.h"

namespace cdem::analysis::detail {

inline constexpr double kG = 9.81;      // m/s^2
inline constexpr double kEdge = 0.01;   // m: the grains are 10 mm
inline constexpr double kStepFraction = 0.02;  // of t_c: the suite's time step
// s: the statics cases are loaded by gravity growing over this time, as an incline is tilted
// or a stack is built slowly, so that what is measured is statics, not the shock of a
// weight switched on at full strength.
inline constexpr double kRamp = 0.2;

/// Glass on glass at collision time t_c (s), with the given friction and restitution, at the
/// suite's step t_c / 50, without frames.
SceneDef baseScene(double collisionTime, double friction, double restitution);
/// The plane z = 0, of glass.
void addFloor(SceneDef& s);
void addCuboid(SceneDef& s, const std::string& name, const Vec3& edges);
/// The orientation that lines up a shape's input frame (a cuboid's given edges, a cylinder's
/// axis along z) with the world's: shapes are stored in their principal frame.
Quat uprightShape(const geometry::Shape& shape);
/// Height of a body's centre that puts its lowest point on z = floor.
double restingHeight(const geometry::Shape& shape, const Quat& q, double floor);
ParticleDef particle(const std::string& shape, const Vec3& x, const Quat& q, bool fixed = false);

}  // namespace cdem::analysis::detail

namespace cdem::analysis {
struct TowerSpec;
/// A tower's scene (limit_towers.cpp): its blocks on a floor, at the automatic step, loaded
/// by gravity over kRamp, for 2 s.
SceneDef towerScene(const TowerSpec& t, double collisionTime);
}  // namespace cdem::analysis

namespace cdem::analysis::detail {

}  // namespace cdem::analysis::detail
