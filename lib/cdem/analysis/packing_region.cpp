// The solid fractions of a packing in a vessel of any walls: points drawn uniformly in the
// region's box, kept where they lie inside every wall, each tested exactly against the
// particles. The points are drawn in one sequence and counted as integers, so any number of
// threads gives the same answer.
#include <fmt/format.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "cdem/analysis/packing.h"
#include "cdem/analysis/point_locator.h"
#include "cdem/analysis/vessel_region.h"
#include "cdem/random.h"

namespace cdem::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kChunk = 1 << 15;  // points drawn, then tested together
// The core's points are drawn until there are `samples` of them, or this many times as many
// draws: a core this small a part of the box is measured from the points it got.
constexpr std::int64_t kCoreDrawsPerSample = 20;

struct Count {
  std::int64_t points = 0, solid = 0;
  double fraction() const { return points > 0 ? static_cast<double>(solid) / static_cast<double>(points) : kNaN; }
  double error() const {
    const double phi = fraction();
    return points > 0 ? std::sqrt(phi * (1 - phi) / static_cast<double>(points)) : kNaN;
  }
};

// One sample point, as the walls and the particles see it.
struct Sample {
  Vec3 x = Vec3::Zero();
  double wall = 0;  // distance from the nearest wall (m), negative outside
  bool core = false, solid = false;
};

collision::Aabb bedBox(const VesselRegion& region, double top) {
  collision::Aabb box = region.box();
  box.hi.z() = std::min(box.hi.z(), top);
  return box;
}

bool empty(const collision::Aabb& b) { return !((b.hi.array() > b.lo.array()).all()); }

double volumeOf(const collision::Aabb& b) { return empty(b) ? 0.0 : (b.hi - b.lo).prod(); }

// Draws a chunk of points in `box` and tests them on `threads` threads (0: all cores).
template <class Test>
void drawChunk(Random& rng, const collision::Aabb& box, std::vector<Sample>& chunk, int threads, Test&& test) {
  for (Sample& s : chunk)
    for (int k = 0; k < 3; ++k) s.x(k) = rng.uniform(box.lo(k), box.hi(k));
  const int nt = threads > 0 ? threads : omp_get_num_procs();
  const auto n = static_cast<std::int64_t>(chunk.size());
#pragma omp parallel for schedule(static) num_threads(nt) if (nt > 1)
  for (std::int64_t k = 0; k < n; ++k) test(chunk[static_cast<std::size_t>(k)]);
}

// The profile of `counts` (bins of `bin` m from `origin`), with the particles that reach
// each bin: those whose coordinate's range [c - r, c + r] meets it.
Profile profileOf(const std::vector<Count>& counts, double origin, double bin, double d,
                  const std::vector<std::pair<double, double>>& reach, const PackingOptions& o) {
  Profile p;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    const double lo = origin + static_cast<double>(k) * bin, hi = lo + bin;
    int reaching = 0;
    for (const auto& [c, r] : reach) reaching += c + r >= lo && c - r <= hi ? 1 : 0;
    p.x.push_back((lo + 0.5 * bin) / d);
    p.solidFraction.push_back(counts[k].fraction());
    p.standardError.push_back(counts[k].error());
    p.particles.push_back(reaching);
    p.sparse.push_back(reaching < o.minBinParticles || counts[k].points == 0 ? 1 : 0);
  }
  return p;
}

// The core: `samples` points clear of the walls by the exclusions and below its top.
void measureCore(const VesselRegion& region, const PointLocator& locator, Random& rng, const PackingOptions& o,
                 PackingAnalysis& a) {
  const double d = a.meanDiameter;
  const collision::Aabb box = bedBox(region, a.coreTop);
  a.coreSolidFraction = a.coreStandardError = kNaN;
  if (!a.coreHeight() || empty(box)) return;
  std::vector<Sample> chunk(kChunk);
  Count core;
  std::int64_t draws = 0;
  const std::int64_t most = kCoreDrawsPerSample * o.samples;
  while (core.points < o.samples && draws < most) {
    drawChunk(rng, box, chunk, o.threads, [&](Sample& s) {
      s.core = region.clearOfWalls(s.x, o.wallExclusion * d, o.bottomExclusion * d);
      s.solid = s.core && locator.solid(s.x);
    });
    for (const Sample& s : chunk) {
      if (core.points == o.samples || draws == most) break;
      ++draws;
      core.points += s.core ? 1 : 0;
      core.solid += s.core && s.solid ? 1 : 0;
    }
  }
  a.coreVolume = volumeOf(box) * static_cast<double>(core.points) / static_cast<double>(draws);
  if (core.points == 0) {
    a.coreReason = fmt::format("no point of the bed is {:g} d from every wall ({:g} d from a floor) and {:g} d "
                               "below its top",
                               o.wallExclusion, o.bottomExclusion, o.topExclusion);
    return;
  }
  a.coreMeasured = true;
  a.coreSolidFraction = core.fraction();
  a.coreStandardError = core.error();
}

}  // namespace

