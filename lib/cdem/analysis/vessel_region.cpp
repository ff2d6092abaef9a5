#include "cdem/analysis/vessel_region.h"

#include <algorithm>
#include <cmath>

#include "cdem/collision/mesh_distance.h"
#include "cdem/world/model.h"

namespace cdem::analysis {

namespace {
// A wall faces up (a floor) when its normal is within 45 degrees of +z.
constexpr double kFloorCosine = 0.70710678118654752;

collision::Aabb join(const collision::Aabb& a, const collision::Aabb& b) {
  return {a.lo.cwiseMin(b.lo), a.hi.cwiseMax(b.hi)};
}
}  // namespace

// A mesh wall as it stands at the packing's time: points are taken into the frame it was
// placed in at t = 0, where its triangles and tree are.
struct VesselRegion::Mesh {
  Mesh(std::shared_ptr<const MeshWallInfo> w, double t)
      : info(std::move(w)), distance(info->mesh, info->tree), time(t) {}
  std::shared_ptr<const MeshWallInfo> info;
  collision::MeshDistance distance;
  double time;
  Vec3 placed(const Vec3& x) const { return info->motion.toPlaced(time, x); }
  Wall nearest(const Vec3& x) const {
    const collision::MeshDistance::Near n = distance.nearest(placed(x));
    return {n.distance, info->motion.turnAt(time) * n.normal};
  }
  collision::Aabb box() const {
    const collision::Aabb& b = info->bounds;
    collision::Aabb out{Vec3::Constant(HUGE_VAL), Vec3::Constant(-HUGE_VAL)};
    for (int k = 0; k < 8; ++k) {
      const Vec3 corner((k & 1) ? b.hi.x() : b.lo.x(), (k & 2) ? b.hi.y() : b.lo.y(), (k & 4) ? b.hi.z() : b.lo.z());
      const Vec3 x = info->motion.toWorld(time, corner);
      out = join(out, {x, x});
    }
    return out;
  }
};

VesselRegion::VesselRegion(const World& world) : scene_(world.scene()) {
  const Particles& p = world.particles();
  for (const auto& wall : world.meshWalls())
    if (wall->presentAt(world.time())) {
      meshes_.emplace_back(wall, world.time());
      triangles_ += wall->mesh.triangles.size();
    }
  cylindrical_ = scene_.vessel.present && meshes_.empty();
  radius_ = scene_.vessel.radius;
  if (!scene_.vessel.present && scene_.planes.empty() && meshes_.empty())
    throw Error("packing analysis: the scene has no walls; a packing is measured inside a [vessel], "
                "[[plane]]s or [[wall]] meshes");
  // The finite walls' box, then the particles' inside the walls.
  bool finite = false;
  collision::Aabb walls;
  if (scene_.vessel.present) {
    walls = {Vec3(-radius_, -radius_, 0), Vec3(radius_, radius_, scene_.vessel.height)};
    finite = true;
  }
  for (const Mesh& m : meshes_) {
    walls = finite ? join(walls, m.box()) : m.box();
    finite = true;
  }
  collision::Aabb grains{Vec3::Constant(HUGE_VAL), Vec3::Constant(-HUGE_VAL)};
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!inside(p.position[i])) {
      ++outside_;
      continue;
    }
    const Vec3 r = Vec3::Constant(p.boundingRadius[i]);
    grains = join(grains, {p.position[i] - r, p.position[i] + r});
  }
  // On each axis the finite walls' extent where they have one (the space below the lowest
  // grain is vessel too), else the grains'; never above the grains.
  box_ = grains;
  for (int k = 0; k < 3 && finite; ++k)
    if (walls.hi(k) > walls.lo(k)) {
      box_.lo(k) = walls.lo(k);
      box_.hi(k) = std::min(walls.hi(k), k == 2 ? grains.hi(k) : walls.hi(k));
    }
}

VesselRegion::~VesselRegion() = default;

VesselRegion::Wall VesselRegion::nearestWall(const Vec3& x) const {
  const double rho = std::hypot(x.x(), x.y());
  if (cylindrical_) return {radius_ - rho, rho > 0 ? Vec3(-x.x() / rho, -x.y() / rho, 0) : Vec3(-Vec3::UnitX())};
  Wall best{HUGE_VAL, Vec3::UnitZ()};
  auto consider = [&](const Wall& w) {
    if (w.distance < best.distance) best = w;
  };
  if (scene_.vessel.present) {
    consider({radius_ - rho, rho > 0 ? Vec3(-x.x() / rho, -x.y() / rho, 0) : Vec3(-Vec3::UnitX())});
    consider({x.z(), Vec3::UnitZ()});
  }
  for (const PlaneDef& plane : scene_.planes) consider({plane.normal.dot(x - plane.point), plane.normal});
  for (const Mesh& m : meshes_) consider(m.nearest(x));
  return best;
}

bool VesselRegion::inside(const Vec3& x) const {
  if (cylindrical_) return std::hypot(x.x(), x.y()) <= radius_ && x.z() >= 0;
  return nearestWall(x).distance >= 0;
}

bool VesselRegion::clearOfWalls(const Vec3& x, double wallGap, double floorGap) const {
  auto gap = [&](const Vec3& normal) { return normal.z() > kFloorCosine ? floorGap : wallGap; };
  if (scene_.vessel.present && (radius_ - std::hypot(x.x(), x.y()) < wallGap || x.z() < floorGap)) return false;
  for (const PlaneDef& plane : scene_.planes)
    if (plane.normal.dot(x - plane.point) < gap(plane.normal)) return false;
  const double largest = std::max(wallGap, floorGap);
  for (const Mesh& m : meshes_) {
    const Wall w = m.nearest(x);
    if (w.distance < 0) return false;
    if (w.distance >= largest) continue;
    // The nearest floor and the nearest other wall, each against its own gap.
    const Quat turn = m.info->motion.turnAt(m.time);
    const Vec3 at = m.placed(x);
    auto floor = [&](const Vec3& n) { return (turn * n).z() > kFloorCosine; };
    if (m.distance.nearestWhere(at, floor, floorGap) < floorGap) return false;
    if (m.distance.nearestWhere(at, [&](const Vec3& n) { return !floor(n); }, wallGap) < wallGap) return false;
  }
  return true;
}

}  // namespace cdem::analysis
