# Google Benchmark timings of the library's kernels: cdem_kernels (see kernels.cpp for how to
# record a run into bench/results). Debian's libbenchmark-dev provides the package.
find_package(benchmark REQUIRED)

# Listed, not globbed: other benchmark sources may live beside these.
add_executable(cdem_kernels
  kernels.cpp geometry_kernels.cpp collision_kernels.cpp dynamics_kernels.cpp)
target_link_libraries(cdem_kernels PRIVATE cdem cdem_io benchmark::benchmark cdem_build_info cdem_warnings)
# The World benchmarks read the test scenes from the source tree.
target_compile_definitions(cdem_kernels PRIVATE CDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Records a full run as bench/results/kernels-<commit>.json (record.cmake). Not part of the
# default build: it takes minutes and wants an idle machine.
add_custom_target(cdem_kernels_record
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:cdem_kernels> -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/record.cmake
  DEPENDS cdem_kernels
  USES_TERMINAL
  VERBATIM)
add_subdirectory(peers/bullet)
