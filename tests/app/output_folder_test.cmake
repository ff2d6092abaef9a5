# The folders a run writes into: a run refuses a folder that holds another run's results
# unless given --overwrite (which clears that run's files and nothing else); a restart
# writes beside its checkpoint, never into the scene's folder seen from where it is started;
# a run of a packing says that its clock starts at 0 and how to continue the first run's.
# Run by ctest: cmake -DCDEM=... -DSCENE=... -DOUT=... -P output_folder_test.cmake
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT}/elsewhere)

function(run_cdem rc_var err_var)
  execute_process(COMMAND ${CDEM} run ${ARGN} --quiet WORKING_DIRECTORY ${OUT}/elsewhere
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  set(${rc_var} ${rc} PARENT_SCOPE)
  set(${err_var} "${err}" PARENT_SCOPE)
endfunction()

run_cdem(rc err ${SCENE} --out ${OUT}/a --end-time 0.004)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the first run failed (${rc}):\n${err}")
endif()
file(READ ${OUT}/a/packing.toml first)

# A second run into the same folder is refused and changes nothing.
run_cdem(rc err ${SCENE} --out ${OUT}/a --end-time 0.002)
if(NOT rc EQUAL 2 OR NOT err MATCHES "'${OUT}/a' holds another run's results \\(packing.toml, checkpoint.bin, report.json, series.pvd\\); give --overwrite")
  message(FATAL_ERROR "a run into another run's folder should be refused (${rc}):\n${err}")
endif()
file(READ ${OUT}/a/packing.toml after)
if(NOT after STREQUAL first)
  message(FATAL_ERROR "the refused run changed the first run's packing")
endif()

# --overwrite replaces the run's files, stale frames included, and keeps the user's own.
file(WRITE ${OUT}/a/particles_000099.vtp "a frame of a longer run")
file(WRITE ${OUT}/a/notes.txt "the user's")
run_cdem(rc err ${SCENE} --out ${OUT}/a --end-time 0.002 --overwrite)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "--overwrite should replace the run (${rc}):\n${err}")
endif()
if(EXISTS ${OUT}/a/particles_000099.vtp OR NOT EXISTS ${OUT}/a/notes.txt)
  message(FATAL_ERROR "--overwrite must clear the old run's frames and only them")
endif()
file(STRINGS ${OUT}/a/packing.toml time REGEX "^time = ")
if(NOT time MATCHES "^time = 0.00(19|2)")
  message(FATAL_ERROR "the packing is not the new run's (${time})")
endif()

# A restart without --out continues beside its checkpoint: its series there, the first
# series kept, and nothing in the scene's output.directory under the current folder.
run_cdem(rc err --restart ${OUT}/a/checkpoint.bin --end-time 0.004)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the restart failed (${rc}):\n${err}")
endif()
file(GLOB continued ${OUT}/a/series_from_step_*.pvd)
if(NOT continued OR NOT EXISTS ${OUT}/a/series.pvd)
  message(FATAL_ERROR "the restart's series is not beside the first one")
endif()
if(EXISTS ${OUT}/elsewhere/out)
  message(FATAL_ERROR "the restart wrote into the scene's output.directory under the current folder")
endif()
file(STRINGS ${OUT}/a/packing.toml time REGEX "^time = ")
if(NOT time MATCHES "^time = 0.00(39|4)")
  message(FATAL_ERROR "the restart did not update its run's packing (${time})")
endif()

# A restart into a folder of another run is refused like any run.
run_cdem(rc err ${SCENE} --out ${OUT}/b --end-time 0.002)
run_cdem(rc err --restart ${OUT}/a/checkpoint.bin --end-time 0.006 --out ${OUT}/b)
if(NOT rc EQUAL 2 OR NOT err MATCHES "holds another run's results")
  message(FATAL_ERROR "a restart into another run's folder should be refused (${rc}):\n${err}")
endif()

# A packing as the scene: the note says the clock starts at 0, and how to continue instead.
run_cdem(rc err ${OUT}/a/packing.toml --out ${OUT}/p --end-time 0.001)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the run of a packing failed (${rc}):\n${err}")
endif()
if(NOT err MATCHES "is a packing \\(written at t = 0.00[34][0-9]* s, step [0-9]+\\); this run starts from its particles and contacts at t = 0"
   OR NOT err MATCHES "cdem run --restart ${OUT}/a/checkpoint.bin --end-time T")
  message(FATAL_ERROR "the run of a packing does not say what it does with the clock:\n${err}")
endif()
file(STRINGS ${OUT}/p/packing.toml time REGEX "^time = ")
if(NOT time MATCHES "^time = 0.00(09|1)")
  message(FATAL_ERROR "the run of a packing should end at its own 0.001 s (${time})")
endif()
message(STATUS "refused, overwrote, restarted beside its checkpoint, and said what a packing's clock does")
