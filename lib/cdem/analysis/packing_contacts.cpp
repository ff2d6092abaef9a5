// The packing's measures that come from its contacts and its motion: whether it was at rest,
// the fabric of the contact normals, the normal forces, the load-bearing coordination, and
// the order parameter that suits each shape.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

#include <Eigen/Eigenvalues>

#include "cdem/analysis/packing.h"
#include "cdem/analysis/shape_table.h"
#include "cdem/analysis/vessel_region.h"

namespace cdem::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The [settle] table's defaults (io/scene_tables.cpp), for a scene without one.
constexpr double kDefaultEnergyRatio = 1e-5, kDefaultSpeedRatio = 0.01;

// Ascending eigenvalues of a symmetric 3x3 matrix.
Vec3 eigenvaluesOf(const Mat3& m) { return Eigen::SelfAdjointEigenSolver<Mat3>(m, Eigen::EigenvaluesOnly).eigenvalues(); }

double anisotropyOf(const Mat3& fabric) {
  const Mat3 a = 7.5 * (fabric - Mat3::Identity() / 3.0);
  return std::sqrt(1.5 * a.cwiseProduct(a).sum());
}

// The jackknife's standard error of a statistic of the mean of n terms, from the mean of all
// and the statistic of the mean without each term.
template <class Term, class Statistic>
double jackknifeError(std::size_t n, const Mat3& sum, Term&& term, Statistic&& statistic) {
  if (n < 2) return kNaN;
  std::vector<double> left(n);
  double mean = 0;
  for (std::size_t k = 0; k < n; ++k) {
    left[k] = statistic((sum - term(k)) / static_cast<double>(n - 1));
    mean += left[k] / static_cast<double>(n);
  }
  double squares = 0;
  for (double x : left) squares += (x - mean) * (x - mean);
  return std::sqrt(static_cast<double>(n - 1) / static_cast<double>(n) * squares);
}

}  // namespace

int loadBearingContacts(const SceneDef& scene) {
  double friction = 0;
  for (const InteractionDef& d : scene.interactions) friction = std::max(friction, d.friction);
  return friction > 0 ? 2 : 4;
}

const char* orderKindName(OrderKind k) {
  switch (k) {
    case OrderKind::Cubatic: return "cubatic";
    case OrderKind::NematicLong: return "nematic_long";
    case OrderKind::NematicShort: return "nematic_short";
    case OrderKind::None: break;
  }
  return "none";
}

OrderKind orderKindOf(const geometry::Shape& shape) {
  if (shape.kind == geometry::ShapeKind::Sphere) return OrderKind::None;
  const Vec3& m = shape.principalMoments;
  const double lo = m.minCoeff(), hi = m.maxCoeff();
  if (!(hi > 0)) return OrderKind::None;
  if (hi - lo < 0.05 * hi) {
    // Equal moments: a cube has axes to order, a sphere-like body (a regular tetrahedron,
    // an octahedron) has no axis its moments single out.
    const bool cube = shape.kind == geometry::ShapeKind::Polyhedron && shape.core.vertices().size() == 8 &&
                      shape.core.faces().size() == 6;
    return cube ? OrderKind::Cubatic : OrderKind::None;
  }
  const double mid = m.sum() - lo - hi;
  // A rod's axis has the smallest moment, well apart from the other two; a plate's normal
  // the largest.
  return mid - lo > hi - mid ? OrderKind::NematicLong : OrderKind::NematicShort;
}

