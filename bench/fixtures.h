#pragma once
// Pieces shared by the kernel benchmarks: the test shapes, seeded random inputs, a cache for
// set-up work, and the registration function of each benchmark file.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cdem/common.h"
#include "cdem/geometry/shape.h"

namespace cdem::bench {

/// Equivalent diameter of the test bodies (m), the grain size of the test scenes. The collision
/// layer works in units of a length scale, so the value matters only for the force law's
/// inputs (masses, stiffnesses), which it keeps realistic.
inline constexpr double kSize = 0.004;

/// The shape kinds by name: "sphere", "cube", "tet" (regular), "sand" (a random grain as the
/// scene type sand makes them), "hull200" (the hull of 200 random points on a sphere),
/// "ellipsoid" and "cylinder" (analytic cores). All have an equivalent diameter near kSize and
/// the default rounding. `variant` picks another member of a random family, so that a sand
/// pair is two different grains. Throws cdem::Error for an unknown kind.
geometry::Shape makeTestShape(const std::string& kind, int variant = 0);

/// `n` unit vectors, uniformly distributed, from a fixed seed.
std::vector<Vec3> randomUnitVectors(std::size_t n, std::uint64_t seed);

/// Set-up results kept across the runs of one benchmark: Google Benchmark calls a benchmark
/// function several times (to find the iteration count, and per repetition), and set-up such
/// as bisecting poses or settling a scene should happen once, and only for the benchmarks the
/// filter selects. Single-threaded use only (no benchmark here runs with ->Threads).
template <class T>
class Cache {
 public:
  template <class Make>
  T& get(const std::string& key, Make make) {
    auto it = items_.find(key);
    if (it == items_.end()) it = items_.emplace(key, make()).first;
    return *it->second;
  }

 private:
  std::map<std::string, std::unique_ptr<T>> items_;
};

void registerGeometryBenchmarks();
void registerCollisionBenchmarks();
void registerDynamicsBenchmarks();

}  // namespace cdem::bench
