#pragma once
// Whether a triangle meets a box: the exact test behind a mesh wall's near triangles.
#include "cdem/collision/broad_phase.h"

namespace cdem::collision {

/// Whether the triangle (a, b, c) meets the box, its boundary included: the separating-axis
/// test over the box's three axes, the triangle's normal and the nine crossings of their
/// edges (Akenine-Moeller, "Fast 3D triangle-box overlap testing", 2001). A triangle whose
/// own box meets `box` may still pass it by: a long thin one across a corner does.
bool triangleMeetsBox(const Vec3& a, const Vec3& b, const Vec3& c, const Aabb& box);

}  // namespace cdem::collision
