# A write that fails at each file in turn (CDEM_FAIL_WRITES makes the named file's write
# fail half-way, as on a full disk): the run stops with exit 3, leaves no temporary or
# half-written file and no frame outside its series, names only files that are there, and
# keeps a checkpoint that restarts to the same particles as a run that never failed.
# Run by ctest: cmake -DCDEM=... -DSCENE=... -DOUT=... -P write_faults_test.cmake
file(REMOVE_RECURSE ${OUT})
include(${CMAKE_CURRENT_LIST_DIR}/checks.cmake)

function(run_cdem out rc_var err_var)
  execute_process(COMMAND ${CDEM} run ${ARGN} --out ${out} --quiet
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  set(${rc_var} ${rc} PARENT_SCOPE)
  set(${err_var} "${err}" PARENT_SCOPE)
endfunction()

run_cdem(${OUT}/straight rc err ${SCENE})
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the run without faults failed (${rc}):\n${err}")
endif()

# The scene writes full surfaces; its compact copy writes points, shapes.vtp and view.py.
file(READ ${SCENE} text)
string(REPLACE "surfaces = \"full\"" "surfaces = \"compact\"" text "${text}")
set(COMPACT ${OUT}/compact.toml)
file(WRITE ${COMPACT} "${text}")

# Frames 0 and 3 (the first and one mid-run), the walls, the series, and each file of the end.
foreach(target walls.vtp particles_000000 contacts_000000 particles_000003 contacts_000003
               series.pvd checkpoint.bin packing.toml report.json
               compact/shapes.vtp compact/view.py compact/particles_000000 compact/particles_000003)
  set(scene ${SCENE})
  if(target MATCHES "^compact/")
    set(scene ${COMPACT})
    string(REPLACE "compact/" "" target ${target})
    set(out ${OUT}/fail_compact_${target})
  else()
    set(out ${OUT}/fail_${target})
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E env CDEM_FAIL_WRITES=${target}
                          ${CDEM} run ${scene} --out ${out} --quiet --checkpoint-every 500
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 3)
    message(FATAL_ERROR "${target}: expected exit 3, got ${rc}:\n${err}")
  endif()
  if(NOT err MATCHES "error: cannot write '[^']*${target}[^']*'.*No space left on device")
    message(FATAL_ERROR "${target}: the message does not name the file and the reason:\n${err}")
  endif()
  if(NOT err MATCHES "the run stopped at t = ")
    message(FATAL_ERROR "${target}: no account of what was kept:\n${err}")
  endif()
  check_kept(${out} "${err}")
  if(target MATCHES "\\.(bin|toml|json)$")
    if(EXISTS ${out}/${target})
      message(FATAL_ERROR "${target} is there although every write of it failed")
    endif()
  endif()
endforeach()

# The mid-run fault keeps the checkpoint of step 1000 (written every 500 steps), and
# ends at the fault's step; from either, the restart reaches the straight run's particles.
set(out ${OUT}/fail_particles_000003)
foreach(f checkpoint.bin packing.toml report.json)
  if(NOT EXISTS ${out}/${f})
    message(FATAL_ERROR "a fault in a frame left no ${f}")
  endif()
endforeach()
run_cdem(${OUT}/continued rc err --restart ${out}/checkpoint.bin)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the restart from the kept checkpoint failed (${rc}):\n${err}")
endif()
particles_of(${OUT}/straight/packing.toml straight)
particles_of(${OUT}/continued/packing.toml continued)
if(NOT continued STREQUAL straight)
  message(FATAL_ERROR "the restart from the kept checkpoint ends with other particles than the straight run")
endif()
# A run killed (SIGKILL) at random moments while it writes a frame every 2 ms of simulated
# time: whatever it left is whole, and the series lists only whole frames.
foreach(after 0.3 0.45 0.6)
  set(out ${OUT}/killed_${after})
  execute_process(COMMAND timeout -s KILL ${after} ${CDEM} run ${SCENE} --out ${out} --quiet
                          --checkpoint-every 50
                  RESULT_VARIABLE rc ERROR_QUIET OUTPUT_QUIET)
  if(EXISTS ${out})
    check_kept(${out} "" KILLED)
  endif()
  if(EXISTS ${out}/checkpoint.bin)
    run_cdem(${out}_restarted rc err --restart ${out}/checkpoint.bin --end-time 0.011)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "the checkpoint of the run killed after ${after} s does not restart (${rc}):\n${err}")
    endif()
  endif()
endforeach()
# --overwrite clears what a killed run left, temporaries included.
run_cdem(${OUT}/killed_0.3 rc err ${SCENE} --end-time 0.002 --overwrite)
file(GLOB tmps ${OUT}/killed_0.3/*.tmp)
if(NOT rc EQUAL 0 OR tmps)
  message(FATAL_ERROR "--overwrite over a killed run (${rc}, left ${tmps}):\n${err}")
endif()

message(STATUS "every fault stopped the run with exit 3 and kept only whole files; the kept checkpoint restarts bit for bit")
