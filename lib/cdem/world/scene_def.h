#pragma once
// What a scene asks for, as plain data with SI units and defaults. The io layer fills it
// from a TOML file; tests and benchmarks may fill it directly.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "cdem/common.h"
#include "cdem/contact/contact.h"

namespace cdem {

struct MaterialDef {
  std::string name;
  double density = 2500.0;  ///< kg/m^3, > 0
  /// Elastic constants, for Hertz-Mindlin contacts: Young's modulus E (Pa, > 0; infinite for
  /// a rigid wall; 0 = not given) and Poisson's ratio nu in [0, 0.5).
  double youngsModulus = 0.0;
  double poissonRatio = 0.25;
};

enum class ContactModelDef { Linear, HertzMindlin };

/// Contact law between two materials (the same law serves walls).
struct InteractionDef {
  std::string materialA, materialB;
  /// Linear spring-dashpot (stiffness or collisionTime), or Hertz-Mindlin (from the two
  /// materials' E and nu, with Tsuji's damping for the restitution).
  ContactModelDef model = ContactModelDef::Linear;
  /// Hertz-Mindlin: the normal impact speed (m/s) whose contact duration sets the automatic
  /// time step; faster impacts are shorter and resolved by fewer steps.
  double impactSpeed = 1.0;
  /// Normal spring k_n (N/m). If 0, set from collisionTime.
  double stiffness = 0.0;
  /// Collision time t_c (s) of a binary collision between two of the lightest particles
  /// of the scene; used when stiffness is 0.
  double collisionTime = 1e-4;
  double restitution = 0.5;               ///< normal coefficient of restitution e in [0, 1]
  double friction = 0.5;                  ///< Coulomb coefficient mu >= 0
  /// Rolling friction coefficient mu_r >= 0 (dimensionless): a rolling body meets the torque
  /// mu_r R* F_n; 0 (off) by default.
  double rollingFriction = 0.0;
  /// Damping ratio eta_r of the rolling spring below its limit (Ai et al. 2011 suggest 0.3).
  double rollingDampingRatio = 0.3;
  double tangentialStiffnessRatio = 2.0 / 7.0;  ///< k_t / k_n
  /// Tangential damping gamma_t as a fraction of the normal damping coefficient gamma_n,
  /// so that sticking contacts do not ring; 0 gives an undamped tangential spring.
  double tangentialDampingRatio = 1.0;
};

/// Mesh files are resolved by the io layer into `Polyhedron` vertices (their convex hull);
/// `Sand` and `Woodchips` are populations of unique random polyhedra.
enum class ShapeType {
  Sphere, Polyhedron, Cuboid, Tetrahedron, Ellipsoid, Cylinder, Sand, Woodchips
};

/// A distribution of a positive quantity: mean and relative standard deviation
/// (log-normal, so values stay positive; spread 0 gives the mean exactly).
struct Distribution {
  double mean = 1.0;
  double spread = 0.0;  ///< standard deviation / mean
};

/// A seeded population of unique random convex polyhedra.
struct PopulationDef {
  int count = 50;                  ///< number of unique shapes
  Distribution size{0.005, 0.1};   ///< equivalent-volume diameter (m)
  /// Aspect ratios of the principal extents L >= I >= S:
  /// elongation I / L and flatness S / I, each in (0, 1].
  Distribution elongation{0.8, 0.1};
  Distribution flatness{0.8, 0.1};
  int vertices = 24;               ///< points drawn per shape before the hull (>= 8)
  std::uint64_t seed = 1;
};

/// What reading a mesh file found (io/mesh_file.h), kept for the shape report.
struct MeshQualityDef {
  bool present = false;
  double scale = 1.0;                ///< file units -> m
  std::size_t triangles = 0;         ///< after welding
  /// Triangles dropped because welding made two of their corners one (slivers).
  std::size_t degenerateTriangles = 0;
  double weldTolerance = 0.0;        ///< m
  std::size_t parts = 0;             ///< pieces joined through shared edges
  std::size_t misorientedEdges = 0;  ///< before the triangles were turned to agree
  double meshVolume = 0.0;           ///< m^3
  double hullVolume = 0.0;           ///< m^3, of the convex hull the particle is
  double extent = 0.0;               ///< largest bounding-box edge (m)
  /// The units the file seems to be in: checked against expected_size, or a guess.
  std::string units;
};

struct ShapeDef {
  std::string name;
  ShapeType type = ShapeType::Sphere;
  double radius = 0.0;                 ///< sphere (m)
  Vec3 edges = Vec3::Zero();           ///< cuboid edges (m)
  /// Tetrahedron: edge of the base triangle (equilateral) (m), and the Zhao et al. (2015)
  /// family: height ratio (apex height over that of the regular tetrahedron on the same
  /// base) and eccentricity (distance of the apex's projection from the base centroid,
  /// over the base circumradius, towards a base vertex). 1 and 0 give the regular one.
  double edge = 0.0;
  double heightRatio = 1.0;
  double eccentricity = 0.0;
  Vec3 semiAxes = Vec3::Zero();        ///< ellipsoid semi-axes a, b, c (m)
  double diameter = 0.0;               ///< cylinder diameter (m)
  double length = 0.0;                 ///< cylinder length along its axis (m)
  /// Ellipsoid, cylinder: 0 keeps the analytic shape; n >= 6 asks for a polyhedral version
  /// with n facets around the axis (and n/2 rings for the ellipsoid).
  int facets = 0;
  std::vector<Vec3> vertices;          ///< polyhedron vertices (m), also from a mesh file
  std::string sourceFile;              ///< mesh file the vertices came from, if any
  MeshQualityDef mesh;                 ///< when from a mesh file
  PopulationDef population;            ///< sand, woodchips
  double rounding = -1.0;              ///< rounding radius (m); -1: the default (1% of the size)
  int line = 0;                        ///< where it was defined (for messages)
};

/// How the particles of a frame are written ([output] surfaces).
enum class SurfaceOutput { Compact, Full };

/// A cylindrical vessel: axis along z, flat bottom at z = 0, open top.
struct VesselDef {
  bool present = false;
  double radius = 0.05;  ///< inner radius (m)
  double height = 0.2;   ///< m (for the drawing and the domain check)
  std::string material;
};

/// An infinite plane wall: points x with normal . x >= offset are outside the wall.
struct PlaneDef {
  Vec3 normal = Vec3(0, 0, 1);  ///< unit, pointing into the free space
  Vec3 point = Vec3::Zero();    ///< a point on the plane (m)
  std::string material;
};

/// How a [[wall]] moves: its origin (where the scene placed the file's origin) moves at
/// `velocity`, and the wall turns about it at `angularVelocity`, from its place at t = 0.
/// Its pose is a function of the time, never summed from step to step.
struct WallMotion {
  Vec3 origin = Vec3::Zero();           ///< m, at t = 0
  Vec3 velocity = Vec3::Zero();         ///< m/s
  Vec3 angularVelocity = Vec3::Zero();  ///< rad/s, world frame
  bool moving() const { return velocity != Vec3::Zero() || angularVelocity != Vec3::Zero(); }
  Vec3 originAt(double t) const { return origin + t * velocity; }
  /// The turn since t = 0.
  Quat turnAt(double t) const {
    const double w = angularVelocity.norm();
    return w > 0 ? Quat(Eigen::AngleAxisd(w * t, angularVelocity / w)) : Quat::Identity();
  }
  /// Where the wall's point that was at x at t = 0 is at time t, and back.
  Vec3 toWorld(double t, const Vec3& x) const { return originAt(t) + turnAt(t) * (x - origin); }
  Vec3 toPlaced(double t, const Vec3& x) const { return origin + turnAt(t).conjugate() * (x - originAt(t)); }
  /// The velocity of the wall's point now at x, at time t (m/s).
  Vec3 velocityAt(double t, const Vec3& x) const { return velocity + angularVelocity.cross(x - originAt(t)); }
};

/// A wall of triangles read from a mesh file ([[wall]]): its triangles as the scene places
/// them at t = 0 (the file's scaled by `scale`, turned by `orientation`, then moved by
/// `position`), each facing the particles' side as the file has it, and how it moves.
struct WallDef {
  std::string sourceFile;  ///< the mesh file as found, for messages and the report
  double scale = 1.0;      ///< the file's units in metres
  Vec3 position = Vec3::Zero();        ///< m
  Quat orientation = Quat::Identity();
  std::vector<Vec3> vertices;          ///< m, placed
  std::vector<std::array<int, 3>> triangles;  ///< counter-clockwise seen from the particles
  std::string material;
  /// s: the wall is taken away at this time (an outlet that opens); infinite: it stays.
  double until = std::numeric_limits<double>::infinity();
  WallMotion motion;  ///< origin = position; still by default
};

/// Number fraction of one shape in an insertion.
struct ShapeFraction {
  std::string shape;
  double fraction = 1.0;
};

/// When an insertion's particles appear: all at once, in equal batches, or as a stream.
enum class InsertionMode { All, Batches, Stream };

struct InsertionDef {
  int count = 0;
  InsertionMode mode = InsertionMode::All;
  double startTime = 0.0;  ///< s, when the first particles appear
  int batches = 1;         ///< Batches: number of batches (>= 1)
  /// Batches and Stream: s between placements. A stream is placed in groups of
  /// rate * interval, so that the region is not searched every step.
  double interval = 0.0;
  double rate = 0.0;  ///< Stream: particles per second (> 0)

