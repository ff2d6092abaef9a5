# The README's first scene is data/scenes/first_scene.toml, key for key (from its
# [simulation] on), so that what the README shows is the file that is tested and run; and
# run as the README runs it, it stops once at rest, with a bed deep and wide enough for a
# measured core (about 80 s of CPU).
# Run by ctest: cmake -DCDEM=... -DSOURCE=... -DOUT=... -P readme_scene_test.cmake
file(READ ${SOURCE}/README.md readme)
string(FIND "${readme}" "## A first scene" at)
string(SUBSTRING "${readme}" ${at} -1 rest)
string(FIND "${rest}" "```toml\n" open)
math(EXPR open "${open} + 8")
string(SUBSTRING "${rest}" ${open} -1 rest)
string(FIND "${rest}" "```" close)
string(SUBSTRING "${rest}" 0 ${close} shown)
file(READ ${SOURCE}/data/scenes/first_scene.toml scene)
string(FIND "${scene}" "[simulation]" first)
string(SUBSTRING "${scene}" ${first} -1 scene)
if(NOT shown STREQUAL scene)
  message(FATAL_ERROR "the README's first scene differs from data/scenes/first_scene.toml:\n--- README\n${shown}--- file\n${scene}")
endif()
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${CDEM} shapes ${SOURCE}/data/scenes/first_scene.toml --out ${OUT}/shapes.json
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the first scene is not read and built (${rc}):\n${err}")
endif()
execute_process(COMMAND ${CDEM} run ${SOURCE}/data/scenes/first_scene.toml --out ${OUT}/cubes --quiet
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0 OR NOT err MATCHES "done: settled")
  message(FATAL_ERROR "the first scene did not run to rest (${rc}):\n${err}")
endif()
execute_process(COMMAND ${CDEM} analyze ${OUT}/cubes/packing.toml --no-plots --samples 20000
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
file(READ ${OUT}/cubes/analysis/analysis.json json)
string(JSON settled GET "${json}" summary settled)
string(JSON measured GET "${json}" summary core measured)
if(NOT rc EQUAL 0 OR NOT settled OR NOT measured OR err MATCHES "warning")
  message(FATAL_ERROR "the first scene's analysis: settled ${settled}, core measured ${measured} (${rc}):\n${err}")
endif()
message(STATUS "the README shows data/scenes/first_scene.toml, which comes to rest with a measured core")
