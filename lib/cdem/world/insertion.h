#pragma once
// Random, non-overlapping initial placement.
#include <string>
#include <vector>

#include "cdem/common.h"
#include "cdem/world/scene_def.h"

namespace cdem {

struct Placement {
  ShapeId shape;
  Vec3 position;
  Quat orientation;
};

/// Exact counts per entry of def.shapes from its number fractions (largest remainder);
/// `groups[k]` lists the shapes of entry k (one shape, or a population's members, which
/// share the entry's count evenly). Then, largest bounding sphere first (equal sizes in
/// seeded random order), positions uniform in the cylindrical region, rejecting any whose
/// bounding sphere meets an earlier one or leaves the region. `radius` and `names` are
/// indexed by ShapeId. Throws cdem::Error if the region cannot hold them. `existing`
/// holds bounding spheres (centre, radius) already placed, and receives the new ones.
std::vector<Placement> placeParticles(const InsertionDef& def,
                                      const std::vector<std::vector<ShapeId>>& groups,
                                      const std::vector<double>& radius,
                                      const std::vector<std::string>& names,
                                      std::vector<std::pair<Vec3, double>>& existing);

}  // namespace cdem
