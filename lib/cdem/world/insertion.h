#pragma once
// Random, non-overlapping initial placement.
#include <vector>

#include "cdem/common.h"
#include "cdem/world/scene_def.h"

namespace cdem {

struct Placement {
  ShapeId shape;
  Vec3 position;
  Quat orientation;
};

/// Exact counts per shape from number fractions (largest remainder), in a seeded random
/// order; then positions uniform in the cylindrical region, rejecting any whose bounding
/// sphere meets an earlier one or leaves the region. Throws cdem::Error if the region
/// cannot hold them. `existing` holds bounding spheres (centre, radius) already placed.
std::vector<Placement> placeParticles(const InsertionDef& def, const std::vector<ShapeId>& shapes,
                                      const std::vector<double>& boundingRadius,
                                      std::vector<std::pair<Vec3, double>>& existing);

}  // namespace cdem
