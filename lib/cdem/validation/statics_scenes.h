#pragma once
// What the built cases' scenes share: 10 mm glass, the suite's step, a floor, blocks placed
// upright. Internal to the statics suite (statics*.cpp).
#include <string>

#include "cdem/geometry/shape.h"
#include "cdem/validation/statics.h"
#include "cdem/world/scene_def.h"

namespace cdem::validation::detail {

inline constexpr double kG = 9.81;      // m/s^2
inline constexpr double kEdge = 0.01;   // m: the grains are 10 mm
inline constexpr double kStepFraction = 0.02;  // of t_c: the suite's time step
// s: the statics cases are loaded by gravity growing over this time, as an incline is tilted
// or a stack is built slowly, so that what is measured is statics, not the shock of a
// weight switched on at full strength.
inline constexpr double kRamp = 0.2;
inline constexpr double kBlockFriction = 0.8;  // blocks: high enough that the tall ones tip
inline constexpr double kFaceFriction = 0.5;
inline constexpr std::int64_t kEnergySteps = 100000;  // the undamped bodies' run, in t_c / 50

inline double deg(double rad) { return rad * 180.0 / kPi; }
inline double rad(double deg) { return deg * kPi / 180.0; }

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

/// The incline angle (deg) at which a block of base / height `ratio` on the suite's incline
/// tips (statics: the centre of mass over the edge of the flat part of its base), and the
/// one at which a body of friction `mu` slides.
double tipAngle(double ratio);
double slideAngle(double mu);

/// A tower's scene (statics_towers.cpp): its blocks on a floor, at the automatic step, loaded
/// by gravity over kRamp, for its duration.
SceneDef towerScene(const TowerSpec& t, double collisionTime);

/// The scene of a built case (any family but "scene") at the run's stiffness and step.
SceneDef builtScene(const StaticsCase& c, const StaticsRun& run);

}  // namespace cdem::validation::detail
