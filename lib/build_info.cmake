# The source tree's commit, for results that must name the code that made them (cdem bench,
# cdem_kernels). `git describe` adds "-dirty" for uncommitted changes; without git or a
# checkout the commit is "".
function(cdem_git_commit var source_dir)
  execute_process(COMMAND git describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY ${source_dir}
                  OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET RESULT_VARIABLE failed)
  if(failed)
    set(commit "")
  endif()
  set(${var} "${commit}" PARENT_SCOPE)
endfunction()

# Run as a script (cmake -DSOURCE_DIR=... -DOUT=... -DBUILD_TYPE=... -DVERSION=... -P build_info.cmake) at
# every build: writes OUT, a header with CDEM_VERSION, CDEM_COMMIT and CDEM_BUILD_TYPE. The file is
# rewritten only when its text changes, so an unchanged commit rebuilds nothing.
if(CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE AND DEFINED OUT)
  cdem_git_commit(commit ${SOURCE_DIR})
  set(text "#pragma once\n#define CDEM_VERSION \"${VERSION}\"\n#define CDEM_COMMIT \"${commit}\"\n#define CDEM_BUILD_TYPE \"${BUILD_TYPE}\"\n")
  if(EXISTS ${OUT})
    file(READ ${OUT} old)
  endif()
  if(NOT "${old}" STREQUAL "${text}")
    file(WRITE ${OUT} "${text}")
  endif()
endif()
