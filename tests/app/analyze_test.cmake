# `cdem analyze PACKING` names the run it measures: analysis.json carries the packing's
# source scene, time and status as the packing file gives them, and the scene's name for the
# plots; its profiles carry standard errors and mark their sparse bins, and its measures
# come per shape too. A bed too shallow for a core says so, in the printout and the JSON.
# A packing in [[wall]] meshes is measured inside them, with their triangles counted as the
# run's report counts them; a scene without walls is refused, naming its file.
# Run by ctest: cmake -DCDEM=... -DSCENE=... -DSHALLOW=... -DMESHED=... -DOUT=... -P analyze_test.cmake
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

# In [[wall]] meshes: measured inside them.
execute_process(COMMAND ${CDEM} run ${MESHED} --end-time 0.02 --quiet --threads 1 --out ${OUT}/meshed
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cdem run of the meshed scene failed (${rc}):\n${err}")
endif()
execute_process(COMMAND ${CDEM} analyze ${OUT}/meshed/packing.toml --no-plots --samples 2000 --out ${OUT}/meshed/analysis
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0 OR NOT err MATCHES "measured inside the walls \\([0-9]+ triangles of \\[\\[wall\\]\\] meshes\\)")
  message(FATAL_ERROR "cdem analyze of the meshed packing (${rc}) does not say it measures inside the walls:\n${err}")
endif()
file(READ ${OUT}/meshed/analysis/analysis.json json)
file(READ ${OUT}/meshed/report.json report)
string(JSON vessel GET "${json}" summary vessel)
string(JSON triangles GET "${json}" summary wall_triangles)
string(JSON reported GET "${report}" mesh_walls 0 triangles)
string(JSON overall GET "${json}" summary overall_solid_fraction)
if(NOT vessel STREQUAL "walls" OR NOT triangles EQUAL reported OR NOT triangles GREATER 0 OR NOT overall GREATER 0)
  message(FATAL_ERROR "analysis.json of the meshed packing: vessel '${vessel}', ${triangles} triangles (the report: "
                      "${reported}), overall solid fraction ${overall}")
endif()

# No walls at all: refused, naming the file and what would do.
file(WRITE ${OUT}/no_walls.toml "[[material]]\nname = \"glass\"\ndensity = 2500.0\n\n[[interaction]]\n"
     "materials = [\"glass\", \"glass\"]\ncollision_time = 1e-4\n\n[[shape]]\nname = \"ball\"\ntype = \"sphere\"\n"
     "radius = 0.002\n\n[[particle]]\nshape = \"ball\"\nmaterial = \"glass\"\nposition = [0, 0, 0.002]\n")
execute_process(COMMAND ${CDEM} analyze ${OUT}/no_walls.toml --no-plots --out ${OUT}/no_walls
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "no_walls.toml" OR NOT err MATCHES "no \\[vessel\\], \\[\\[plane\\]\\] or \\[\\[wall\\]\\]")
  message(FATAL_ERROR "a scene without walls should be refused, naming its file (${rc}):\n${err}")
endif()
message(STATUS "meshed packing: ${triangles} triangles, overall solid fraction ${overall}")
