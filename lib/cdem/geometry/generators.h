#pragma once
// Shape generators: vertex sets of parametric families and of random populations of convex
// grains. Pure geometry; hand a vertex set to makePolyhedron to obtain a simulated Shape.
#include <cstdint>
#include <vector>

#include "cdem/common.h"

namespace cdem::geometry {

/// Vertices (m) of a tetrahedron of the family of Zhao, Zhou, Liu and Lai (Particuology, 2015):
/// an equilateral base triangle with edge `baseEdge` (m) in the plane z = 0 with its centroid
/// at the origin, and an apex at height h = heightRatio * sqrt(2/3) * baseEdge, i.e. the height
/// of the regular tetrahedron with the same base times `heightRatio`. The apex's projection on
/// the base plane lies at distance eccentricity * baseEdge / sqrt(3) (the base circumradius)
/// from the base centroid, in the direction of base vertex 0, which is on the +x axis; so
/// eccentricity 1 puts the apex right above vertex 0 and larger values lean it further out.
/// Order: base vertices 0, 1, 2 counter-clockwise seen from +z, then the apex (index 3).
/// heightRatio = 1 and eccentricity = 0 give the regular tetrahedron. The volume is
/// (sqrt(3)/4) baseEdge^2 h / 3 whatever the eccentricity (base area times height over three).
/// Throws cdem::Error unless baseEdge and heightRatio are finite and > 0 and eccentricity is
/// finite and >= 0.
std::vector<Vec3> tetrahedronVertices(double baseEdge, double heightRatio, double eccentricity);

/// Smallest aspect ratio a random grain can get: drawn elongations and flatnesses are clamped
/// to [kMinAspectRatio, 1].
inline constexpr double kMinAspectRatio = 0.05;
/// The random points of a grain lie at distances uniform in [kShellInnerRadius, 1] from the
/// centre (before the axes are scaled), so that grains are irregular rather than inscribed in
/// an ellipsoid; points that fall inside the hull of the others are not hull vertices.
inline constexpr double kShellInnerRadius = 0.8;

/// Parameters of a population of random convex grains. Each "mean, spread" pair describes a
/// log-normal distribution with that mean and that relative spread (standard deviation over
/// mean, in [0, 1]); spread 0 gives every grain exactly the mean.
struct PopulationParams {
  int count = 50;               ///< number of grains (>= 1)
  double sizeMean = 0.005;      ///< mean equivalent-volume diameter (m, > 0)
  double sizeSpread = 0.1;      ///< relative spread of the size
  double elongationMean = 0.8;  ///< mean of I / L, in (0, 1]
  double elongationSpread = 0.1;
  double flatnessMean = 0.8;    ///< mean of S / I, in (0, 1]
  double flatnessSpread = 0.1;
  int vertices = 24;            ///< random points drawn per grain before the hull (>= 8)
  std::uint64_t seed = 1;
};

/// `params.count` random convex grains, each given as the vertices (m) of its convex hull (every
/// returned point is a vertex of the hull of its set), centroid at the origin.
///
/// Per grain, in order: a size d, an elongation e and a flatness f are drawn (log-normal, see
/// PopulationParams; e and f clamped to [kMinAspectRatio, 1]); `params.vertices` points are
/// drawn in a spherical shell (kShellInnerRadius) with uniformly distributed directions; each
/// axis is scaled so that the extents of the hull are proportional to (1, e, e f); the grain is
/// scaled uniformly so that its hull's volume is pi d^3 / 6.
///
/// Definitions, which the output meets to rounding (relative 1e-13): the size is the
/// equivalent-volume diameter of the hull; L, I and S are the hull's extents (the edges of its
/// axis-aligned bounding box) along x, y and z, L >= I >= S; elongation = I / L and flatness =
/// S / I. Principal axes are not used for the ratios because they cannot be prescribed by
/// scaling; for ratios clearly below 1 they lie close to x, y, z, but for nearly equal extents
/// the principal frame that makePolyhedron picks can be turned arbitrarily.
///
/// Grains are drawn one after another from one stream, so a population is a prefix of any larger
/// population with the same parameters. The output depends only on the parameters: the
/// generator (SplitMix64), the normal deviates, exp, log and cube roots are computed here with
/// IEEE-754 +, -, *, / and sqrt only, and so are the hull and the volume; the result is
/// therefore the same bit for bit on every platform with IEEE-754 binary64 arithmetic, provided
/// the compiler does not fuse a * b + c into one rounding by itself (GCC and Clang may do so by
/// default when the target has FMA instructions, e.g. AArch64, or x86-64 with -march=native;
/// -ffp-contract=off prevents it).
/// Throws cdem::Error for invalid parameters, naming the parameter and its valid range.
std::vector<std::vector<Vec3>> randomConvexPopulation(const PopulationParams& params);

/// Polyhedral versions of the curved shapes, for scenes that ask for them (and for charts
/// of accuracy against facet count). Vertices on the given surface, so the hull is
/// inscribed. Throw cdem::Error for fewer than 6 facets or non-positive sizes.
/// Ellipsoid with outer semi-axes a: `facets` meridians and facets/2 - 1 rings of latitude,
/// plus the two poles.
std::vector<Vec3> ellipsoidPolyhedronVertices(const Vec3& semiAxes, int facets);
/// Cylinder of the given diameter and length along z: a regular `facets`-gon prism.
std::vector<Vec3> cylinderPrismVertices(double diameter, double length, int facets);

}  // namespace cdem::geometry
