# A run stopped by the overlap safety (data/scenes/tests/overlap_stop.toml): `cdem run` exits
# with 3 and names the failing step F; its packing and checkpoint hold step F - 1, the last
# good one (replayed exactly from an older saved state); and a restart from that checkpoint
# fails again at step F, which it only can if the saved state is the run's own.
# Run by ctest: cmake -DCDEM=... -DSCENE=... -DOUT=... -P run_stop_test.cmake
file(REMOVE_RECURSE ${OUT})

function(run_expect_stop out_dir stderr_var)
  execute_process(COMMAND ${CDEM} run ${ARGN} --out ${out_dir} --quiet --threads 1
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 3)
    message(FATAL_ERROR "expected exit code 3 (run stopped), got ${rc}:\n${err}")
  endif()
  set(${stderr_var} "${err}" PARENT_SCOPE)
endfunction()

run_expect_stop(${OUT}/first err ${SCENE})
if(NOT err MATCHES "error: step ([0-9]+): overlap of particle 0 with particle 1")
  message(FATAL_ERROR "no failing step named in:\n${err}")
endif()
set(failed ${CMAKE_MATCH_1})
math(EXPR good "${failed} - 1")
if(failed LESS 20)
  message(FATAL_ERROR "the collision should take about 50 steps to reach the limit, not ${failed}")
endif()

foreach(f packing.toml checkpoint.bin report.json series.pvd)
  if(NOT EXISTS ${OUT}/first/${f})
    message(FATAL_ERROR "the stopped run left no ${f}")
  endif()
endforeach()
file(STRINGS ${OUT}/first/packing.toml steps_line REGEX "^steps = ")
if(NOT steps_line STREQUAL "steps = ${good}")
  message(FATAL_ERROR "the packing holds '${steps_line}', not the last good step ${good}")
endif()
file(STRINGS ${OUT}/first/packing.toml status_line REGEX "^status = ")
if(NOT status_line MATCHES "stopped: step ${failed}:")
  message(FATAL_ERROR "the packing's status does not say why it stopped: ${status_line}")
endif()
# The last frame is the last good state too: the series names it among its frames.
file(READ ${OUT}/first/series.pvd pvd)
string(REGEX MATCHALL "timestep=\"[^\"]*\"" frames "${pvd}")
list(GET frames -1 last)
# t = good * 5 us in shortest or 17-digit form: 260 us is 0.00026, 0.00026000000000000003
# or 0.00025999999999999998.
math(EXPR us "${good} * 5")
math(EXPR below "${us} - 1")
if(NOT (us GREATER 99 AND us LESS 1000))
  message(FATAL_ERROR "the test assumes the stop between 0.1 and 1 ms, not at step ${failed}")
endif()
string(REGEX REPLACE "0+$" "" digits "${us}")
if(NOT last MATCHES "timestep=\"0\\.000(${digits}[\"0]|${digits}00000|${below}9999)")
  message(FATAL_ERROR "the last frame is ${last}, not step ${good} (t = ${us} us)")
endif()

run_expect_stop(${OUT}/again err2 --restart ${OUT}/first/checkpoint.bin)
if(NOT err2 MATCHES "error: step ${failed}: overlap")
  message(FATAL_ERROR "the restart did not fail at step ${failed} again:\n${err2}")
endif()
message(STATUS "stopped at step ${failed}; packing, checkpoint and last frame hold step ${good}")
