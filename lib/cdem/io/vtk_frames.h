#pragma once
// The files of a ParaView time series, one function each. VtkSeriesWriter puts them
// together for a running World; they take plain state so that they can also be used
// (and tested) without one. Every .vtp is zlib-compressed appended raw binary, written to a
// temporary name and renamed, so a reader never sees half a file.
#include <string>
#include <vector>

#include "cdem/common.h"
#include "cdem/contact/contact.h"
#include "cdem/dynamics/particles.h"
#include "cdem/geometry/shape.h"
#include "cdem/world/scene_def.h"

namespace cdem::io {

/// Particle surfaces in world coordinates: each shape's `surface` (principal frame) turned
/// by the particle's orientation and moved to its position (m). One triangle per cell, with
/// cell fields id, shape, velocity (m/s), angular_velocity (rad/s, world frame) and
/// coordination. `coordination` holds one count per particle, or is empty for zeros.
/// `time` (s) is stored as the field TimeValue. Throws cdem::Error if writing fails.
/// `extra` adds named per-particle cell fields (one value per particle), such as the
/// order parameters of a packing's analysis.
struct ParticleField {
  std::string name;
  std::vector<double> values;  ///< one per particle
};
void writeParticlesVtp(const std::string& path, const Particles& particles,
                       const std::vector<geometry::Shape>& shapes,
                       const std::vector<int>& coordination, double time,
                       const std::vector<ParticleField>& extra = {});

/// The compact frame: each particle as one vertex cell at its centre (m), with point fields
/// id, shape (index into `shapes`), orientation (unit quaternion w, x, y, z, principal frame
/// -> world: the order of ParaView's "3D Glyphs" in its Quaternion mode), bounding_radius
/// (m), velocity (m/s), angular_velocity (rad/s, world frame), coordination (as in
/// writeParticlesVtp) and `extra`. Real values are single precision, as the frame is for
/// looking at; ids stay integers. With writeShapesVtp, a glyph of shape s turned by
/// `orientation` and moved to the point is that particle's surface in writeParticlesVtp.
/// Throws cdem::Error if a shape id or a field's length is wrong, or writing fails.
void writeParticlePointsVtp(const std::string& path, const Particles& particles,
                            std::size_t shapeCount, const std::vector<int>& coordination,
                            double time, const std::vector<ParticleField>& extra = {});

/// Every shape's surface in its principal frame (m), once per run, for the glyphs of the
/// compact frames: triangles with cell fields shape (the index) and volume (m^3, of the body
/// itself rather than of its inscribed tessellation).
void writeShapesVtp(const std::string& path, const std::vector<geometry::Shape>& shapes);

/// The ParaView script written beside compact frames (cdem/io/paraview_view.py): it opens
/// `pvdFile` (relative to the script's folder) and shows each particle as its shape.
std::string paraviewViewScript(const std::string& pvdFile);

/// Touching contacts as line cells: between the two centres, or for a wall (b >= kWallBase)
/// from the particle centre to the contact point. Cell fields: force (N, on B),
/// normal_force (N, force . normal, > 0 when pushing apart) and overlap (m).
void writeContactsVtp(const std::string& path, const Particles& particles,
                      const std::vector<ContactRecord>& contacts, double time);

/// The scene's walls: the vessel as its open side (z from 0 to its height) and bottom disc,
/// each plane as a square patch centred on its point, large enough to hold the vessel,
/// the insertion regions and `particles`, and each [[wall]]'s triangles. Cell field: material
/// (index in scene.materials).
/// A moving [[wall]] is drawn where it is at `time` (s).
void writeWallsVtp(const std::string& path, const SceneDef& scene, const Particles& particles, double time = 0.0);

/// One DataSet line of a .pvd collection.
struct PvdEntry {
  double time = 0.0;  ///< s
  int part = 0;
  std::string file;   ///< relative to the .pvd's folder
};

/// The text of a .pvd collection listing `entries` in order.
std::string pvdText(const std::vector<PvdEntry>& entries);

}  // namespace cdem::io
