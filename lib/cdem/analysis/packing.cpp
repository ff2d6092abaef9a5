#include "cdem/analysis/packing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "cdem/collision/pose.h"
#include "cdem/random.h"

namespace cdem::analysis {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Which particles may hold a point: a uniform grid of cells, each listing the particles
// whose bounding box meets it.
class PointLocator {
 public:
  explicit PointLocator(const World& world) : world_(world) {
    const Particles& p = world.particles();
    for (std::size_t i = 0; i < p.size(); ++i) cell_ = std::max(cell_, 2 * p.boundingRadius[i]);
    if (!(cell_ > 0)) cell_ = 1;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 lo = p.position[i] - Vec3::Constant(p.boundingRadius[i]);
      const Vec3 hi = p.position[i] + Vec3::Constant(p.boundingRadius[i]);
      for (auto x = index(lo.x()); x <= index(hi.x()); ++x)
        for (auto y = index(lo.y()); y <= index(hi.y()); ++y)
          for (auto z = index(lo.z()); z <= index(hi.z()); ++z)
            cells_[key(x, y, z)].push_back(static_cast<ParticleId>(i));
    }
  }

  bool solid(const Vec3& point) const {
    const auto it = cells_.find(key(index(point.x()), index(point.y()), index(point.z())));
    if (it == cells_.end()) return false;
    const Particles& p = world_.particles();
    for (ParticleId i : it->second) {
      const Vec3 local = p.orientation[i].conjugate() * (point - p.position[i]);
      if (world_.shapes()[static_cast<std::size_t>(p.shape[i])].contains(local)) return true;
    }
    return false;
  }

 private:
  std::int64_t index(double x) const { return static_cast<std::int64_t>(std::floor(x / cell_)); }
  static std::int64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
    // 21 bits a coordinate: cells of a vessel of up to a million particle sizes a side.
    const auto m = [](std::int64_t v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFF; };
    return static_cast<std::int64_t>(m(x) << 42 | m(y) << 21 | m(z));
  }
  const World& world_;
  double cell_ = 0;
  std::unordered_map<std::int64_t, std::vector<ParticleId>> cells_;
};

// Solid fraction of the cylindrical shell rho in [r0, r1], z in [z0, z1], from n uniform
// random points.
double sampleFraction(const PointLocator& locator, Random& rng, double r0, double r1, double z0,
                      double z1, int n) {
  if (!(r1 > r0) || !(z1 > z0) || n <= 0) return 0.0;
  int inside = 0;
  for (int k = 0; k < n; ++k) {
    const double rho = std::sqrt(rng.uniform(r0 * r0, r1 * r1));
    const double phi = rng.uniform(0, 2 * kPi);
    const Vec3 x(rho * std::cos(phi), rho * std::sin(phi), rng.uniform(z0, z1));
    inside += locator.solid(x) ? 1 : 0;
  }
  return static_cast<double>(inside) / n;
}

double p2(double cosine) { return 1.5 * cosine * cosine - 0.5; }
}  // namespace

