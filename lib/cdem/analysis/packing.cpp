#include "cdem/analysis/packing.h"

#include <fmt/format.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "cdem/analysis/point_locator.h"
#include "cdem/analysis/shape_table.h"
#include "cdem/analysis/vessel_region.h"
#include "cdem/collision/pose.h"
#include "cdem/random.h"

namespace cdem::analysis {

namespace {
// Solid fraction of the cylindrical shell rho in [r0, r1], z in [z0, z1], from n uniform
// random points, drawn in order and then tested on `threads` threads (0: all cores).
double sampleFraction(const PointLocator& locator, Random& rng, double r0, double r1, double z0,
                      double z1, int n, int threads) {
  if (!(r1 > r0) || !(z1 > z0) || n <= 0) return 0.0;
  std::vector<Vec3> points(static_cast<std::size_t>(n));
  for (Vec3& x : points) {
    const double rho = std::sqrt(rng.uniform(r0 * r0, r1 * r1));
    const double phi = rng.uniform(0, 2 * kPi);
    x = Vec3(rho * std::cos(phi), rho * std::sin(phi), rng.uniform(z0, z1));
  }
  const int nt = threads > 0 ? threads : omp_get_num_procs();
  std::int64_t inside = 0;
#pragma omp parallel for schedule(static) num_threads(nt) reduction(+ : inside) if (nt > 1 && n >= 4096)
  for (int k = 0; k < n; ++k) inside += locator.solid(points[static_cast<std::size_t>(k)]) ? 1 : 0;
  return static_cast<double>(inside) / n;
}

double p2(double cosine) { return 1.5 * cosine * cosine - 0.5; }

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Mean and standard error of the mean (s / sqrt(n), NaN below two values) from sums.
struct Mean {
  double sum = 0, squares = 0;
  int n = 0;
  void add(double x) {
    sum += x;
    squares += x * x;
    ++n;
  }
  double mean() const { return n > 0 ? sum / n : 0.0; }
  double error() const {
    if (n < 2) return kNaN;
    const double m = mean();
    return std::sqrt(std::max(0.0, (squares - n * m * m) / (n - 1)) / n);
  }
};

// Why there is no core, in words, or "" when it has room.
std::string noCoreReason(const PackingAnalysis& a, const PackingOptions& o, double vesselRadius) {
  const double d = a.meanDiameter;
  std::string why;
  if (!a.coreHeight())
    why = fmt::format("the bed is too shallow for a core: its top is at {:.3g} m ({:.2f} d), and the core "
                      "leaves out {:g} d at the bottom and {:g} d below the top ({:g} d in all)",
                      a.bedTop, a.bedTop / d, o.bottomExclusion, o.topExclusion,
                      o.bottomExclusion + o.topExclusion);
  if (!(a.coreRadius > 0))
    why += fmt::format("{}the vessel is too narrow for a core: its radius is {:.3g} m ({:.2f} d), and the "
                       "core leaves out {:g} d at the wall",
                       why.empty() ? "" : "; ", vesselRadius, vesselRadius / d, o.wallExclusion);
  return why;
}
}  // namespace

namespace {

// Sizes, the bed's top, and each particle's orientational order, with their means. Outside
// a cylinder the bed's top is that of the particles inside the walls.
void measureOrder(const World& world, const VesselRegion& region, PackingAnalysis& a) {
  const Particles& p = world.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const geometry::Shape& s = world.shapes()[static_cast<std::size_t>(p.shape[i])];
    a.meanDiameter += s.equivalentDiameter;
    const VesselRegion::Wall wall = region.nearestWall(p.position[i]);
    if (region.cylindrical() || wall.distance >= 0)
      a.bedTop = std::max(a.bedTop, collision::supportWorld({&s, p.position[i], p.orientation[i]},
                                                            Vec3::UnitZ()).z());
    const Mat3 axes = p.orientation[i].toRotationMatrix();  // columns: principal axes
    ParticleOrder order;
    for (int k = 0; k < 3; ++k) {
      order.vertical[static_cast<std::size_t>(k)] = p2(axes(2, k));
      order.wall[static_cast<std::size_t>(k)] = p2(wall.normal.dot(axes.col(k)));
      a.p2Vertical[static_cast<std::size_t>(k)] += order.vertical[static_cast<std::size_t>(k)];
      a.p2Wall[static_cast<std::size_t>(k)] += order.wall[static_cast<std::size_t>(k)];
    }
    order.cubatic = (axes.array().pow(4).sum() - 1.8) / 1.2;
    order.wallDistance = wall.distance;
    a.cubatic += order.cubatic;
    a.order.push_back(order);
  }
  const double n = static_cast<double>(p.size());
  a.meanDiameter /= n;
  for (int k = 0; k < 3; ++k) {
    a.p2Vertical[static_cast<std::size_t>(k)] /= n;
    a.p2Wall[static_cast<std::size_t>(k)] /= n;
  }
  a.cubatic /= n;
}

// The core, and the height the radial profiles span.
void placeCore(const PackingOptions& o, double R, PackingAnalysis& a) {
  const double d = a.meanDiameter;
  a.wallReach = R;
  a.coreRadius = R - o.wallExclusion * d;
  a.coreBottom = o.bottomExclusion * d;
  a.coreTop = a.bedTop - o.topExclusion * d;
  a.coreVolume = kPi * a.coreRadius * a.coreRadius * (a.coreTop - a.coreBottom);
  a.coreReason = noCoreReason(a, o, R);
  a.coreMeasured = a.coreReason.empty();
}

// Order against distance from the wall, by particle centres in the core's height.
void orderAgainstWall(const Particles& p, const PackingOptions& o, PackingAnalysis& a) {
  const double d = a.meanDiameter;
  if (!a.coreHeight()) return;
  const double orderBin = o.orderBinWidth * d;
  const auto nOrderBins = static_cast<std::size_t>(std::max(1.0, std::ceil(a.wallReach / orderBin)));
  std::vector<std::array<Mean, 6>> sums(nOrderBins);  // vertical 1..3, wall 1..3
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.position[i].z() < a.coreBottom || p.position[i].z() > a.coreTop) continue;
    if (!a.cylindrical && a.order[i].wallDistance < 0) continue;  // outside the walls
    const auto b = std::min(nOrderBins - 1,
                            static_cast<std::size_t>(std::max(0.0, a.order[i].wallDistance) / orderBin));
    for (std::size_t k = 0; k < 3; ++k) {
      sums[b][k].add(a.order[i].vertical[k]);
      sums[b][k + 3].add(a.order[i].wall[k]);
    }
  }
  a.orderRadial.assign(nOrderBins, OrderBin{});
  for (std::size_t b = 0; b < nOrderBins; ++b) {
    OrderBin& ob = a.orderRadial[b];
    ob.x = (static_cast<double>(b) + 0.5) * o.orderBinWidth;
    ob.particles = sums[b][0].n;
    ob.sparse = ob.particles < o.minOrderBinParticles;
    for (std::size_t k = 0; k < 3; ++k) {
      ob.vertical[k] = sums[b][k].mean();
      ob.wall[k] = sums[b][k + 3].mean();
      ob.verticalError[k] = sums[b][k].error();
      ob.wallError[k] = sums[b][k + 3].error();
    }
  }
}

