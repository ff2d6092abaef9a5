# Runs cdem_kernels (EXE) and writes its JSON to SOURCE_DIR/bench/results/kernels-<commit>.json,
# the commit as lib/build_info.cmake finds it. Refuses without a commit (the file
# would name none) and when the file exists (an earlier run of the same commit is kept).
# ARGS: more options for the run, separated by semicolons (e.g. a --benchmark_filter), when
# the script is run by hand with cmake -DEXE=... -DSOURCE_DIR=... -DARGS=... -P record.cmake.
include(${SOURCE_DIR}/lib/build_info.cmake)
cdem_git_commit(commit ${SOURCE_DIR})
if(commit STREQUAL "")
  message(FATAL_ERROR "no git commit for the results' name: run cdem_kernels with "
                      "--benchmark_out=<file> --benchmark_out_format=json by hand")
endif()
set(out ${SOURCE_DIR}/bench/results/kernels-${commit}.json)
if(EXISTS ${out})
  message(FATAL_ERROR "${out} exists: remove it to record this commit again")
endif()
file(MAKE_DIRECTORY ${SOURCE_DIR}/bench/results)
execute_process(COMMAND ${EXE} --benchmark_out=${out} --benchmark_out_format=json ${ARGS}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cdem_kernels failed (${rc}); ${out} may be incomplete")
endif()
# Paths of this machine do not belong in a committed file: name the executable (and any
# path under the checkout) relative to the project root.
file(READ ${out} json)
string(REPLACE "${SOURCE_DIR}/" "" json "${json}")
file(WRITE ${out} "${json}")
message(STATUS "wrote ${out}")
