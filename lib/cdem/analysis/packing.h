#pragma once
// Measurements on a packing in a cylindrical vessel (axis z, bottom at z = 0): solid
// fraction overall and in a core region, radial and axial profiles, orientational order and
// coordination numbers split by contact type.
#include <array>
#include <cstdint>
#include <vector>

#include "cdem/world/world.h"

namespace cdem::analysis {

struct PackingOptions {
  /// The core region leaves out this many mean equivalent diameters d at the bottom, at the
  /// wall and below the bed's top.
  double bottomExclusion = 2.0;
  double wallExclusion = 2.0;
  double topExclusion = 2.0;
  double binWidth = 0.1;  ///< of the solid-fraction profiles, in units of d
  /// Of the order profiles, in units of d: they average particles (a few hundred per bin
  /// in a bed of thousands), not sample points, so they need wider bins.
  double orderBinWidth = 0.25;
  /// Sample points per volume estimate. The solid fraction is the fraction of random points
  /// (seeded, uniform in the region) inside a particle, each tested exactly against the
  /// rounded body: its standard error is sqrt(phi (1 - phi) / N) <= 0.5 / sqrt(N), 0.0016
  /// for the default.
  int samples = 100000;
  std::uint64_t seed = 1;
};

/// A profile of solid fraction against a coordinate in units of d.
struct Profile {
  std::vector<double> x;              ///< bin centres (distance from the wall, or height), / d
  std::vector<double> solidFraction;  ///< exact volumes by sampling, per bin
};

/// Counts of touching particle-particle contacts by the features that touch.
struct ContactTypes {
  int faceFace = 0, edgeFace = 0, edgeEdge = 0, point = 0;  ///< point: a vertex or curved surface
};

/// Orientational order of one particle's frame axes (as PackingAnalysis::p2Vertical).
struct ParticleOrder {
  std::array<double, 3> vertical{}, wall{};  ///< P2 with the vertical and the wall normal
  double cubatic = 0;       ///< this particle's term of the cubatic order
  double wallDistance = 0;  ///< of its centre from the vessel wall (m)
};

/// Mean P2 of the particles whose centres lie in one bin of distance from the wall.
struct OrderBin {
  double x = 0;  ///< bin centre, distance from the wall / d
  std::array<double, 3> vertical{}, wall{};
  int particles = 0;
};

struct PackingAnalysis {
  int particles = 0;
  double meanDiameter = 0;  ///< mean equivalent-volume diameter d (m)
  double bedTop = 0;        ///< highest point of any particle (m)
  double overallSolidFraction = 0;  ///< in the vessel up to the bed top
  double coreSolidFraction = 0;     ///< NaN when the bed is too small to hold a core
  double coreStandardError = 0;     ///< of the core estimate, sqrt(phi (1 - phi) / N)
  Profile radial;  ///< against distance from the wall (up to the axis), in the height of the core
  Profile axial;   ///< against height, over the whole cross-section
  /// P2 = <(3 cos^2 - 1) / 2> of each axis of the shape's frame (polyhedra: principal axes,
  /// smallest moment first; cylinders and ellipsoids: their own x, y, z, z being the
  /// cylinder's axis or the semi-axis c) with the
  /// vertical and with the wall normal (radial direction at the particle): 1 aligned, -1/2
  /// square to it, 0 random.
  std::array<double, 3> p2Vertical{}, p2Wall{};
  /// Cubatic order of the principal frames against the vessel's frame (x, y, z):
  /// (sum_jk (u_j . e_k)^4 - 9/5) / (3 - 9/5), 1 aligned, 0 random. Meaningful for cubes.
  double cubatic = 0;
  double meanCoordination = 0;       ///< particle-particle contacts per particle
  std::vector<int> coordinationHistogram;  ///< [k]: particles with k particle contacts
  double wallContactsPerParticle = 0;
  ContactTypes contactTypes;
  std::vector<int> coordination;     ///< per particle (particle contacts)
  std::vector<int> wallContacts;     ///< per particle
  std::vector<ParticleOrder> order;  ///< per particle
  /// P2 profiles against distance from the wall, over the core's height (bins of
  /// orderBinWidth); empty bins hold zeros and particles = 0.
  std::vector<OrderBin> orderRadial;
};

/// Analyses the world's current state. Throws cdem::Error without a cylindrical vessel.
PackingAnalysis analyzePacking(const World& world, const PackingOptions& options = {});

}  // namespace cdem::analysis
