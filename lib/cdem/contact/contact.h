#pragma once
// One contact between two bodies, as the force stage sees it and the output reports it.
#include <cstdint>

#include "cdem/common.h"

namespace cdem {

/// Geometry of an overlap from the narrow phase.
struct ContactGeometry {
  Vec3 normal = Vec3::Zero();  ///< unit, from body A towards body B
  double overlap = 0.0;        ///< penetration depth (m), > 0 when touching
  Vec3 point = Vec3::Zero();   ///< contact point, world frame (m)
};

/// A pair in the contact store, keyed by (a, b) with a < b. Walls use b = kWallBase + wall.
/// The store holds touching pairs and pairs within a step's travel of touching.
struct ContactRecord {
  std::int64_t key = 0;        ///< (a << 32) | b, sorts like (a, b)
  ParticleId a = 0;
  std::int32_t b = 0;
  ContactGeometry geometry;
  Vec3 tangentialSpring = Vec3::Zero();  ///< accumulated tangential displacement (m)
  Vec3 lastNormal = Vec3::Zero();        ///< warm start for the next narrow phase
  Vec3 force = Vec3::Zero();             ///< force on B (on A it is -force), world (N)
  Vec3 torqueA = Vec3::Zero();           ///< torque on A about its centre (N m)
  Vec3 torqueB = Vec3::Zero();           ///< torque on B about its centre (N m)
  bool active = false;    ///< within reach: the force stage acts on it
  bool touching = false;  ///< overlap > 0; otherwise a pair within the dashpot's reach
};

inline constexpr std::int32_t kWallBase = 1 << 30;
inline bool isWall(std::int32_t b) { return b >= kWallBase; }

inline std::int64_t contactKey(std::int32_t a, std::int32_t b) {
  return (static_cast<std::int64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

}  // namespace cdem
