// The collision layer: the narrow phase per shape pair and pair state, the contact point per
// touching feature pair, and the broad phase per particle.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cdem/collision/broad_phase.h"
#include "cdem/collision/contact_point.h"
#include "cdem/collision/narrow_phase.h"
#include "cdem/random.h"
#include "fixtures.h"

namespace cdem::bench {
namespace {

using collision::Pose;

// ---------------------------------------------------------------------------------------------
// Placing two bodies at a chosen overlap.

// A reach so large that collide always answers, so that its overlap can be bisected.
constexpr double kProbeReach = 1e3;

// Overlap (m; negative: a gap) of A at `a` with B at `b`, by the narrow phase itself.
double overlapOf(const collision::NarrowPhase& np, const Pose& a, const Pose& b, double size) {
  ContactGeometry g;
  NarrowPhaseStats stats;
  const double reach = kProbeReach * size;
  if (!np.collide(0, a, 1, b, Vec3::Zero(), reach, g, stats)) return -reach;
  return g.overlap;
}

// Moves B to b.position = base + t u with the overlap equal to `target` (m). Along a ray from a
// position where the bodies overlap, the overlap is first above the target and then below it
// (it is concave in t while they overlap, and minus a distance that grows with t after), so
// bisection on the sign finds the crossing. False if the bracket does not hold.
bool placeAtOverlap(const collision::NarrowPhase& np, const Pose& a, Pose& b, const Vec3& base,
                    const Vec3& u, double target, double size) {
  double lo = 0;
  double hi = a.shape->boundingRadius + b.shape->boundingRadius + 0.2 * size;
  auto at = [&](double t) {
    b.position = base + t * u;
    return overlapOf(np, a, b, size);
  };
  if (!(at(lo) > target) || !(at(hi) < target)) return false;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (at(mid) > target ? lo : hi) = mid;
  }
  b.position = base + hi * u;
  return true;
}

// The pair's size scale: the mean equivalent diameter.
double meanSize(const geometry::Shape& a, const geometry::Shape& b) {
  return 0.5 * (a.equivalentDiameter + b.equivalentDiameter);
}

// ---------------------------------------------------------------------------------------------
// Narrow phase per shape pair.

// The pair states, with the overlap and the reach (the gap within which collide reports a
// pair to the force stage) as fractions of the pair's mean equivalent diameter.
struct PairState {
  const char* name;
  double overlap;
  double reach;
  bool expectHit;
};
constexpr PairState kPairStates[] = {
    // A gap inside the reach: collide runs GJK to its end and reports the (negative) overlap,
    // as for pairs about to touch.
    {"separated", -0.05, 0.10, true},
    // The same gap beyond the reach: with a warm guess the separating-axis test alone rejects
    // the pair, the common case between steps; cold, GJK proves it.
    {"beyond-reach", -0.05, 0.01, false},
    // Touching within the roundings (cores apart): GJK, then the face-centroid contact point.
    {"overlapping", 0.01, 0.01, true},
    // Deeper than the two roundings together (2%): the cores overlap, so EPA and its checks run.
    {"deep", 0.03, 0.01, true},
};

// Random poses per pair and state, cycled through so that the branch predictor and caches
// see varied inputs as in a packing. A power of two.
constexpr std::size_t kConfigs = 64;

struct PairFixture {
  std::vector<geometry::Shape> shapes;  // A, B
  std::unique_ptr<collision::NarrowPhase> np;
  std::vector<Pose> a, b;
  std::vector<Vec3> warmGuess;  // the normal of a previous call, per configuration
  double size = 0;
  double reach = 0;
  int discarded = 0;  // random poses that did not give the state
  std::string error;  // set when the intended state could not be made
};

std::unique_ptr<PairFixture> makePairFixture(const std::string& kindA, const std::string& kindB,
                                             const PairState& ps) {
  auto f = std::make_unique<PairFixture>();
  try {
    f->shapes = {makeTestShape(kindA, 0), makeTestShape(kindB, 1)};
  } catch (const Error& e) {
    f->error = e.what();
    return f;
  }
  // The length scale the world uses: the smallest equivalent diameter.
  const double scale = std::min(f->shapes[0].equivalentDiameter, f->shapes[1].equivalentDiameter);
  f->np = std::make_unique<collision::NarrowPhase>(f->shapes, scale);
  f->size = meanSize(f->shapes[0], f->shapes[1]);
  f->reach = ps.reach * f->size;
  const double target = ps.overlap * f->size;
  Random rng(2024);
  // A pose that does not give the state is drawn again, so that every timed call is in the
  // state the benchmark is named for, cold and warm; the count is reported as
  // discarded_poses. They occur: when Bullet's GJK fails its support check (with a cold
  // or a warm guess) the pair goes to EPA, which reports a pair inside the reach as no
  // contact if the bodies are apart; and EPA's depth for curved cores jumps with the pose by
  // a few percent of the overlap.
  while (f->a.size() < kConfigs) {
    if (f->discarded > static_cast<int>(kConfigs)) {
      f->error = std::string("more than ") + std::to_string(kConfigs) +
                 " random poses did not give the state '" + ps.name + "'";
      return f;
    }
    Pose a{&f->shapes[0], Vec3::Zero(), rng.rotation()};
    Pose b{&f->shapes[1], Vec3::Zero(), rng.rotation()};
    const Vec3 u = rng.rotation() * Vec3::UnitX();
    if (!placeAtOverlap(*f->np, a, b, Vec3::Zero(), u, target, f->size)) {
      ++f->discarded;
      continue;
    }
    // Cold, then warm twice (each with the normal of the call before, as the timed loop
    // does): all must give the state. Within 10% of the target, deep pairs stay deeper than
    // the two roundings (2%) and touching ones shallower.
    bool holds = true;
    Vec3 guess = Vec3::Zero();
    for (int call = 0; call < 3 && holds; ++call) {
      ContactGeometry g;
      NarrowPhaseStats stats;
      const bool hit = f->np->collide(0, a, 1, b, guess, f->reach, g, stats);
      holds = hit == ps.expectHit &&
              (!hit || std::abs(g.overlap - target) <= 0.1 * std::abs(target));
      if (g.normal.squaredNorm() > 0.5) guess = g.normal;
    }
    if (!holds) {
      ++f->discarded;
      continue;
    }
    f->a.push_back(a);
    f->b.push_back(b);
    f->warmGuess.push_back(guess);
  }
  return f;
}

Cache<PairFixture>& pairFixtures() {
  static Cache<PairFixture> cache;
  return cache;
}

// What a call knows of the pair's last step: nothing, its normal, or its normal and the
// features kept for the coherence check.
enum class History { Cold, Warm, Coherent };

void collidePair(benchmark::State& state, const std::string& kindA, const std::string& kindB,
                 const PairState& ps, History history) {
  PairFixture& f = pairFixtures().get(kindA + "-" + kindB + "/" + ps.name,
                                      [&] { return makePairFixture(kindA, kindB, ps); });
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  // The guesses change as the loop runs (as last step's normal does); start from the fixture's.
  std::vector<Vec3> guess = f.warmGuess;
  std::vector<KeptAxis> kept(guess.size());
  std::vector<SupportHint> support(guess.size());
  const Vec3 zero = Vec3::Zero();
  const KeptAxis none;
  const SupportHint scratch;
  const bool warm = history != History::Cold, coherent = history == History::Coherent;
  NarrowPhaseStats stats;
  ContactGeometry g;
  std::int64_t hits = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    const bool hit = f.np->collide(0, f.a[k], 1, f.b[k],
                                   collision::PairHistory{warm ? guess[k] : zero, coherent ? kept[k] : none,
                                                          coherent ? support[k] : scratch, false},
                                   f.reach, g, stats);
    benchmark::DoNotOptimize(hit);
    benchmark::DoNotOptimize(g);
    hits += hit;
    // As the world keeps it: the last normal, when one was found, and the kept axis.
    if (warm && g.normal.squaredNorm() > 0.5) guess[k] = g.normal;
    kept[k] = g.kept;
    support[k] = g.support;
    k = (k + 1) & (kConfigs - 1);
  }
  state.SetItemsProcessed(state.iterations());
  using benchmark::Counter;
  state.counters["hit"] = Counter(static_cast<double>(hits), Counter::kAvgIterations);
  state.counters["kept"] = Counter(static_cast<double>(stats.keptAxisAnswers), Counter::kAvgIterations);
  state.counters["gjk"] = Counter(static_cast<double>(stats.gjkCalls), Counter::kAvgIterations);
  state.counters["axis_rejects"] =
      Counter(static_cast<double>(stats.axisRejections), Counter::kAvgIterations);
  state.counters["epa"] = Counter(static_cast<double>(stats.epaFallbacks), Counter::kAvgIterations);
  state.counters["discarded_poses"] = static_cast<double>(f.discarded);
}

