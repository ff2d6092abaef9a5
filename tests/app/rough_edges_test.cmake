# What a new user meets first: usage errors exit 1; an empty scene, no particles, and a
# time step too large for the contacts are refused with the reason; the progress line into
# a file is one line per report with the end time, percentage and ETA; no frame or log row
# is written twice; frame times print short; the report states the peak memory.
# Run by ctest: cmake -DCDEM=... -DSCENE=... -DOUT=... -P rough_edges_test.cmake
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

function(expect_exit code what)
  execute_process(COMMAND ${CDEM} ${ARGN} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
  if(NOT rc EQUAL ${code})
    message(FATAL_ERROR "${what}: expected exit ${code}, got ${rc}:\n${err}${out}")
  endif()
  set(last_err "${err}" PARENT_SCOPE)
endfunction()

# A bad input: exit 2, with a message that says what is wrong (matches `pattern`).
function(expect_refused what pattern)
  expect_exit(2 "${what}" ${ARGN})
  if(NOT last_err MATCHES "${pattern}")
    message(FATAL_ERROR "${what} should be refused for what it is:\n${last_err}")
  endif()
endfunction()

expect_exit(1 "no subcommand")
expect_exit(1 "cdem run with neither scene nor restart" run)
expect_exit(1 "an unknown option" run ${SCENE} --no-such-option)
expect_exit(1 "an option out of range" run ${SCENE} --threads -3)
expect_exit(0 "--help" run --help)

file(READ ${SCENE} scene)
file(WRITE ${OUT}/empty.toml "")
expect_refused("an empty scene" "empty.toml.*the scene has no particles" run ${OUT}/empty.toml --out ${OUT}/empty)
# With a short end time the automatic step of an empty scene (it has no contact to step
# by) must not be what the message is about.
file(WRITE ${OUT}/short.toml "[simulation]\nend_time = 0.01\n")
expect_refused("a scene with no particles and a short end time" "short.toml.*the scene has no particles"
               run ${OUT}/short.toml --out ${OUT}/short)
string(REPLACE "count = 30" "count = 0" zero "${scene}")
file(WRITE ${OUT}/zero.toml "${zero}")
expect_refused("count = 0" "zero.toml:[0-9]+:[0-9]+: insertion\\[0\\].count" run ${OUT}/zero.toml --out ${OUT}/zero)
string(REPLACE "time_step = \"auto\"" "time_step = 1.0" coarse "${scene}")
string(REPLACE "end_time = 0.01" "end_time = 0.4" coarse "${coarse}")
file(WRITE ${OUT}/coarse.toml "${coarse}")
expect_refused("time_step = 1" "simulation.time_step: time_step 1 s is more than half the shortest collision time"
               run ${OUT}/coarse.toml --out ${OUT}/coarse)

# Progress into a file, a line every 10 ms of a run of about a second.
execute_process(COMMAND ${CDEM} run ${SCENE} --out ${OUT}/progress --end-time 0.04 --progress-every 0.01
                RESULT_VARIABLE rc ERROR_FILE ${OUT}/stderr.txt OUTPUT_QUIET)
file(READ ${OUT}/stderr.txt err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the run failed (${rc}):\n${err}")
endif()
if(err MATCHES "\r")
  message(FATAL_ERROR "progress into a file must not rewrite its line with carriage returns")
endif()
string(REGEX MATCHALL "\n  t = [0-9.]+ of 0.04 s \\( *[0-9.]+ %\\) +[0-9]+ steps/s  ETA [0-9]+:[0-9][0-9]  E_kin = [^\n]*contacts +[0-9]+\n" lines "${err}")
list(LENGTH lines shown)
if(shown LESS 2)
  message(FATAL_ERROR "expected a progress line every 0.01 s of a run of about a second:\n${err}")
endif()

# The scene ends on a frame (10 ms, a frame every 2 ms), with a log row every step.
execute_process(COMMAND ${CDEM} run ${SCENE} --out ${OUT}/run --log-every 1 --quiet
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the run failed (${rc}):\n${err}")
endif()

file(READ ${OUT}/run/series.pvd pvd)
string(REGEX MATCHALL "timestep=\"[^\"]*\" group=\"\" part=\"0\"" times "${pvd}")
list(LENGTH times frames)
set(unique ${times})
list(REMOVE_DUPLICATES unique)
list(LENGTH unique distinct)
if(NOT frames EQUAL 6 OR NOT distinct EQUAL frames)
  message(FATAL_ERROR "expected 6 frames at distinct times (0 to 10 ms every 2 ms), got:\n${times}")
endif()
if(pvd MATCHES "timestep=\"[0-9.]*(0000000|9999999)[0-9]*\"")
  message(FATAL_ERROR "frame times should print in short form:\n${pvd}")
endif()

file(STRINGS ${OUT}/run/log.csv rows)
list(LENGTH rows count)
set(steps "")
foreach(row ${rows})
  string(REGEX MATCH "^[0-9]+" s "${row}")
  list(APPEND steps "${s}")
endforeach()
set(unique ${steps})
list(REMOVE_DUPLICATES unique)
list(LENGTH steps n)
list(LENGTH unique m)
if(NOT n EQUAL m)
  message(FATAL_ERROR "log.csv repeats a step's row")
endif()

file(READ ${OUT}/run/report.json report)
string(JSON peak GET "${report}" peak_memory_MB)
if(NOT peak GREATER 5)
  message(FATAL_ERROR "report.json should state the peak memory in MB (${peak})")
endif()
string(JSON cpu GET "${report}" run_cpu_s)
if(NOT cpu GREATER 0)
  message(FATAL_ERROR "report.json should state the run loop's CPU time (run_cpu_s = ${cpu})")
endif()
message(STATUS "usage 1, refusals named, ${shown} progress lines, ${frames} frames, ${n} log rows, peak ${peak} MB")
