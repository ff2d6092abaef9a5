#pragma once
// The space a packing can fill: inside every wall of the scene at the packing's time (the
// [vessel], the [[plane]]s and the [[wall]] meshes still standing). The packing analysis
// samples it; points outside the walls are not bed.
#include <memory>
#include <vector>

#include "cdem/collision/broad_phase.h"
#include "cdem/world/world.h"

namespace cdem::analysis {

class VesselRegion {
 public:
  /// Throws cdem::Error when the scene has no wall to bound a bed.
  explicit VesselRegion(const World& world);
  ~VesselRegion();
  VesselRegion(const VesselRegion&) = delete;
  VesselRegion& operator=(const VesselRegion&) = delete;

  /// The scene's walls are its cylindrical [vessel] (and planes), no [[wall]] standing: the
  /// analysis samples cylindrical shells about its axis, and the wall is the vessel's side.
  bool cylindrical() const { return cylindrical_; }
  double radius() const { return radius_; }  ///< of the [vessel] (m)

  struct Wall {
    double distance = 0;          ///< m: positive inside, negative outside
    Vec3 normal = Vec3::UnitZ();  ///< unit, into the vessel
  };
  /// The nearest wall. Cylindrical: the side, R - rho, and the inward radial direction.
  Wall nearestWall(const Vec3& x) const;
  /// Inside every wall (on its particles' side).
  bool inside(const Vec3& x) const;
  /// At least `wallGap` (m) from every wall, and `floorGap` from a wall that faces up
  /// (its normal within 45 degrees of +z: a floor, or a shallow conical bottom).
  bool clearOfWalls(const Vec3& x, double wallGap, double floorGap) const;
  /// A box that holds the bed (m): on each axis the finite walls' extent ([vessel], meshes),
  /// where they have one, else the particles' (centres inside, grown by their radii); its
  /// top no higher than the particles'.
  const collision::Aabb& box() const { return box_; }
  std::size_t triangles() const { return triangles_; }  ///< of the meshes standing
  std::size_t particlesOutside() const { return outside_; }

 private:
  struct Mesh;
  bool cylindrical_ = false;
  double radius_ = 0;
  const SceneDef& scene_;
  std::vector<Mesh> meshes_;
  collision::Aabb box_;
  std::size_t triangles_ = 0, outside_ = 0;
};

}  // namespace cdem::analysis