void registerNarrowPhase() {
  const std::pair<const char*, const char*> pairs[] = {
      {"sphere", "sphere"},     {"cube", "cube"},       {"tet", "tet"},
      {"cube", "tet"},          {"sand", "sand"},       {"ellipsoid", "ellipsoid"},
      {"cylinder", "cylinder"}, {"cube", "sphere"},
  };
  for (const auto& [ka, kb] : pairs) {
    const std::string a = ka, b = kb;
    const bool spheres = a == "sphere" && b == "sphere";
    const bool anySphere = a == "sphere" || b == "sphere";
    for (const PairState& ps : kPairStates) {
      // A sphere's core is a point, so no overlap a pair with a sphere can reach in a
      // simulation makes the cores overlap: no "deep" state.
      if (anySphere && std::string(ps.name) == "deep") continue;
      const std::string name = "Collide/" + a + "-" + b + "/" + ps.name;
      const PairState* p = &ps;
      if (spheres) {
        // Analytic: the guess is not used.
        benchmark::RegisterBenchmark(name.c_str(), [a, b, p](benchmark::State& s) {
          collidePair(s, a, b, *p, History::Cold);
        });
        continue;
      }
      const std::pair<History, const char*> histories[] = {
          {History::Cold, "/cold"}, {History::Warm, "/warm"}, {History::Coherent, "/coherent"}};
      for (const auto& [history, suffix] : histories) {
        const History h = history;
        benchmark::RegisterBenchmark((name + suffix).c_str(),
                                     [a, b, p, h](benchmark::State& s) { collidePair(s, a, b, *p, h); });
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Contact point per feature pair.

struct FeatureCase {
  std::vector<geometry::Shape> shapes;
  Pose a{}, b{};
  // The narrow phase's answer before the contact point is placed: what faceCentroidPoint gets.
  ContactGeometry witness;
  std::string error;
};

struct FeatureSpec {
  const char* name;
  const char* kind;
  Quat qb;               // B's orientation; A is unrotated
  Vec3 offset;           // B's lateral offset, in units of A's extent along x
  FeatureKind featureA;  // the features the pose must give
  FeatureKind featureB;
};

const FeatureSpec& featureSpec(const std::string& name) {
  static const FeatureSpec specs[] = {
      // Aligned cubes, B on A's top face, offset so that the faces overlap in part.
      {"face-face", "cube", Quat::Identity(), Vec3(0.7, 0.2, 0), FeatureKind::Face,
       FeatureKind::Face},
      // B turned 45 degrees about x: its lowest edge lies across A's top face, sticking out.
      {"edge-face", "cube", Quat(Eigen::AngleAxisd(kPi / 4, Vec3::UnitX())), Vec3(0.3, 0, 0),
       FeatureKind::Face, FeatureKind::Segment},
      // Coaxial cylinders, B's bottom cap on A's top cap, offset: two discs in part.
      {"cap-cap", "cylinder", Quat::Identity(), Vec3(0.3, 0.1, 0), FeatureKind::Face,
       FeatureKind::Face},
  };
  for (const FeatureSpec& s : specs)
    if (name == s.name) return s;
  return specs[0];
}

ContactPointOptions withMethod(ContactPointMethod m, CentroidWeight w = CentroidWeight::Depth) {
  ContactPointOptions o;
  o.method = m;
  o.weight = w;
  return o;
}

std::unique_ptr<FeatureCase> makeFeatureCase(const FeatureSpec& spec) {
  auto c = std::make_unique<FeatureCase>();
  try {
    c->shapes = {makeTestShape(spec.kind), makeTestShape(spec.kind)};
  } catch (const Error& e) {
    c->error = e.what();
    return c;
  }
  c->a = Pose{&c->shapes[0], Vec3::Zero(), Quat::Identity()};
  c->b = Pose{&c->shapes[1], Vec3::Zero(), spec.qb};
  const double scale = c->shapes[0].equivalentDiameter;
  const double size = meanSize(c->shapes[0], c->shapes[1]);
  const double extent = 2 * c->shapes[0].support(Vec3::UnitX()).x();
  // Bisection with the witness method: the pose does not depend on where the point goes.
  const collision::NarrowPhase epa(c->shapes, scale, withMethod(ContactPointMethod::Epa));
  if (!placeAtOverlap(epa, c->a, c->b, extent * spec.offset, Vec3::UnitZ(), 0.01 * size, size)) {
    c->error = "could not bracket the target overlap";
    return c;
  }
  NarrowPhaseStats stats;
  if (!epa.collide(0, c->a, 1, c->b, Vec3::Zero(), 0.0, c->witness, stats) ||
      !(c->witness.overlap > 0)) {
    c->error = "the pose does not overlap";
    return c;
  }
  // The features the benchmark is named for, as the narrow phase's own contact point sees them.
  const collision::NarrowPhase fc(c->shapes, scale);
  ContactGeometry g;
  fc.collide(0, c->a, 1, c->b, Vec3::Zero(), 0.0, g, stats);
  if (g.featureA != spec.featureA || g.featureB != spec.featureB || g.centroidFallback)
    c->error = std::string("the pose does not give ") + spec.name + " (" +
               contactTypeName(contactType(g)) + (g.centroidFallback ? ", fallback)" : ")");
  return c;
}

Cache<FeatureCase>& featureCases() {
  static Cache<FeatureCase> cache;
  return cache;
}

FeatureCase* featureCase(benchmark::State& state, const std::string& name) {
  FeatureCase& c = featureCases().get(name, [&] { return makeFeatureCase(featureSpec(name)); });
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return nullptr;
  }
  return &c;
}

// faceCentroidPoint alone, on the narrow phase's witness answer.
void centroidPoint(benchmark::State& state, const std::string& name, CentroidWeight weight) {
  const FeatureCase* c = featureCase(state, name);
  if (!c) return;
  const ContactPointOptions options = withMethod(ContactPointMethod::FaceCentroid, weight);
  std::int64_t fallbacks = 0;
  for (auto _ : state) {
    ContactGeometry g = c->witness;  // it replaces the point and records the features
    const bool ok = collision::faceCentroidPoint(c->a, c->b, options, g);
    benchmark::DoNotOptimize(g);
    fallbacks += !ok;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["fallback"] =
      benchmark::Counter(static_cast<double>(fallbacks), benchmark::Counter::kAvgIterations);
}

// crownedPoint alone, on the narrow phase's witness answer.
void crownedPointOnly(benchmark::State& state, const std::string& name) {
  const FeatureCase* c = featureCase(state, name);
  if (!c) return;
  const ContactPointOptions options = withMethod(ContactPointMethod::Crowned);
  std::int64_t fallbacks = 0;
  for (auto _ : state) {
    ContactGeometry g = c->witness;  // it replaces the point and depth, records the features
    const bool ok = collision::crownedPoint(c->a, c->b, options, g);
    benchmark::DoNotOptimize(g);
    fallbacks += !ok;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["fallback"] =
      benchmark::Counter(static_cast<double>(fallbacks), benchmark::Counter::kAvgIterations);
}

// The whole narrow phase of a lasting contact (last step's normal as the guess), with each
// contact-point method: the difference to the witness method is the contact point's cost.
void collideWithMethod(benchmark::State& state, const std::string& name, ContactPointMethod m) {
  const FeatureCase* c = featureCase(state, name);
  if (!c) return;
  const collision::NarrowPhase np(c->shapes, c->shapes[0].equivalentDiameter, withMethod(m));
  NarrowPhaseStats stats;
  ContactGeometry g;
  for (auto _ : state) {
    const bool hit = np.collide(0, c->a, 1, c->b, c->witness.normal, 0.0, g, stats);
    benchmark::DoNotOptimize(hit);
    benchmark::DoNotOptimize(g);
  }
  state.SetItemsProcessed(state.iterations());
}

void registerContactPoint() {
  for (const std::string name : {"face-face", "edge-face", "cap-cap"}) {
    auto add = [&name](const std::string& what, auto run) {
      benchmark::RegisterBenchmark(("ContactPoint/" + name + "/" + what).c_str(),
                                   [name, run](benchmark::State& s) { run(s, name); });
    };
    add("faceCentroidPoint", [](benchmark::State& s, const std::string& n) {
      centroidPoint(s, n, CentroidWeight::Depth);
    });
    add("faceCentroidPoint-area", [](benchmark::State& s, const std::string& n) {
      centroidPoint(s, n, CentroidWeight::Area);
    });
    add("crownedPoint", [](benchmark::State& s, const std::string& n) { crownedPointOnly(s, n); });
    add("collide+face-centroid", [](benchmark::State& s, const std::string& n) {
      collideWithMethod(s, n, ContactPointMethod::FaceCentroid);
    });
    add("collide+crowned", [](benchmark::State& s, const std::string& n) {
      collideWithMethod(s, n, ContactPointMethod::Crowned);
    });
    add("collide+epa-witness", [](benchmark::State& s, const std::string& n) {
      collideWithMethod(s, n, ContactPointMethod::Epa);
    });
    // Bullet clips polytope pairs only; a cylinder would keep the witness.
    if (name != "cap-cap")
      add("collide+bullet-manifold", [](benchmark::State& s, const std::string& n) {
        collideWithMethod(s, n, ContactPointMethod::BulletManifold);
      });
  }
}

// ---------------------------------------------------------------------------------------------
// Broad phase per particle.

// Spheres of diameter kSize on a jittered cubic lattice, nearly touching, as in a packing.
// Each step moves every particle by `step` in a random direction with a weak pull back to its
// site (a bounded random walk: displacements settle at about 4 steps rms per axis), then
// updates its box and asks for the pairs, as the world's broad-phase stage does.
struct BroadFixture {
  std::unique_ptr<collision::BroadPhase> broad;
  std::vector<Vec3> home, x;
  std::vector<Vec3> directions;  // a table: drawing random numbers would cost as much as an update
  std::vector<collision::ParticlePair> pairs;
  double step = 0;
  double skin = 0;
  std::size_t tick = 0;

  void advance() {
    const double r = 0.5 * kSize;
    const std::size_t mask = directions.size() - 1;
    for (std::size_t i = 0; i < x.size(); ++i) {
      x[i] += step * directions[(5 * i + 977 * tick) & mask] - 0.01 * (x[i] - home[i]);
      const Vec3 half = Vec3::Constant(r);
      broad->update(static_cast<ParticleId>(i), collision::Aabb{x[i] - half, x[i] + half}, skin);
    }
    broad->pairs(pairs);
    ++tick;
  }
};

std::unique_ptr<BroadFixture> makeBroadFixture(std::size_t n, double stepFraction) {
  auto f = std::make_unique<BroadFixture>();
  const double d = kSize;
  f->broad = std::make_unique<collision::BroadPhase>(d);
  f->step = stepFraction * d;
  f->skin = 0.1 * d;  // the world's default skin fraction
  f->directions = randomUnitVectors(4096, 5);
  const auto side = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(n))));
  Random rng(9);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 site(static_cast<double>(i % side), static_cast<double>(i / side % side),
                    static_cast<double>(i / (side * side)));
    const Vec3 jitter(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    f->home.push_back(1.02 * d * site + 0.02 * d * jitter);
  }
  f->x = f->home;
  // Until the walk's spread and the tree have settled.
  for (int k = 0; k < 300; ++k) f->advance();
  return f;
}

void broadPhaseUpdate(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const double stepFraction = 1e-3 * static_cast<double>(state.range(1));
  static Cache<BroadFixture> cache;
  BroadFixture& f = cache.get(std::to_string(n) + "/" + std::to_string(state.range(1)),
                              [&] { return makeBroadFixture(n, stepFraction); });
  const std::int64_t updates0 = f.broad->proxyUpdates();
  double pairs = 0;
  for (auto _ : state) {
    f.advance();
    benchmark::DoNotOptimize(f.pairs.data());
    pairs += static_cast<double>(f.pairs.size());
  }
  const auto items = state.iterations() * static_cast<std::int64_t>(n);
  state.SetItemsProcessed(items);
  if (items > 0) {
    state.counters["pairs_per_particle"] = pairs / static_cast<double>(items);
    state.counters["fat_pairs_per_particle"] =
        static_cast<double>(f.broad->cachedPairs()) / static_cast<double>(n);
    state.counters["tree_updates_per_particle"] =
        static_cast<double>(f.broad->proxyUpdates() - updates0) / static_cast<double>(items);
  }
}

void registerBroadPhase() {
  // step_permille: the step per update in thousandths of the diameter. 1: a slowly creeping
  // bed, whose boxes stay inside their fat boxes; 20: a fast flow, which updates the tree.
  benchmark::RegisterBenchmark("BroadPhase/update+pairs", broadPhaseUpdate)
      ->ArgNames({"n", "step_permille"})
      ->ArgsProduct({{1000, 10000}, {1, 20}});
}

}  // namespace

void registerCollisionBenchmarks() {
  registerNarrowPhase();
  registerContactPoint();
  registerBroadPhase();
}

}  // namespace cdem::bench