// Solid fractions by sampling, each point tested exactly: the whole bed, the core, and the
// radial and axial profiles, in that order (one random sequence).
void measureSolidFractions(const World& world, const PackingOptions& o, double R, PackingAnalysis& a) {
  const Particles& p = world.particles();
  const double d = a.meanDiameter;
  const PointLocator locator(world);
  Random rng(o.seed);
  a.overallSolidFraction = sampleFraction(locator, rng, 0, R, 0, a.bedTop, o.samples, o.threads);
  if (a.coreMeasured) {
    a.coreSolidFraction = sampleFraction(locator, rng, 0, a.coreRadius, a.coreBottom, a.coreTop, o.samples, o.threads);
    a.coreStandardError =
        std::sqrt(a.coreSolidFraction * (1 - a.coreSolidFraction) / std::max(o.samples, 1));
  } else {
    a.coreSolidFraction = a.coreStandardError = kNaN;
  }
  const double bin = o.binWidth * d;
  const int perBin = std::max(1000, o.samples / 10);
  auto addBin = [&](Profile& profile, double x, double r0, double r1, double z0, double z1) {
    const double phi = sampleFraction(locator, rng, r0, r1, z0, z1, perBin, o.threads);
    // A bounding sphere meets the ring r0..r1, z0..z1 when its centre is within its radius
    // of the ring's cross-section in the (rho, z) half-plane.
    int reaching = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double rho = planarLength(p.position[i].x(), p.position[i].y()), z = p.position[i].z();
      const double dr = std::max({r0 - rho, 0.0, rho - r1}), dz = std::max({z0 - z, 0.0, z - z1});
      reaching += dr * dr + dz * dz <= p.boundingRadius[i] * p.boundingRadius[i] ? 1 : 0;
    }
    profile.x.push_back(x / d);
    profile.solidFraction.push_back(phi);
    profile.standardError.push_back(std::sqrt(phi * (1 - phi) / perBin));
    profile.particles.push_back(reaching);
    profile.sparse.push_back(reaching < o.minBinParticles ? 1 : 0);
  };
  // Bins counted, not stepped to the end: a sum of steps that falls short by rounding would
  // add a sliver of a bin.
  auto bins = [&](double length) { return static_cast<int>(std::ceil(length / bin - 1e-6)); };
  for (int k = 0; k < bins(R) && a.coreHeight(); ++k) {
    const double w = k * bin;
    addBin(a.radial, w + 0.5 * std::min(bin, R - w), std::max(R - w - bin, 0.0), R - w, a.coreBottom, a.coreTop);
  }
  for (int k = 0; k < bins(a.bedTop); ++k) {
    const double z = k * bin;
    addBin(a.axial, z + 0.5 * std::min(bin, a.bedTop - z), 0, R, z, std::min(z + bin, a.bedTop));
  }
}