  /// How many of the count are due once placement k (0-based) has run.
  int dueAfter(int k) const {
    switch (mode) {
      case InsertionMode::All: return count;
      case InsertionMode::Batches:
        return static_cast<int>(
            std::min<std::int64_t>(count, (static_cast<std::int64_t>(count) * (k + 1)) / batches));
      case InsertionMode::Stream: {
        const double due = std::floor(rate * interval * (k + 1) + 1e-9);
        return due >= count ? count : static_cast<int>(due);
      }
    }
    return count;
  }
  /// The most particles one placement asks for.
  int largestPlacement() const {
    switch (mode) {
      case InsertionMode::All: return count;
      case InsertionMode::Batches: return (count + batches - 1) / batches;
      case InsertionMode::Stream:
        return static_cast<int>(std::min<double>(count, std::ceil(rate * interval)));
    }
    return count;
  }

  std::vector<ShapeFraction> shapes;
  std::string material;
  /// Cylindrical region: axis z through the origin (m).
  double regionRadius = 0.0;
  double regionZMin = 0.0;
  double regionZMax = 0.0;
  Vec3 velocity = Vec3::Zero();  ///< initial velocity (m/s)
  std::uint64_t seed = 1;
  /// Random orientations, uniform on SO(3).
  bool randomOrientation = true;
};

/// One particle placed by hand (towers, impacts, restarts).
struct ParticleDef {
  std::string shape;
  std::string material;
  Vec3 position = Vec3::Zero();             ///< centre of mass (m)
  Quat orientation = Quat::Identity();      ///< principal frame -> world
  Vec3 velocity = Vec3::Zero();             ///< m/s
  Vec3 angularVelocity = Vec3::Zero();      ///< world frame (rad/s)
  bool fixed = false;  ///< held in place: a support or an obstacle of particle shape
};

/// Version of the packing file ([packing] format): raised when its meaning changes.
inline constexpr int kPackingFormat = 1;

/// A contact saved with a packing: its history (so that a later run starts with the same
/// tangential and rolling springs) and, for the record, its force.
/// A scene written by a run at its end ([packing] in the file): where it came from and
/// when, and the contacts between its [[particle]] entries.
struct PackingDef {
  bool present = false;
  int format = 1;
  std::string source;   ///< the scene file the run read
  double time = 0.0;    ///< s, of the run that wrote it
  std::int64_t steps = 0;
  std::string status;   ///< "settled", "end_time", or the reason the run stopped
  /// Each with its particles, normal, point, overlap, force and springs: the fields the
  /// contact schema marks for the packing file (cdem/contact/contact.h).
  std::vector<ContactRecord> contacts;
  /// Per contact: the mesh wall's feature it touches, or -1. A mesh wall's contact has b =
  /// kWallBase + its wall number until the world numbers the features (kMeshFeatureBase).
  std::vector<std::int32_t> contactFeatures;
};

struct SceneDef {
  std::string sourceFile;  ///< for messages
  std::vector<std::string> warnings;  ///< from reading the scene (e.g. a non-convex mesh)
  Vec3 gravity = Vec3(0, 0, -9.81);  ///< m/s^2
  /// s: gravity grows smoothly from zero to `gravity` over this time (gravityAt), so that a
  /// stack or a block built at rest is loaded quasi-statically instead of dropped into its
  /// contacts; 0: full gravity from the start.
  double gravityRamp = 0.0;
  /// Gravity at time t (s): (1 - cos(pi t / ramp)) / 2 of its full value during the ramp.
  Vec3 gravityAt(double t) const {
    if (!(gravityRamp > 0) || t >= gravityRamp) return gravity;
    return 0.5 * (1.0 - std::cos(3.14159265358979323846 * t / gravityRamp)) * gravity;
  }