PackingAnalysis analyzePacking(const World& world, const PackingOptions& o) {
  const SceneDef& scene = world.scene();
  if (!scene.vessel.present)
    throw Error("packing analysis: the scene has no [vessel]; the analysis measures a packing "
                "in a cylindrical vessel");
  const Particles& p = world.particles();
  const double R = scene.vessel.radius;
  PackingAnalysis a;
  a.particles = static_cast<int>(p.size());
  if (p.size() == 0) return a;

  // Sizes, the bed's top, and orientational order.
  for (std::size_t i = 0; i < p.size(); ++i) {
    const geometry::Shape& s = world.shapes()[static_cast<std::size_t>(p.shape[i])];
    a.meanDiameter += s.equivalentDiameter;
    a.bedTop = std::max(a.bedTop, collision::supportWorld({&s, p.position[i], p.orientation[i]},
                                                          Vec3::UnitZ()).z());
    const Mat3 axes = p.orientation[i].toRotationMatrix();  // columns: principal axes
    const Vec3& x = p.position[i];
    const double rho = std::hypot(x.x(), x.y());
    const Vec3 wall = rho > 0 ? Vec3(x.x() / rho, x.y() / rho, 0) : Vec3(Vec3::UnitX());
    for (int k = 0; k < 3; ++k) {
      a.p2Vertical[static_cast<std::size_t>(k)] += p2(axes(2, k));
      a.p2Wall[static_cast<std::size_t>(k)] += p2(wall.dot(axes.col(k)));
    }
    ParticleOrder order;
    for (int k = 0; k < 3; ++k) {
      order.vertical[static_cast<std::size_t>(k)] = p2(axes(2, k));
      order.wall[static_cast<std::size_t>(k)] = p2(wall.dot(axes.col(k)));
    }
    order.cubatic = (axes.array().pow(4).sum() - 1.8) / 1.2;
    order.wallDistance = R - rho;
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
  // Order against distance from the wall, by particle centres in the core's height.
  const double orderBin = o.orderBinWidth * a.meanDiameter;
  const auto nOrderBins = static_cast<std::size_t>(std::ceil(R / orderBin));
  a.orderRadial.assign(nOrderBins, OrderBin{});
  for (std::size_t b = 0; b < nOrderBins; ++b)
    a.orderRadial[b].x = (static_cast<double>(b) + 0.5) * o.orderBinWidth;
  const double zLo = o.bottomExclusion * a.meanDiameter, zHi = a.bedTop - o.topExclusion * a.meanDiameter;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.position[i].z() < zLo || p.position[i].z() > zHi) continue;
    const auto b = std::min(nOrderBins - 1,
                            static_cast<std::size_t>(std::max(0.0, a.order[i].wallDistance) / orderBin));
    OrderBin& ob = a.orderRadial[b];
    for (std::size_t k = 0; k < 3; ++k) {
      ob.vertical[k] += a.order[i].vertical[k];
      ob.wall[k] += a.order[i].wall[k];
    }
    ++ob.particles;
  }
  for (OrderBin& ob : a.orderRadial)
    for (std::size_t k = 0; k < 3 && ob.particles > 0; ++k) {
      ob.vertical[k] /= ob.particles;
      ob.wall[k] /= ob.particles;
    }

  // Solid fractions by sampling, each point tested exactly.
  const double d = a.meanDiameter;
  const PointLocator locator(world);
  Random rng(o.seed);
  a.overallSolidFraction = sampleFraction(locator, rng, 0, R, 0, a.bedTop, o.samples);
  const double coreR = R - o.wallExclusion * d;
  const double coreLo = o.bottomExclusion * d, coreHi = a.bedTop - o.topExclusion * d;
  if (coreR > 0 && coreHi > coreLo) {
    a.coreSolidFraction = sampleFraction(locator, rng, 0, coreR, coreLo, coreHi, o.samples);
    a.coreStandardError =
        std::sqrt(a.coreSolidFraction * (1 - a.coreSolidFraction) / std::max(o.samples, 1));
  } else {  // a bed too shallow or narrow for a core
    a.coreSolidFraction = a.coreStandardError = std::numeric_limits<double>::quiet_NaN();
  }
  const double bin = o.binWidth * d;
  const int perBin = std::max(1000, o.samples / 10);
  for (double w = 0; w < R; w += bin) {
    a.radial.x.push_back((w + 0.5 * std::min(bin, R - w)) / d);
    a.radial.solidFraction.push_back(
        sampleFraction(locator, rng, std::max(R - w - bin, 0.0), R - w, coreLo, coreHi, perBin));
  }
  for (double z = 0; z < a.bedTop; z += bin) {
    a.axial.x.push_back((z + 0.5 * std::min(bin, a.bedTop - z)) / d);
    a.axial.solidFraction.push_back(
        sampleFraction(locator, rng, 0, R, z, std::min(z + bin, a.bedTop), perBin));
  }

  // Coordination, walls apart, and what touches.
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
  return a;
}

}  // namespace cdem::analysis
