# `mpirun -np N cdem run` writes the files one process writes, byte for byte: a run on 3
# processes restarted on 2 ends with the packing, checkpoint and last frame of one process
# run straight through; a run that stops (the overlap safety) keeps the same last good step
# on 2 processes as on one; and a command other than run, under mpirun, is refused.
# Run by ctest: cmake -DCDEM=... -DMPIEXEC=... -DSCENE=... -DSTOP=... -DOUT=... -P mpi_run_test.cmake
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT}/one ${OUT}/shared)

# Runs cdem on `np` processes (0: without mpirun) in folder `dir`; the exit code into `rc_var`,
# stderr into `err_var`.
function(cdem_on np dir rc_var err_var)
  if(np EQUAL 0)
    set(launch "")
  else()
    set(launch ${MPIEXEC} -np ${np} --oversubscribe)
  endif()
  execute_process(COMMAND ${launch} ${CDEM} ${ARGN} WORKING_DIRECTORY ${dir}
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
  set(${rc_var} ${rc} PARENT_SCOPE)
  set(${err_var} "${err}${out}" PARENT_SCOPE)
endfunction()

function(expect_same a b what)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${a} ${b} RESULT_VARIABLE differ)
  if(differ)
    message(FATAL_ERROR "${what}: ${a} and ${b} differ")
  endif()
endfunction()

# One process straight to 0.03 s; 3 processes to 0.015 s, restarted on 2 to 0.03 s. The same
# relative folder names, so that the packings name the same folders.
cdem_on(0 ${OUT}/one rc err run ${SCENE} --end-time 0.03 --out run --quiet --threads 1)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "one process failed (${rc}):\n${err}")
endif()
cdem_on(3 ${OUT}/shared rc err run ${SCENE} --end-time 0.015 --out run --quiet)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "3 processes failed (${rc}):\n${err}")
endif()
cdem_on(2 ${OUT}/shared rc err run --restart run/checkpoint.bin --end-time 0.03 --quiet)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the restart on 2 processes failed (${rc}):\n${err}")
endif()
# Rank 0 speaks for all: the summary once.
string(REGEX MATCHALL "done: " summaries "${err}")
list(LENGTH summaries n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "the run summary should be printed once, not ${n} times:\n${err}")
endif()
expect_same(${OUT}/one/run/checkpoint.bin ${OUT}/shared/run/checkpoint.bin "the checkpoint")
file(STRINGS ${OUT}/one/run/packing.toml one_packing REGEX "^(position|velocity|steps) ")
file(STRINGS ${OUT}/shared/run/packing.toml shared_packing REGEX "^(position|velocity|steps) ")
if(NOT one_packing STREQUAL shared_packing OR one_packing STREQUAL "")
  message(FATAL_ERROR "the packing's particles differ from one process's")
endif()
# The last frames: one process's, and that of the restart's own series.
file(GLOB frames ${OUT}/one/run/particles_*.vtp)
file(GLOB shared_frames ${OUT}/shared/run/series_from_step_*_particles_*.vtp)
if(NOT frames OR NOT shared_frames)
  message(FATAL_ERROR "no frames of one process, or none of the restart's series")
endif()
list(SORT frames)
list(SORT shared_frames)
list(GET frames -1 last)
list(GET shared_frames -1 shared_last)
expect_same(${last} ${shared_last} "the last frame")

# A run stopped by the overlap safety: the same exit code, step and checkpoint.
cdem_on(0 ${OUT}/one rc err run ${STOP} --out stop --quiet --threads 1)
cdem_on(2 ${OUT}/shared rc2 err2 run ${STOP} --out stop --quiet)
if(NOT rc EQUAL 3 OR NOT rc2 EQUAL 3)
  message(FATAL_ERROR "the stopped run should exit with 3 on one process (${rc}) and on 2 (${rc2}):\n${err2}")
endif()
string(REGEX MATCH "error: step [0-9]+: overlap" one_stop "${err}")
string(REGEX MATCH "error: step [0-9]+: overlap" shared_stop "${err2}")
if(NOT one_stop STREQUAL shared_stop OR one_stop STREQUAL "")
  message(FATAL_ERROR "the processes stopped at '${shared_stop}', one process at '${one_stop}'")
endif()
expect_same(${OUT}/one/stop/checkpoint.bin ${OUT}/shared/stop/checkpoint.bin "the stopped run's checkpoint")

cdem_on(2 ${OUT}/shared rc err analyze run/packing.toml)
if(rc EQUAL 0 OR NOT err MATCHES "only cdem run shares one run between processes")
  message(FATAL_ERROR "cdem analyze under mpirun should be refused (${rc}):\n${err}")
endif()
message(STATUS "3 processes restarted on 2: the files of one process; ${shared_stop} on both")