void measureSolidFractionsInWalls(const World& world, const VesselRegion& region, const PackingOptions& o,
                                  PackingAnalysis& a) {
  const Particles& p = world.particles();
  const double d = a.meanDiameter, bin = o.binWidth * d;
  const collision::Aabb box = bedBox(region, a.bedTop);
  a.coreRadius = kNaN;
  a.coreBottom = box.lo.z();
  a.coreTop = a.bedTop - o.topExclusion * d;
  a.overallSolidFraction = a.coreSolidFraction = a.coreStandardError = kNaN;
  if (empty(box)) {
    a.coreReason = "no particle is inside the walls";
    return;
  }
  if (!a.coreHeight())
    a.coreReason = fmt::format("the bed is too shallow for a core: its top is {:.2f} d above the walls' lowest "
                               "point, and the core leaves out {:g} d below the top",
                               (a.bedTop - a.coreBottom) / d, o.topExclusion);
  const PointLocator locator(world);
  Random rng(o.seed);
  measureCore(region, locator, rng, o, a);
  // The rest from one pool: about `perBin` points a bin of height.
  const int perBin = std::max(1000, o.samples / 10);
  const auto axialBins = static_cast<std::size_t>(std::max(1.0, std::ceil((a.bedTop - a.coreBottom) / bin - 1e-6)));
  const std::int64_t pool = std::max<std::int64_t>(o.samples, static_cast<std::int64_t>(perBin) *
                                                                  static_cast<std::int64_t>(axialBins));
  Count overall;
  std::vector<Count> wallBins, axial(axialBins);
  std::vector<Sample> chunk(kChunk);
  for (std::int64_t drawn = 0; drawn < pool; drawn += static_cast<std::int64_t>(kChunk)) {
    chunk.resize(static_cast<std::size_t>(std::min<std::int64_t>(pool - drawn, kChunk)));
    drawChunk(rng, box, chunk, o.threads, [&](Sample& s) {
      s.wall = region.nearestWall(s.x).distance;
      s.solid = s.wall >= 0 && locator.solid(s.x);
    });
    for (const Sample& s : chunk) {
      if (s.wall < 0) continue;
      const auto solid = static_cast<std::int64_t>(s.solid);
      ++overall.points;
      overall.solid += solid;
      Count& z = axial[std::min(axialBins - 1, static_cast<std::size_t>((s.x.z() - a.coreBottom) / bin))];
      ++z.points;
      z.solid += solid;
      a.wallReach = std::max(a.wallReach, s.wall);
      if (!a.coreHeight() || s.x.z() > a.coreTop) continue;
      const auto k = static_cast<std::size_t>(s.wall / bin);
      if (k >= wallBins.size()) wallBins.resize(k + 1);
      ++wallBins[k].points;
      wallBins[k].solid += solid;
    }
  }
  a.overallSolidFraction = overall.fraction();
  std::vector<std::pair<double, double>> heights, walls;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (a.order[i].wallDistance < 0) continue;
    heights.emplace_back(p.position[i].z(), p.boundingRadius[i]);
    if (p.position[i].z() - p.boundingRadius[i] <= a.coreTop) walls.emplace_back(a.order[i].wallDistance, p.boundingRadius[i]);
  }
  a.axial = profileOf(axial, a.coreBottom, bin, d, heights, o);
  a.radial = profileOf(wallBins, 0.0, bin, d, walls, o);
}

}  // namespace cdem::analysis