std::pair<double, double> shapeOrder(OrderKind kind, const std::vector<Mat3>& frames) {
  const std::size_t n = frames.size();
  if (kind == OrderKind::None || n == 0) return {kNaN, kNaN};
  if (kind == OrderKind::Cubatic) {
    // (sum_jk (u_j . e_k)^4 - 9/5) / (3 - 9/5): 1 aligned with the vessel's frame, 0 random.
    std::vector<double> terms(n);
    for (std::size_t i = 0; i < n; ++i) terms[i] = (frames[i].array().pow(4).sum() - 1.8) / 1.2;
    const double mean = std::accumulate(terms.begin(), terms.end(), 0.0) / static_cast<double>(n);
    double squares = 0;
    for (double t : terms) squares += (t - mean) * (t - mean);
    const double error = n > 1 ? std::sqrt(squares / static_cast<double>(n - 1) / static_cast<double>(n)) : kNaN;
    return {mean, error};
  }
  // The axis each frame orders by: the column of the smallest or largest principal moment.
  // Frames are principal (polyhedra ascending; ellipsoids and cylinders their own axes): the
  // caller passes the columns in ascending moment order.
  const int column = kind == OrderKind::NematicLong ? 0 : 2;
  auto term = [&](std::size_t i) {
    const Vec3 u = frames[i].col(column);
    return Mat3(1.5 * u * u.transpose() - 0.5 * Mat3::Identity());
  };
  Mat3 sum = Mat3::Zero();
  for (std::size_t i = 0; i < n; ++i) sum += term(i);
  auto largest = [](const Mat3& q) { return eigenvaluesOf(q)(2); };
  return {largest(sum / static_cast<double>(n)), jackknifeError(n, sum, term, largest)};
}

BedState measureBedState(const World& world) {
  const SceneDef& scene = world.scene();
  BedState s;
  s.runStatus = scene.packing.present ? scene.packing.status : "";
  const World::Rest rest = world.rest();
  s.energyRatio = rest.energyRatio;
  s.speedRatio = rest.speedRatio;
  s.energyLimit = scene.settleEnergyRatio > 0 ? scene.settleEnergyRatio : kDefaultEnergyRatio;
  s.speedLimit = scene.settleSpeedRatio > 0 ? scene.settleSpeedRatio : kDefaultSpeedRatio;
  s.settled = s.energyRatio < s.energyLimit && s.speedRatio < s.speedLimit;
  const std::size_t n = world.particles().size();
  std::vector<std::uint8_t> touching(n, 0);
  for (const ContactRecord& c : world.contacts()) {
    touching[static_cast<std::size_t>(c.a)] = 1;
    if (!isWall(c.b)) touching[static_cast<std::size_t>(c.b)] = 1;
  }
  const auto free = static_cast<double>(std::count(touching.begin(), touching.end(), 0));
  s.touchingNothing = n > 0 ? free / static_cast<double>(n) : 0.0;
  std::string why;
  if (!s.settled)
    why = fmt::format("the bed was not at rest: kinetic energy {:.3g} of sum(m g d) (at rest below {:.3g}), "
                      "largest speed {:.3g} sqrt(g d) (below {:.3g})",
                      s.energyRatio, s.energyLimit, s.speedRatio, s.speedLimit);
  // A bed at rest has every grain on something; a few in flight mean it is still filling.
  if (s.touchingNothing > 0.01)
    why += fmt::format("{}{:.1f} % of the particles touch nothing (in flight)", why.empty() ? "" : "; ",
                       100.0 * s.touchingNothing);
  if (!why.empty())
    s.warning = why + ": its solid fraction, profiles and coordination describe a bed still moving";
  return s;
}

Fabric fabricOf(const std::vector<Vec3>& normals) {
  Fabric f;
  const std::size_t m = normals.size();
  if (m == 0) {
    f.tensor.setConstant(kNaN);
    f.error.setConstant(kNaN);
    f.eigenvalues.setConstant(kNaN);
    f.anisotropy = f.anisotropyError = kNaN;
    return f;
  }
  auto term = [&](std::size_t k) { return Mat3(normals[k] * normals[k].transpose()); };
  Mat3 sum = Mat3::Zero(), squares = Mat3::Zero();
  for (std::size_t k = 0; k < m; ++k) {
    const Mat3 t = term(k);
    sum += t;
    squares += t.cwiseProduct(t);
  }
  const double dm = static_cast<double>(m);
  f.tensor = sum / dm;
  f.eigenvalues = eigenvaluesOf(f.tensor);
  f.anisotropy = anisotropyOf(f.tensor);
  if (m > 1) {
    const Mat3 variance = ((squares - dm * f.tensor.cwiseProduct(f.tensor)) / (dm - 1)).cwiseMax(0.0);
    f.error = (variance / dm).cwiseSqrt();
  } else {
    f.error.setConstant(kNaN);
  }
  f.anisotropyError = jackknifeError(m, sum, term, anisotropyOf);
  return f;
}

