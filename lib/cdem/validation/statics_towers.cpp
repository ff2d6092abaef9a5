// The statics suite's towers: blocks each resting on the one below, loaded off their
// centres in several directions, with a static margin computed from the geometry.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "cdem/geometry/generators.h"
#include "cdem/random.h"
#include "cdem/validation/statics_scenes.h"

namespace cdem::validation {

namespace {

using detail::kEdge;
using Vec2 = Eigen::Vector2d;
using Polygon = std::vector<Vec2>;  // convex, counter-clockwise

constexpr double kSpiralOffset = 0.2;  // of the size: the spirals' offset per level
constexpr double kRandomOffset = 0.3;  // of the size: the random towers' largest offset
constexpr double kRandomMargin = 0.05;  // of the size: the random towers' least margin
constexpr double kTurnDeg = 45.0;       // the turned towers' largest turn about the vertical
constexpr int kDiscSides = 256;         // a disc's polygon for the margins (radius error 8e-5)
constexpr double kFriction = 0.5;

geometry::Shape blockShape(const std::string& name) {
  if (name == "cuboid") return geometry::makeCuboid(name, Vec3(2 * kEdge, kEdge, kEdge));
  if (name == "cylinder") return geometry::makeCylinder(name, kEdge, 0.5 * kEdge);
  return geometry::makeCuboid(name, Vec3::Constant(kEdge));
}

// A block's flat face, where it touches the blocks above and below (its face less the
// rounding), at its centre c turned by yaw.
Polygon flatFace(const std::string& shape, const Vec2& c, double yaw) {
  const geometry::Shape s = blockShape(shape);
  Polygon p;
  const Eigen::Rotation2Dd turn(yaw);
  if (shape == "cylinder") {
    const double r = 0.5 * kEdge - s.rounding;
    for (int k = 0; k < kDiscSides; ++k) {
      const double a = 2 * kPi * k / kDiscSides;
      p.push_back(c + r * Vec2(std::cos(a), std::sin(a)));
    }
    return p;
  }
  const double hx = 0.5 * (shape == "cuboid" ? 2 * kEdge : kEdge) - s.rounding, hy = 0.5 * kEdge - s.rounding;
  for (const Vec2& corner : {Vec2(-hx, -hy), Vec2(hx, -hy), Vec2(hx, hy), Vec2(-hx, hy)})
    p.push_back(c + turn * corner);
  return p;
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// The part of convex `subject` inside convex `clip` (Sutherland-Hodgman).
Polygon clipped(Polygon subject, const Polygon& clip) {
  for (std::size_t i = 0; i < clip.size() && !subject.empty(); ++i) {
    const Vec2& a = clip[i];
    const Vec2 e = clip[(i + 1) % clip.size()] - a;
    Polygon out;
    for (std::size_t k = 0; k < subject.size(); ++k) {
      const Vec2& p = subject[k];
      const Vec2& q = subject[(k + 1) % subject.size()];
      const double fp = cross(e, p - a), fq = cross(e, q - a);
      if (fp >= 0) out.push_back(p);
      if ((fp >= 0) != (fq >= 0)) out.push_back(p + fp / (fp - fq) * (q - p));
    }
    subject = out;
  }
  return subject;
}

// Distance from x to the edge of the convex polygon, positive inside (m).
double inside(const Polygon& p, const Vec2& x) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2 e = p[(i + 1) % p.size()] - p[i];
    d = std::min(d, cross(e, x - p[i]) / e.norm());
  }
  return p.empty() ? -std::numeric_limits<double>::infinity() : d;
}

// Each block's centre in the plane, from its offsets.
std::vector<Vec2> centres(const TowerSpec& t) {
  std::vector<Vec2> c;
  Vec2 at = Vec2::Zero();
  for (const TowerBlock& b : t.blocks) {
    at += b.offset.head<2>();
    c.push_back(at);
  }
  return c;
}

TowerSpec tower(const std::string& shape, double friction, std::vector<TowerBlock> blocks) {
  TowerSpec t;
  t.shape = shape;
  t.friction = friction;
  t.blocks = std::move(blocks);
  return t;
}

// A spiral: each block `offset` (of the size) from the one below, in a direction that turns
// by `turn` (rad) from level to level.
TowerSpec spiral(const std::string& shape, int n, double offset, double turn, double friction) {
  std::vector<TowerBlock> blocks(static_cast<std::size_t>(n));
  for (int k = 1; k < n; ++k)
    blocks[static_cast<std::size_t>(k)].offset = offset * kEdge * Vec3(std::cos(turn * k), std::sin(turn * k), 0);
  return tower(shape, friction, blocks);
}

// Random offsets below kRandomOffset (uniform over the disc), turned by up to kTurnDeg if
// `turned`, drawn again until every block's margin is at least kRandomMargin.
TowerSpec randomTower(std::uint64_t seed, bool turned, double friction) {
  Random rng(seed);
  for (;;) {
    std::vector<TowerBlock> blocks(6);
    for (std::size_t k = 1; k < blocks.size(); ++k) {
      const double r = kRandomOffset * kEdge * std::sqrt(rng.uniform()), a = 2 * kPi * rng.uniform();
      blocks[k].offset = Vec3(r * std::cos(a), r * std::sin(a), 0);
      if (turned) blocks[k].yaw = kTurnDeg * kPi / 180 * rng.uniform(-1.0, 1.0);
    }
    TowerSpec t = tower("cube", friction, blocks);
    if (towerMargin(t) >= kRandomMargin * kEdge) return t;
  }
}

// A harmonic stack of n cubes at `fraction` of its critical overhang: each block overhangs
// the one below by `fraction` of the flat face's half width over the number of blocks above
// that one, so that every block's load lies at `fraction` of the way to its edge.
TowerSpec harmonicStack(int n, double fraction) {
  const double half = 0.5 * kEdge - blockShape("cube").rounding;
  std::vector<TowerBlock> blocks(static_cast<std::size_t>(n));
  for (int k = 1; k < n; ++k)
    blocks[static_cast<std::size_t>(k)].offset = Vec3(fraction * half / (n - k), 0, 0);
  return tower("cube", kFriction, blocks);
}

// Bricks stacked crosswise (each turned a right angle from the one below), offset as a spiral.
TowerSpec crossedBricks(int n) {
  TowerSpec t = spiral("cuboid", n, kSpiralOffset, 1.0, kFriction);
  for (std::size_t k = 0; k < t.blocks.size(); ++k) t.blocks[k].yaw = k % 2 ? 0.5 * kPi : 0.0;
  return t;
}

StaticsCase towerCase(const std::string& name, TowerSpec t, Outcome e, double threshold = 0.0) {
  StaticsCase c;
  c.name = name;
  c.family = "tower";
  c.parameter = static_cast<double>(t.blocks.size());
  c.outcome = e;
  c.value = towerMargin(t) / kEdge;
  c.threshold = threshold;
  c.quantity = "margin, of the size";
  c.tower = std::move(t);
  return c;
}

}  // namespace

