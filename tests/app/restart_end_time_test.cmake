# `cdem run --restart CHECKPOINT --end-time T` runs a finished run on to T, and lands on
# the same particles, to the last digit, as one run straight to T; a restart to an end time
# it has already passed is refused with a message that names --end-time.
# Run by ctest: cmake -DCDEM=... -DSCENE=... -DOUT=... -P restart_end_time_test.cmake
file(REMOVE_RECURSE ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/checks.cmake)

function(run_ok)
  execute_process(COMMAND ${CDEM} run ${ARGN} --quiet --threads 1
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cdem run ${ARGN} failed (${rc}):\n${err}")
  endif()
endfunction()

run_ok(${SCENE} --end-time 0.02 --out ${OUT}/first)
run_ok(--restart ${OUT}/first/checkpoint.bin --end-time 0.04 --out ${OUT}/continued)
run_ok(${SCENE} --end-time 0.04 --out ${OUT}/straight)
file(STRINGS ${OUT}/continued/packing.toml steps REGEX "^steps = ")
file(STRINGS ${OUT}/straight/packing.toml straight_steps REGEX "^steps = ")
if(NOT steps STREQUAL straight_steps OR steps STREQUAL "")
  message(FATAL_ERROR "the continued run ends at '${steps}', the straight one at '${straight_steps}'")
endif()
particles_of(${OUT}/continued/packing.toml continued)
particles_of(${OUT}/straight/packing.toml straight)
if(NOT continued STREQUAL straight)
  message(FATAL_ERROR "the continued run's particles differ from the straight run's")
endif()

execute_process(COMMAND ${CDEM} run --restart ${OUT}/continued/checkpoint.bin --end-time 0.03
                        --quiet --out ${OUT}/again
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "at t = 0.040*[0-9]* s, not before its end time 0.03 s; give a later one with --end-time")
  message(FATAL_ERROR "a restart at its end time should be refused (${rc}):\n${err}")
endif()
message(STATUS "restarted to 0.04 s: ${steps}, the same particles as the straight run")
