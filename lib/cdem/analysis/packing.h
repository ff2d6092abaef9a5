#pragma once
// Measurements on a packing in its vessel: solid fraction overall and in a core region,
// profiles against the distance from the wall and the height, orientational order and
// coordination numbers split by contact type. A cylindrical [vessel] (axis z, bottom at
// z = 0) is sampled in shells about its axis; any other vessel (meshes, planes) by points
// inside every wall (analysis/vessel_region.h).
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "cdem/world/world.h"

namespace cdem::analysis {

class VesselRegion;

struct PackingOptions {
  /// The core region leaves out this many mean equivalent diameters d at the bottom, at the
  /// wall and below the bed's top. In a vessel of meshes or planes, the bottom's is kept
  /// from every wall that faces up (within 45 degrees of +z), the wall's from the others.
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
  /// A profile bin reached by fewer particles than this is marked sparse. Its solid is the
  /// slices of those particles, so its fraction is an average of that many pieces and is
  /// uncertain by about sqrt(phi (1 - phi) / n), 0.11 for 20: as large as the wall's own
  /// oscillation beyond its first peak. Near the axis the radial bins are thin cylinders a
  /// few grains reach (about 6 in a core 4.6 d high), and their fraction says where those
  /// grains happen to lie (0.93 there), not how the packing fills that radius. The sampling
  /// error (Profile::standardError) does not show this: it counts points, not grains.
  int minBinParticles = 20;
  /// An order bin with fewer particle centres than this is marked sparse: P2 of random axes
  /// has a spread of 0.30 a particle, so fewer than 10 leave its mean uncertain by > 0.1.
  int minOrderBinParticles = 10;
  /// Threads testing the sample points (0: all cores). Any count gives the same answer: the
  /// points are drawn in one sequence and counted as integers.
  int threads = 1;
};

/// A profile of solid fraction against a coordinate in units of d.
struct Profile {
  std::vector<double> x;              ///< bin centres (distance from the wall, or height), / d
  std::vector<double> solidFraction;  ///< exact volumes by sampling, per bin
  std::vector<double> standardError;  ///< of the sampling, sqrt(phi (1 - phi) / N)
  /// Particles reaching into the bin (their bounding spheres meet it).
  std::vector<int> particles;
  /// 1 where particles < PackingOptions::minBinParticles (kept, but marked).
  std::vector<std::uint8_t> sparse;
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
  /// Standard errors of the means, s / sqrt(n); NaN for fewer than 2 particles.
  std::array<double, 3> verticalError{}, wallError{};
  int particles = 0;
  bool sparse = true;  ///< fewer than PackingOptions::minOrderBinParticles
  /// The load-bearing coordination of the bin's particles that are not rattlers, and the
  /// fabric anisotropy of the particle contacts whose points lie in the bin, with their
  /// standard errors; NaN where the bin has none.
  double mechanicalCoordination = 0, mechanicalCoordinationError = 0;
  int contacts = 0;
  double anisotropy = 0, anisotropyError = 0;
  /// The order parameter of the first [[shape]] table's kind (`orderKind`) over its
  /// particles in the bin, with its error; NaN for OrderKind::None.
  double order = 0, orderError = 0;
};

/// The order parameter that suits a shape's symmetry, from its principal moments: cubatic for
/// cubes; the nematic order S of the long axis for rods (prolate: one moment smaller than
/// the other two by more than they differ), of the short axis for plates (oblate); none for
/// spheres and other bodies without an axis to order (equal moments, not a cube).
enum class OrderKind { None, Cubatic, NematicLong, NematicShort };
const char* orderKindName(OrderKind k);  ///< "none", "cubatic", "nematic_long", "nematic_short"

/// Order and coordination of the particles of one [[shape]] table (a population's members
/// together), with the standard errors of the means (s / sqrt(n); NaN for one particle).
struct ShapeMeasures {
  std::string shape;  ///< the [[shape]] table's name
  int particles = 0;
  std::array<double, 3> p2Vertical{}, p2Wall{}, p2VerticalError{}, p2WallError{};
  double cubatic = 0, cubaticError = 0;
  double meanCoordination = 0, coordinationError = 0;
  double wallContactsPerParticle = 0;
  /// The order parameter suited to the shape (OrderKind), with its standard error
  /// (jackknife); NaN for OrderKind::None. Nematic S is the largest eigenvalue of
  /// Q = <(3 u u - I) / 2> over the particles' axes u: 1 aligned, about 1.5 / sqrt(n) random.
  OrderKind orderKind = OrderKind::None;
  double order = 0, orderError = 0;
};

/// Whether the bed was at rest when the packing was written, by the [settle] criterion (the
/// scene's, or the [settle] table's defaults where the scene has none).
struct BedState {
  std::string runStatus;      ///< the run's status from the packing file ("settled", ...), or ""
  double energyRatio = 0;     ///< kinetic energy / sum(m g d)
  double speedRatio = 0;      ///< the largest speed / sqrt(g d)
  double energyLimit = 0, speedLimit = 0;  ///< the criterion's limits
  double touchingNothing = 0;  ///< fraction of the particles without a contact (in flight)
  bool settled = false;       ///< both ratios below their limits
  /// "" for a settled bed with every particle touching something; else what is wrong, in words.
  std::string warning;
};

/// Contacts between particles (walls apart): their normals' fabric, their normal forces, and
/// the coordination of the particles that carry load.
struct ContactFabric {
  int contacts = 0;  ///< touching particle-particle contacts
  /// Fabric tensor <n n> (trace 1; isotropic: I / 3) and the standard errors of its
  /// components over the contacts.
  Mat3 fabric = Mat3::Zero(), fabricError = Mat3::Zero();
  Vec3 eigenvalues = Vec3::Zero();  ///< of the fabric tensor, ascending
  /// Deviatoric anisotropy a = sqrt(3/2 a_ij a_ij), a_ij = 15/2 (fabric - I/3) (the
  /// second-order density of normals E(n) = (1 + a_ij n_i n_j) / 4 pi): 0 isotropic, 7.5
  /// all normals along one axis; its standard error by the jackknife.
  double anisotropy = 0, anisotropyError = 0;
  double meanNormalForce = 0;  ///< N
  /// The normal forces' distribution: probability density of f / <f> in bins of 0.1 up to
  /// the largest, their spread (standard deviation of f / <f>).
  std::vector<double> forceBins, forceDensity;
  double forceSpread = 0;
  /// Rattlers carry no load: particles with fewer contacts (particles and walls) than
  /// loadBearingContacts, removed until none is left, and their contacts with them. The
  /// mechanical coordination is the contacts per remaining particle.
  double rattlerFraction = 0;
  double mechanicalCoordination = 0, mechanicalCoordinationError = 0;
  /// Per particle: its contacts with load-bearing particles and walls, -1 for a rattler.
  std::vector<int> loadContacts;
};

/// The contacts' fabric of a set of unit normals (ContactFabric's fields of that name).
struct Fabric {
  Mat3 tensor = Mat3::Zero(), error = Mat3::Zero();
  Vec3 eigenvalues = Vec3::Zero();
  double anisotropy = 0, anisotropyError = 0;
};
Fabric fabricOf(const std::vector<Vec3>& normals);

struct PackingAnalysis {
  int particles = 0;
  double meanDiameter = 0;  ///< mean equivalent-volume diameter d (m)
  double bedTop = 0;        ///< highest point of any particle (m)
  /// Sampled in cylindrical shells about the [vessel]'s axis; false: inside every wall.
  bool cylindrical = true;
  std::size_t wallTriangles = 0;  ///< of the [[wall]] meshes standing
  int particlesOutside = 0;       ///< centres outside the walls (left out of the bed's top and box)
  /// The largest distance of a point of the bed from the wall (m): the cylinder's radius.
  double wallReach = 0;
  double overallSolidFraction = 0;  ///< in the vessel up to the bed top
  double coreSolidFraction = 0;     ///< NaN when the bed is too small to hold a core
  double coreStandardError = 0;     ///< of the core estimate, sqrt(phi (1 - phi) / N)
  /// The core: radius and heights (m), from the options' exclusions. It is measured when it
  /// has room; otherwise `coreReason` says in words why not (too shallow, too narrow).
  /// Outside a cylinder the core is the points at least its exclusions from every wall:
  /// coreRadius is NaN, coreBottom the lowest point of the walls' box.
  double coreRadius = 0, coreBottom = 0, coreTop = 0;
  double coreVolume = 0;  ///< m^3
  bool coreMeasured = false;
  std::string coreReason;
  /// The radial profiles (solid fraction, order) span the core's height: none when the
  /// bed is too shallow for it.
  bool coreHeight() const { return coreTop > coreBottom; }
  /// Against distance from the wall (up to the axis), in the height of the core; outside a
  /// cylinder, from the nearest wall, below the core's top.
  Profile radial;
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
  /// orderBinWidth); empty bins hold zeros and particles = 0; none without a core height.
  std::vector<OrderBin> orderRadial;
  /// The kind of order the order bins' `order` measures: the first [[shape]] table's.
  OrderKind radialOrderKind = OrderKind::None;
  /// Per [[shape]] table with particles, in the scene's order.
  std::vector<ShapeMeasures> byShape;
  BedState state;
  ContactFabric fabric;
};

/// The fewest contacts a particle carries load with: 2 with friction (one contact cannot
/// hold a body against gravity, two can with friction; Silbert et al., Phys. Rev. E 65,
/// 031304, 2002), d + 1 = 4 without (the frictionless isostatic count needs a force balance
/// that two or three normals cannot give in three dimensions).
int loadBearingContacts(const SceneDef& scene);

/// The stages of analyzePacking that use contacts and motion (packing_contacts.cpp).
BedState measureBedState(const World& world);
ContactFabric measureContactFabric(const World& world);
/// The order parameter of `kind` over the particles' frames (columns: principal axes), and its
/// jackknife standard error.
std::pair<double, double> shapeOrder(OrderKind kind, const std::vector<Mat3>& frames);
/// The kind that suits a shape (OrderKind).
OrderKind orderKindOf(const geometry::Shape& shape);
/// A particle's frame with its principal axes as columns by ascending moment.
Mat3 sortedFrame(const geometry::Shape& shape, const Quat& orientation);
/// The order bins' contact and order profiles (OrderBin), from a.fabric and a.orderRadial.
void profileContacts(const World& world, const VesselRegion& region, const PackingOptions& o, PackingAnalysis& a);
/// The solid fractions outside a cylinder: overall, the core and the profiles, by points
/// drawn in the region's box and kept inside its walls (packing_region.cpp).
void measureSolidFractionsInWalls(const World& world, const VesselRegion& region, const PackingOptions& o,
                                  PackingAnalysis& a);

/// Analyses the world's current state. Throws cdem::Error when the scene has no walls.
PackingAnalysis analyzePacking(const World& world, const PackingOptions& options = {});

}  // namespace cdem::analysis