double towerMargin(const TowerSpec& t) {
  const std::vector<Vec2> c = centres(t);
  const std::size_t n = c.size();
  double least = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < n; ++k) {
    // The blocks from k up rest on the floor (k = 0) or on block k - 1.
    Vec2 load = Vec2::Zero();
    for (std::size_t j = k; j < n; ++j) load += c[j];
    load /= static_cast<double>(n - k);
    Polygon support = flatFace(t.shape, c[k], t.blocks[k].yaw);
    if (k > 0) support = clipped(support, flatFace(t.shape, c[k - 1], t.blocks[k - 1].yaw));
    least = std::min(least, inside(support, load));
  }
  return least;
}

std::vector<StaticsCase> towerCases() {
  using E = Outcome;
  std::vector<StaticsCase> cases;
  for (int n : {2, 4, 6, 10})
    cases.push_back(towerCase(fmt::format("tower_spiral{}", n), spiral("cube", n, kSpiralOffset, 1.0, kFriction), E::Rest));
  for (int n : {2, 6})
    cases.push_back(towerCase(fmt::format("tower_spiral{}_frictionless", n), spiral("cube", n, kSpiralOffset, 1.0, 0.0),
                              E::Rest));
  for (std::uint64_t seed : {1, 2, 3}) {
    cases.push_back(towerCase(fmt::format("tower_random{}", seed), randomTower(seed, false, kFriction), E::Rest));
    cases.push_back(towerCase(fmt::format("tower_turned{}", seed), randomTower(seed, true, kFriction), E::Rest));
  }
  cases.push_back(towerCase("tower_random1_frictionless", randomTower(1, false, 0.0), E::Rest));
  cases.push_back(towerCase("tower_turned1_frictionless", randomTower(1, true, 0.0), E::Rest));
  cases.push_back(towerCase("tower_bricks5", crossedBricks(5), E::Rest));
  cases.push_back(towerCase("tower_discs6", spiral("cylinder", 6, 0.15, 1.0, kFriction), E::Rest));
  for (int n : {3, 4, 6, 8})
    for (double f : {0.9, 0.95, 0.97, 1.03}) {
      StaticsCase c = towerCase(fmt::format("stack{}_{}", n, f), harmonicStack(n, f), f < 1 ? E::Rest : E::Tip, 0.0);
      c.value = f;
      c.threshold = 1.0;
      c.quantity = "of the critical overhang";
      cases.push_back(std::move(c));
    }
  return cases;
}

SceneDef detail::towerScene(const TowerSpec& t, double collisionTime) {
  SceneDef s = detail::baseScene(collisionTime, t.friction, 0.3);
  s.timeStep = 0;  // the automatic step, as a user runs it
  s.gravityRamp = detail::kRamp;
  s.endTime = t.duration;
  detail::addFloor(s);
  ShapeDef d;
  d.name = t.shape;
  if (t.shape == "cylinder") {
    d.type = ShapeType::Cylinder;
    d.diameter = kEdge;
    d.length = 0.5 * kEdge;
  } else {
    d.type = ShapeType::Cuboid;
    d.edges = t.shape == "cuboid" ? Vec3(2 * kEdge, kEdge, kEdge) : Vec3::Constant(kEdge);
  }
  s.shapes.push_back(d);
  const geometry::Shape shape = blockShape(t.shape);
  const double height = t.shape == "cylinder" ? 0.5 * kEdge : kEdge;
  const std::vector<Vec2> c = centres(t);
  for (std::size_t k = 0; k < c.size(); ++k) {
    const Quat q = Quat(Eigen::AngleAxisd(t.blocks[k].yaw, Vec3::UnitZ())) * detail::uprightShape(shape);
    s.particles.push_back(
        detail::particle(t.shape, Vec3(c[k].x(), c[k].y(), (static_cast<double>(k) + 0.5) * height), q));
  }
  return s;
}

}  // namespace cdem::validation
