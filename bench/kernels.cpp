// cdem_kernels: Google Benchmark timings of the library's inner kernels (support queries,
// narrow phase, contact point, broad phase, force law, integrator, whole time steps), each
// with a per-item rate (queries, pairs, contacts, particles or particle-steps per second).
//
// To record a run, from the source tree, with the build of the code to be measured:
//
//   build/release/bench/cdem_kernels --benchmark_out=bench/results/kernels-<commit>.json --benchmark_out_format=json
//
// or `cmake --build build/release --target cdem_kernels_record`, which names the file by
// `git describe` itself and will not overwrite an earlier one. The JSON holds the machine's
// context (CPU count, clock, caches, load average) and, when the build found one, the commit
// as "cdem_commit". Record on an otherwise idle machine: a busy core slows every kernel, and
// the two-thread world steps most.
#include <benchmark/benchmark.h>

#include "fixtures.h"
#include "build_info.h"

int main(int argc, char** argv) {
  cdem::bench::registerGeometryBenchmarks();
  cdem::bench::registerCollisionBenchmarks();
  cdem::bench::registerDynamicsBenchmarks();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  // Empty when the source is not a git checkout: then there is no commit to name.
  constexpr const char* commit = CDEM_COMMIT;
  if (commit[0] != '\0') benchmark::AddCustomContext("cdem_commit", commit);
  benchmark::AddCustomContext("cdem_build_type", CDEM_BUILD_TYPE);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
