#pragma once
// ParaView output: a .pvd time series of binary, zlib-compressed .vtp frames.
#include <string>
#include <vector>

#include "cdem/world/world.h"

namespace cdem::io {

/// Writes, in `directory`:
///   walls.vtp                 the vessel and plane walls (once)
/// (frame files carry the series name as a prefix, NAME_particles_NNNNNN.vtp, unless the
/// name is "series")
///   particles_NNNNNN.vtp      [output] surfaces = "compact" (the default): one point per
///                             particle, with point fields id, shape, orientation (w x y z),
///                             bounding_radius, velocity, angular_velocity, coordination;
///                             "full": particle surfaces in world coordinates, with cell
///                             fields id, shape, velocity, angular_velocity, coordination
///   shapes.vtp, view.py       compact only, once: each shape's surface in its principal
///                             frame, and the ParaView script that glyphs the particles
///                             with them (view.py is NAME_view.py like the frames)
///   contacts_NNNNNN.vtp       touching contacts as lines between the two centres, with
///                             force, normal_force, overlap (walls: to the contact point)
///   <name>.pvd                the series, rewritten after each frame
/// Every file is written to a temporary name and renamed, so a kill leaves every finished
/// frame readable and the .pvd valid.
class VtkSeriesWriter {
 public:
  VtkSeriesWriter(const std::string& directory, const std::string& name = "series");
  void writeFrame(const World& world);
  int framesWritten() const { return frame_; }
  /// Time (s) of the last frame written; -1 before the first.
  double lastFrameTime() const { return particleFrames_.empty() ? -1.0 : particleFrames_.back().first; }
  const std::string& pvdPath() const { return pvdPath_; }

 private:
  void writeWalls(const World& world);
  void writePvd();
  std::string directory_;
  std::string name_;
  std::string pvdPath_;
  int frame_ = 0;
  bool wallsWritten_ = false;
  std::vector<std::pair<double, std::string>> particleFrames_;
  std::vector<std::pair<double, std::string>> contactFrames_;
  std::vector<std::string> wallFrames_;  // a file a frame: walls.vtp, or with moving walls their own
};

}  // namespace cdem::io
