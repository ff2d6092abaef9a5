# `cdem analyze PACKING` names the run it measures: analysis.json carries the packing's
# source scene, time and status as the packing file gives them, and the scene's name for the
# plots; its profiles carry standard errors and mark their sparse bins, and its measures
# come per shape too. A bed too shallow for a core says so, in the printout and the JSON.
# Run by ctest: cmake -DCDEM=... -DSCENE=... -DSHALLOW=... -DOUT=... -P analyze_test.cmake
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
string(JSON name GET "${json}" scene_name)
if(NOT name STREQUAL "small_pour")
  message(FATAL_ERROR "analysis.json names the scene '${name}', expected 'small_pour'")
endif()
file(STRINGS ${OUT}/analysis/radial_fraction.csv header LIMIT_COUNT 1)
if(NOT header STREQUAL "distance_from_wall_d,solid_fraction,standard_error,particles,sparse")
  message(FATAL_ERROR "radial_fraction.csv has the columns '${header}'")
endif()
# One entry per [[shape]] (ball, cube, tet), their particles adding up to the bed's.
string(JSON shapes LENGTH "${json}" summary by_shape)
string(JSON particles GET "${json}" summary particles)
set(sum 0)
foreach(i RANGE 2)
  string(JSON n GET "${json}" summary by_shape ${i} particles)
  math(EXPR sum "${sum} + ${n}")
endforeach()
if(NOT shapes EQUAL 3 OR NOT sum EQUAL particles)
  message(FATAL_ERROR "by_shape has ${shapes} entries of ${sum} particles; expected 3 of ${particles}")
endif()

# One grain deep: no core, in words, with the bed's height and the exclusions.
execute_process(COMMAND ${CDEM} analyze ${SHALLOW} --samples 2000 --out ${OUT}/shallow
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cdem analyze of the shallow bed failed (${rc}):\n${err}")
endif()
if(NOT err MATCHES "core not measured: the bed is too shallow for a core: its top is at [0-9.e-]+ m \\(0\\.96 d\\), and the core leaves out 2 d at the bottom and 2 d below the top"
   OR err MATCHES "null")
  message(FATAL_ERROR "the shallow bed's printout does not say why it has no core:\n${err}")
endif()
file(READ ${OUT}/shallow/analysis.json json)
string(JSON measured GET "${json}" summary core measured)
string(JSON reason GET "${json}" summary core reason)
string(JSON radial ERROR_VARIABLE none GET "${json}" radial_profile reason)
if(measured OR NOT reason MATCHES "too shallow" OR NOT radial MATCHES "core's height")
  message(FATAL_ERROR "analysis.json of the shallow bed: core measured ${measured}, reason '${reason}', "
                      "radial profile '${radial}'")
endif()
message(STATUS "analysis.json: ${source}, ${status}, t = ${time} s; shallow bed: ${reason}")