Mat3 sortedFrame(const geometry::Shape& shape, const Quat& orientation) {
  std::array<int, 3> column = {0, 1, 2};
  std::sort(column.begin(), column.end(),
            [&](int x, int y) { return shape.principalMoments(x) < shape.principalMoments(y); });
  const Mat3 axes = orientation.toRotationMatrix();
  Mat3 sorted;
  for (int k = 0; k < 3; ++k) sorted.col(k) = axes.col(column[static_cast<std::size_t>(k)]);
  return sorted;
}

void profileContacts(const World& world, const VesselRegion& region, const PackingOptions& o, PackingAnalysis& a) {
  if (a.orderRadial.empty()) return;
  const Particles& p = world.particles();
  const double width = o.orderBinWidth * a.meanDiameter;
  const std::size_t bins = a.orderRadial.size();
  auto binOf = [&](const Vec3& x) {
    const double wall = std::max(0.0, region.nearestWall(x).distance);
    return std::min(bins - 1, static_cast<std::size_t>(wall / width));
  };
  // In the core's height and, outside a cylinder, inside the walls.
  auto inCore = [&](const Vec3& x) {
    return x.z() >= a.coreBottom && x.z() <= a.coreTop && (region.cylindrical() || region.inside(x));
  };
  std::vector<std::vector<Vec3>> normals(bins);
  for (const ContactRecord& c : world.contacts())
    if (c.touching && !isWall(c.b) && inCore(c.geometry.point)) normals[binOf(c.geometry.point)].push_back(c.geometry.normal);
  // The order of the first [[shape]] table's particles, by the kind its shape suits.
  const std::vector<std::size_t> defOf = shapeDefinitions(world.scene(), world.shapes().size());
  std::vector<std::vector<Mat3>> frames(bins);
  std::vector<std::vector<double>> load(bins);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!inCore(p.position[i])) continue;
    const std::size_t b = binOf(p.position[i]);
    if (a.fabric.loadContacts[i] >= 0) load[b].push_back(a.fabric.loadContacts[i]);
    const geometry::Shape& shape = world.shapes()[static_cast<std::size_t>(p.shape[i])];
    if (defOf[static_cast<std::size_t>(p.shape[i])] != 0) continue;
    if (frames[b].empty() && a.radialOrderKind == OrderKind::None) a.radialOrderKind = orderKindOf(shape);
    frames[b].push_back(sortedFrame(shape, p.orientation[i]));
  }
  for (std::size_t b = 0; b < bins; ++b) {
    OrderBin& ob = a.orderRadial[b];
    const Fabric fab = fabricOf(normals[b]);
    ob.contacts = static_cast<int>(normals[b].size());
    ob.anisotropy = fab.anisotropy;
    ob.anisotropyError = fab.anisotropyError;
    const std::size_t n = load[b].size();
    double mean = 0, squares = 0;
    for (double z : load[b]) mean += z / static_cast<double>(n);
    for (double z : load[b]) squares += (z - mean) * (z - mean);
    ob.mechanicalCoordination = n > 0 ? mean : kNaN;
    ob.mechanicalCoordinationError =
        n > 1 ? std::sqrt(squares / static_cast<double>(n - 1) / static_cast<double>(n)) : kNaN;
    std::tie(ob.order, ob.orderError) = shapeOrder(a.radialOrderKind, frames[b]);
  }
}

