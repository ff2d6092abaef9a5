# A run on a disk that fills up (a 512 kB tmpfs, mounted here; the test needs root and is
# skipped otherwise): the run stops with exit 3 instead of crashing, names only files that
# are there, leaves no temporary or half-written file, and what it kept restarts.
# Run by ctest: cmake -DCDEM=... -DSCENE=... -DOUT=... -P full_disk_test.cmake
file(REMOVE_RECURSE ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/checks.cmake)
set(disk ${OUT}/disk)
file(MAKE_DIRECTORY ${disk})
execute_process(COMMAND id -u OUTPUT_VARIABLE uid OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT uid STREQUAL "0")
  message(STATUS "SKIPPED: mounting a small tmpfs needs root")
  return()
endif()
# Six frames of this scene take about 660 kB, its checkpoint 30 kB: the disk fills mid-run.
execute_process(COMMAND mount -t tmpfs -o size=512k tmpfs ${disk} RESULT_VARIABLE mounted ERROR_VARIABLE why)
if(NOT mounted EQUAL 0)
  message(STATUS "SKIPPED: cannot mount a tmpfs here: ${why}")
  return()
endif()

execute_process(COMMAND ${CDEM} run ${SCENE} --out ${disk}/run --quiet --checkpoint-every 500
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
set(problem "")
if(NOT rc EQUAL 3)
  set(problem "expected exit 3 on a full disk, got ${rc}")
elseif(NOT err MATCHES "No space left on device")
  set(problem "the message does not say the disk is full")
else()
  # The checks fail with FATAL_ERROR, which would leave the tmpfs mounted: run them in a
  # script of their own.
  file(WRITE ${OUT}/check.cmake "include(${CMAKE_CURRENT_LIST_DIR}/checks.cmake)\ncheck_kept(${disk}/run [=[${err}]=])\n")
  execute_process(COMMAND ${CMAKE_COMMAND} -P ${OUT}/check.cmake RESULT_VARIABLE checked ERROR_VARIABLE detail)
  if(NOT checked EQUAL 0)
    set(problem "${detail}")
  elseif(NOT EXISTS ${disk}/run/checkpoint.bin)
    set(problem "no checkpoint was kept, although one of 30 kB fits")
  else()
    file(COPY ${disk}/run/checkpoint.bin DESTINATION ${OUT}/kept)
  endif()
endif()
execute_process(COMMAND umount ${disk})
if(problem)
  message(FATAL_ERROR "${problem}\n${err}")
endif()

execute_process(COMMAND ${CDEM} run --restart ${OUT}/kept/checkpoint.bin --end-time 0.012 --quiet
                RESULT_VARIABLE rc ERROR_VARIABLE err2 OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the checkpoint kept on the full disk does not restart (${rc}):\n${err2}")
endif()
# A read-only folder: the run stops at its first frame with the reason, and names no file.
file(MAKE_DIRECTORY ${OUT}/readonly)
execute_process(COMMAND mount -t tmpfs -o ro,size=64k tmpfs ${OUT}/readonly RESULT_VARIABLE mounted)
if(mounted EQUAL 0)
  execute_process(COMMAND ${CDEM} run ${SCENE} --out ${OUT}/readonly --quiet
                  RESULT_VARIABLE rc ERROR_VARIABLE err3 OUTPUT_QUIET)
  execute_process(COMMAND umount ${OUT}/readonly)
  if(NOT rc EQUAL 3 OR NOT err3 MATCHES "Read-only file system" OR err3 MATCHES "\n  /[^\n]*: t = ")
    message(FATAL_ERROR "a read-only folder should stop the run with its reason and name no file (${rc}):\n${err3}")
  endif()
endif()
message(STATUS "the disk filled, the run stopped with exit 3 and said what it kept:\n${err}")