  std::vector<MaterialDef> materials;
  std::vector<InteractionDef> interactions;
  std::vector<ShapeDef> shapes;
  VesselDef vessel;
  std::vector<PlaneDef> planes;
  std::vector<WallDef> meshWalls;      ///< after the vessel's and the planes, in wall numbers
  std::vector<InsertionDef> insertions;
  std::vector<ParticleDef> particles;  ///< placed before the insertions
  PackingDef packing;                  ///< when the scene is a saved packing

  /// Time step (s); 0 = automatic: timeStepFraction * shortest collision time (Model::tcMin).
  double timeStep = 0.0;
  /// Of the shortest collision time, for the automatic step. 0.05 gives every contact at least
  /// 20 steps: for a cube, about the step of 0.025 of its nominal t_c.
  double timeStepFraction = 0.05;

  /// End conditions: the run stops at endTime, or earlier once settled (if enabled).
  double endTime = 1.0;  ///< s
  /// Settled when the total kinetic energy is below settleEnergyRatio * sum(m g d)
  /// and no particle moves faster than settleSpeedRatio * sqrt(g d); 0 disables.
  double settleEnergyRatio = 0.0;
  double settleSpeedRatio = 0.0;
  double settleMinTime = 0.0;  ///< s, do not test before this time

  /// Skin added to the tight bounding boxes in the broad phase, in units of the
  /// smallest equivalent diameter.
  double skinFraction = 0.1;
  /// Cundall's local damping alpha in [0, 1) for quasi-static settling; 0 (off) by default,
  /// since it damps free flight too (a falling body accelerates at (1 - alpha) g).
  double localDamping = 0.0;
  /// Where contact forces act: the face-centroid point by default.
  ContactPointOptions contactPoint;
  /// Stop when an overlap exceeds this fraction of the smaller particle's size.
  double maxOverlapFraction = 0.05;

  double outputInterval = 0.05;  ///< s between frames; 0: first and last only
  std::string outputDirectory = "out";
  /// How frames draw the particles: Compact writes them as points with an orientation and
  /// each shape's surface once, for glyphing in ParaView (1/108 of the bytes for spheres); Full
  /// writes every particle's surface in every frame, for tools that cannot glyph.
  SurfaceOutput outputSurfaces = SurfaceOutput::Compact;
  /// Threads of the step; 0: all cores. One by default: the step does not yet gain from a
  /// second thread (docs/performance.md), and a run beside other jobs loses much by it.
  int threads = 1;
};

}  // namespace cdem