// Coordination, walls apart, and what touches.
void countContacts(const World& world, PackingAnalysis& a) {
  const Particles& p = world.particles();
  const double n = static_cast<double>(p.size());
  a.coordination = world.coordinationNumbers();
  a.wallContacts.assign(p.size(), 0);
  int wallContacts = 0;
  for (const ContactRecord& c : world.contacts()) {
    if (isWall(c.b)) {
      ++wallContacts;
      ++a.wallContacts[static_cast<std::size_t>(c.a)];
      continue;
    }
    switch (contactType(c.geometry)) {
      case ContactType::FaceFace: ++a.contactTypes.faceFace; break;
      case ContactType::EdgeFace: ++a.contactTypes.edgeFace; break;
      case ContactType::EdgeEdge: ++a.contactTypes.edgeEdge; break;
      case ContactType::Point: ++a.contactTypes.point; break;
    }
  }
  for (int k : a.coordination) {
    a.meanCoordination += k;
    if (static_cast<std::size_t>(k) >= a.coordinationHistogram.size())
      a.coordinationHistogram.resize(static_cast<std::size_t>(k) + 1, 0);
    ++a.coordinationHistogram[static_cast<std::size_t>(k)];
  }
  a.meanCoordination /= n;
  a.wallContactsPerParticle = wallContacts / n;
}

// The same measures per [[shape]] table.
void measureByShape(const World& world, PackingAnalysis& a) {
  const SceneDef& scene = world.scene();
  const Particles& p = world.particles();
  const std::vector<std::size_t> defOf = shapeDefinitions(scene, world.shapes().size());
  struct Sums {
    std::array<Mean, 6> p2;  // vertical 1..3, wall 1..3
    Mean cubatic, coordination;
    int wallContacts = 0;
  };
  std::vector<Sums> sums(scene.shapes.size());
  // Each table's order parameter, of the kind its first built shape suits, over frames whose
  // columns are the principal axes by ascending moment.
  std::vector<OrderKind> kinds(scene.shapes.size(), OrderKind::None);
  std::vector<std::uint8_t> kindSet(scene.shapes.size(), 0);
  std::vector<std::vector<Mat3>> frames(scene.shapes.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const geometry::Shape& shape = world.shapes()[static_cast<std::size_t>(p.shape[i])];
    const std::size_t def = defOf[static_cast<std::size_t>(p.shape[i])];
    if (!kindSet[def]) {
      kinds[def] = orderKindOf(shape);
      kindSet[def] = 1;
    }
    frames[def].push_back(sortedFrame(shape, p.orientation[i]));
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    Sums& t = sums[defOf[static_cast<std::size_t>(p.shape[i])]];
    for (std::size_t k = 0; k < 3; ++k) {
      t.p2[k].add(a.order[i].vertical[k]);
      t.p2[k + 3].add(a.order[i].wall[k]);
    }
    t.cubatic.add(a.order[i].cubatic);
    t.coordination.add(a.coordination[i]);
    t.wallContacts += a.wallContacts[i];
  }
  for (std::size_t k = 0; k < sums.size(); ++k) {
    const Sums& t = sums[k];
    if (t.cubatic.n == 0) continue;
    ShapeMeasures m;
    m.shape = scene.shapes[k].name;
    m.particles = t.cubatic.n;
    for (std::size_t j = 0; j < 3; ++j) {
      m.p2Vertical[j] = t.p2[j].mean();
      m.p2VerticalError[j] = t.p2[j].error();
      m.p2Wall[j] = t.p2[j + 3].mean();
      m.p2WallError[j] = t.p2[j + 3].error();
    }
    m.cubatic = t.cubatic.mean();
    m.cubaticError = t.cubatic.error();
    m.meanCoordination = t.coordination.mean();
    m.coordinationError = t.coordination.error();
    m.wallContactsPerParticle = static_cast<double>(t.wallContacts) / m.particles;
    m.orderKind = kinds[k];
    std::tie(m.order, m.orderError) = shapeOrder(kinds[k], frames[k]);
    a.byShape.push_back(m);
  }
}

}  // namespace

PackingAnalysis analyzePacking(const World& world, const PackingOptions& o) {
  const VesselRegion region(world);
  PackingAnalysis a;
  a.particles = static_cast<int>(world.particles().size());
  a.cylindrical = region.cylindrical();
  a.wallTriangles = region.triangles();
  a.particlesOutside = static_cast<int>(region.particlesOutside());
  if (world.particles().size() == 0) {
    a.coreReason = "there are no particles";
    return a;
  }
  measureOrder(world, region, a);
  if (region.cylindrical()) {
    const double R = region.radius();
    placeCore(o, R, a);
    measureSolidFractions(world, o, R, a);
  } else {
    measureSolidFractionsInWalls(world, region, o, a);
  }
  orderAgainstWall(world.particles(), o, a);
  countContacts(world, a);
  measureByShape(world, a);
  a.state = measureBedState(world);
  a.fabric = measureContactFabric(world);
  profileContacts(world, region, o, a);
  return a;
}

}  // namespace cdem::analysis
