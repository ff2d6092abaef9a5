// Support queries per shape kind: the inner loop of GJK, EPA and every separating-axis test.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "cdem/geometry/generators.h"
#include "cdem/random.h"
#include "fixtures.h"

namespace cdem::bench {

std::vector<Vec3> randomUnitVectors(std::size_t n, std::uint64_t seed) {
  Random rng(seed);
  std::vector<Vec3> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(rng.rotation() * Vec3::UnitX());
  return out;
}

geometry::Shape makeTestShape(const std::string& kind, int variant) {
  const double d = kSize;
  if (kind == "sphere") return geometry::makeSphere(kind, 0.5 * d);
  // Edge of the cube of volume pi d^3 / 6.
  if (kind == "cube") return geometry::makeCuboid(kind, Vec3::Constant(d * std::cbrt(kPi / 6)));
  // A regular tetrahedron has volume a^3 / (6 sqrt 2).
  if (kind == "tet")
    return geometry::makeRegularTetrahedron(kind, d * std::cbrt(kPi * std::sqrt(2.0)));
  if (kind == "sand") {
    // The scene type "sand" with its defaults (24 points drawn, of which most are hull
    // vertices), one grain per variant.
    geometry::PopulationParams p;
    p.count = variant + 1;
    p.sizeMean = d;
    p.seed = 11;
    return geometry::makePolyhedron(kind, geometry::randomConvexPopulation(p).back());
  }
  if (kind == "hull200") {
    // Points on a sphere are all hull vertices: a polytope with exactly 200 of them, where a
    // vertex scan costs the most.
    Random rng(200 + static_cast<std::uint64_t>(variant));
    std::vector<Vec3> points;
    for (int i = 0; i < 200; ++i) points.push_back(0.5 * d * (rng.rotation() * Vec3::UnitX()));
    return geometry::makePolyhedron(kind, points);
  }
  if (kind == "ellipsoid") return geometry::makeEllipsoid(kind, d * Vec3(0.6, 0.5, 0.4));
  if (kind == "cylinder") return geometry::makeCylinder(kind, 0.9 * d, 0.8 * d);
  throw Error("unknown test shape '" + kind + "'");
}

namespace {

// Directions per iteration: enough that the loop's own overhead is small against queries of a
// few nanoseconds, few enough to stay in L1.
constexpr std::size_t kDirections = 256;

template <bool Core>
void supportQueries(benchmark::State& state, const std::string& kind) {
  geometry::Shape shape;
  try {
    shape = makeTestShape(kind);
  } catch (const Error& e) {
    state.SkipWithError(e.what());
    return;
  }
  const std::vector<Vec3> directions = randomUnitVectors(kDirections, 1);
  for (auto _ : state) {
    for (const Vec3& d : directions) {
      Vec3 s = Core ? shape.coreSupport(d) : shape.support(d);
      benchmark::DoNotOptimize(s);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kDirections));
  if (shape.kind == geometry::ShapeKind::Polyhedron)
    // The core's: the hull shrunk by the rounding, where every vertex of more than three faces
    // splits, so a triangulated hull's core has about twice as many vertices as faces.
    state.counters["core_vertices"] = static_cast<double>(shape.core.vertices().size());
}

}  // namespace

void registerGeometryBenchmarks() {
  for (const char* kind : {"sphere", "cube", "tet", "sand", "hull200", "ellipsoid", "cylinder"}) {
    const std::string k = kind;
    benchmark::RegisterBenchmark(("Support/" + k).c_str(),
                                 [k](benchmark::State& s) { supportQueries<false>(s, k); });
    benchmark::RegisterBenchmark(("CoreSupport/" + k).c_str(),
                                 [k](benchmark::State& s) { supportQueries<true>(s, k); });
  }
}

}  // namespace cdem::bench