namespace {

// Normal forces, normalised by their mean: the mean, the spread and the distribution.
void measureNormalForces(const std::vector<double>& forces, ContactFabric& f) {
  const std::size_t m = forces.size();
  f.meanNormalForce = m > 0 ? std::accumulate(forces.begin(), forces.end(), 0.0) / static_cast<double>(m) : kNaN;
  if (m > 0 && f.meanNormalForce > 0) {
    constexpr double kBin = 0.1;
    double largest = 0, spread = 0;
    for (double x : forces) {
      largest = std::max(largest, x / f.meanNormalForce);
      spread += (x / f.meanNormalForce - 1) * (x / f.meanNormalForce - 1);
    }
    f.forceSpread = m > 1 ? std::sqrt(spread / static_cast<double>(m - 1)) : kNaN;
    const auto bins = static_cast<std::size_t>(std::floor(largest / kBin)) + 1;
    std::vector<int> counts(bins, 0);
    for (double x : forces) ++counts[std::min(bins - 1, static_cast<std::size_t>(x / f.meanNormalForce / kBin))];
    for (std::size_t b = 0; b < bins; ++b) {
      f.forceBins.push_back((static_cast<double>(b) + 0.5) * kBin);
      f.forceDensity.push_back(counts[b] / (static_cast<double>(m) * kBin));
    }
  }
}

// Rattlers, removed until every particle left has enough contacts (`least`); the
// coordination of those that bear the load.
void removeRattlers(const std::vector<std::pair<std::size_t, std::size_t>>& pairs, std::vector<int> contactsOf,
                    int least, ContactFabric& f) {
  const std::size_t n = contactsOf.size();
  std::vector<std::vector<std::size_t>> neighbours(n);
  for (const auto& [a, b] : pairs) {
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  }
  std::vector<std::uint8_t> rattler(n, 0);
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < n; ++i)
    if (contactsOf[i] < least) todo.push_back(i);
  while (!todo.empty()) {
    const std::size_t i = todo.back();
    todo.pop_back();
    if (rattler[i]) continue;
    rattler[i] = 1;
    for (std::size_t j : neighbours[i])
      if (!rattler[j] && --contactsOf[j] < least) todo.push_back(j);
  }
  double zSum = 0, zSquares = 0;
  int kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (rattler[i]) continue;
    ++kept;
    zSum += contactsOf[i];
    zSquares += static_cast<double>(contactsOf[i]) * contactsOf[i];
  }
  f.loadContacts.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    if (!rattler[i]) f.loadContacts[i] = contactsOf[i];
  f.rattlerFraction = n > 0 ? 1.0 - static_cast<double>(kept) / static_cast<double>(n) : kNaN;
  f.mechanicalCoordination = kept > 0 ? zSum / kept : kNaN;
  f.mechanicalCoordinationError =
      kept > 1 ? std::sqrt(std::max(0.0, (zSquares - kept * f.mechanicalCoordination * f.mechanicalCoordination) /
                                             (kept - 1)) / kept)
               : kNaN;
}

}  // namespace

ContactFabric measureContactFabric(const World& world) {
  ContactFabric f;
  const std::size_t n = world.particles().size();
  std::vector<Vec3> normals;
  std::vector<double> forces;
  std::vector<int> contactsOf(n, 0);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (const ContactRecord& c : world.contacts()) {
    if (!c.touching) continue;
    ++contactsOf[static_cast<std::size_t>(c.a)];
    if (isWall(c.b)) continue;
    ++contactsOf[static_cast<std::size_t>(c.b)];
    pairs.emplace_back(static_cast<std::size_t>(c.a), static_cast<std::size_t>(c.b));
    normals.push_back(c.geometry.normal);
    forces.push_back(std::abs(c.force.dot(c.geometry.normal)));
  }
  f.contacts = static_cast<int>(normals.size());
  const Fabric fab = fabricOf(normals);
  f.fabric = fab.tensor;
  f.fabricError = fab.error;
  f.eigenvalues = fab.eigenvalues;
  f.anisotropy = fab.anisotropy;
  f.anisotropyError = fab.anisotropyError;
  measureNormalForces(forces, f);
  removeRattlers(pairs, std::move(contactsOf), loadBearingContacts(world.scene()), f);
  return f;
}

}  // namespace cdem::analysis
