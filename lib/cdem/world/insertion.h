#pragma once
// Random, non-overlapping initial placement.
#include <string>
#include <vector>

#include "cdem/common.h"
#include "cdem/random.h"
#include "cdem/world/scene_def.h"

namespace cdem {

struct Placement {
  ShapeId shape;
  Vec3 position;
  Quat orientation;
};

/// The shapes of an insertion's particles, one per particle, in the seeded random order in
/// which they are placed: exact counts per entry of def.shapes from its number fractions
/// (largest remainder); `groups[k]` lists the shapes of entry k (one shape, or a
/// population's members, which share the entry's count evenly).
std::vector<ShapeId> insertionOrder(const InsertionDef& def,
                                    const std::vector<std::vector<ShapeId>>& groups, Random& rng);

/// Places `batch` (reordered largest bounding sphere first, equal sizes keeping their
/// order) uniformly in def's cylindrical region, rejecting any position whose bounding
/// sphere meets one in `existing` or leaves the region. `radius` and `names` are indexed by
/// ShapeId. `existing` holds bounding spheres (centre, radius) and receives the new ones.
/// When a particle finds no place: with `partial`, it waits and the others are still tried;
/// `batch` is then reordered so that the placed ones come first (result.size() of them),
/// the waiting ones after. Without `partial`, cdem::Error says what to change.
std::vector<Placement> placeBatch(const InsertionDef& def, std::vector<ShapeId>& batch,
                                  const std::vector<double>& radius,
                                  const std::vector<std::string>& names, Random& rng,
                                  std::vector<std::pair<Vec3, double>>& existing, bool partial);

}  // namespace cdem
