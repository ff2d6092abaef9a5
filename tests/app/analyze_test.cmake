# `cdem analyze PACKING` names the run it measures: analysis.json carries the packing's
# source scene, time and status as the packing file gives them.
# Run by ctest: cmake -DCDEM=... -DSCENE=... -DOUT=... -P analyze_test.cmake
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${CDEM} run ${SCENE} --end-time 0.02 --quiet --threads 1 --out ${OUT}/run
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cdem run failed (${rc}):\n${err}")
endif()
execute_process(COMMAND ${CDEM} analyze ${OUT}/run/packing.toml --no-plots --samples 2000 --out ${OUT}/analysis
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cdem analyze failed (${rc}):\n${err}")
endif()
file(READ ${OUT}/analysis/analysis.json json)
string(JSON source GET "${json}" source)
string(JSON status GET "${json}" status)
string(JSON time GET "${json}" time_s)
if(NOT source STREQUAL SCENE OR NOT status STREQUAL "end_time" OR time LESS 0.02)
  message(FATAL_ERROR "analysis.json names source '${source}', status '${status}', time ${time}; "
                      "expected '${SCENE}', 'end_time', 0.02 s")
endif()
foreach(f particles.vtp contacts.vtp walls.vtp coordination.csv)
  if(NOT EXISTS ${OUT}/analysis/${f})
    message(FATAL_ERROR "cdem analyze wrote no ${f}")
  endif()
endforeach()
message(STATUS "analysis.json: ${source}, ${status}, t = ${time} s")
