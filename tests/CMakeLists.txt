find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per layer; each file in the folder is part of it.
function(cdem_test_suite name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main cdem_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    CDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CDEM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # Sanitized builds run the pours 10 to 20 times slower.
  if(CDEM_SANITIZE)
    set(timeout 3000)
  else()
    set(timeout 600)
  endif()
  # ctest runs as many tests at once as there are cores, so each test gets one OpenMP thread
  # unless it asks for more (the determinism tests do). Two tests of two spinning threads
  # each on two cores made a 22 s pour take over 600 s. Waiting threads sleep for the same
  # reason.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT ${timeout}
    ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
endfunction()

cdem_test_suite(geometry_tests geometry cdem_geometry)
cdem_test_suite(contact_tests contact cdem_contact)
cdem_test_suite(collision_tests collision cdem cdem_validation cdem_bullet)
cdem_test_suite(dynamics_tests dynamics cdem)
cdem_test_suite(scenario_tests scenario cdem cdem_io cdem_analysis cdem_validation)
cdem_test_suite(io_tests io cdem cdem_io)

# One run shared by several processes, against the same run on one process: the program runs
# under mpirun on 1 to 4 processes (oversubscribed on a smaller machine; Open MPI asks for
# the two variables to run as root).
if(CDEM_MPI)
  file(GLOB mpi_sources CONFIGURE_DEPENDS mpi/*.cpp)
  add_executable(mpi_tests ${mpi_sources})
  target_link_libraries(mpi_tests PRIVATE cdem cdem_io cdem_parallel GTest::gtest_main cdem_warnings)
  target_compile_definitions(mpi_tests PRIVATE CDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(mpi_env "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  # Open MPI unloads its components at MPI_Finalize and leaves what they allocated: the
  # leak checker sees it with no module to name, so no suppression can match it. The world's
  # own allocations are leak-checked by the tests of one process; here ASan checks the rest.
  if(CDEM_SANITIZE)
    list(APPEND mpi_env "ASAN_OPTIONS=detect_leaks=0")
  endif()
  if(CDEM_SANITIZE)
    set(timeout 3000)
  else()
    set(timeout 1200)
  endif()
  foreach(n 1 2 3 4)
    add_test(NAME Mpi.SharedRunKeepsTheBitsOn${n}Processes
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${n} --oversubscribe ${MPIEXEC_PREFLAGS}
                     $<TARGET_FILE:mpi_tests> ${MPIEXEC_POSTFLAGS})
    set_tests_properties(Mpi.SharedRunKeepsTheBitsOn${n}Processes PROPERTIES
      ENVIRONMENT "${mpi_env}" PROCESSORS ${n} TIMEOUT ${timeout})
  endforeach()
endif()

# The command line, each case a script under app/ driving the cdem binary:
# App.NAME runs app/SCRIPT_test.cmake with -DCDEM, -DOUT (its own folder) and the given
# -D arguments; a script that prints SKIPPED: has nothing to run on (no root, no ParaView).
function(cdem_app_test name script timeout)
  add_test(NAME App.${name}
    COMMAND ${CMAKE_COMMAND} -DCDEM=$<TARGET_FILE:cdem_app> ${ARGN}
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/app_${script} -P ${CMAKE_CURRENT_SOURCE_DIR}/app/${script}_test.cmake)
  # Sanitized builds run the pours 10 to 20 times slower: the README's first scene, 83 s in
  # a release build, took over 900 s under ASan.
  if(CDEM_SANITIZE)
    math(EXPR timeout "${timeout} * 5")
  endif()
  set_tests_properties(App.${name} PROPERTIES TIMEOUT ${timeout} SKIP_REGULAR_EXPRESSION "SKIPPED:")
endfunction()

if(CDEM_BUILD_APP)
  set(scenes ${PROJECT_SOURCE_DIR}/data/scenes)
  # What a stopped run leaves behind, and its restart.
  cdem_app_test(StoppedRunKeepsTheLastGoodStepAndRestartsFromIt run_stop 120 -DSCENE=${scenes}/tests/overlap_stop.toml)
  cdem_app_test(RestartRunsOnToAGivenEndTimeAsOneRunWould restart_end_time 120 -DSCENE=${scenes}/tests/small_pour.toml)
  cdem_app_test(AnalyzeNamesTheRunItMeasures analyze 120 -DSCENE=${scenes}/tests/small_pour.toml
                -DSHALLOW=${scenes}/tests/shallow_bed.toml -DMESHED=${scenes}/tests/small_pour_meshed.toml)
  # What a run keeps when a file cannot be written, and the folders it writes into.
  foreach(case WriteFaults FullDisk OutputFolder RoughEdges)
    string(REGEX REPLACE "([a-z])([A-Z])" "\\1_\\2" file ${case})
    string(TOLOWER ${file} file)
    cdem_app_test(${case} ${file} 300 -DSOURCE=${PROJECT_SOURCE_DIR} -DSCENE=${scenes}/tests/write_faults.toml)
  endforeach()
  if(CDEM_MPI)
    cdem_app_test(MpiRunWritesTheFilesOfOneProcess mpi_run 900 -DMPIEXEC=${MPIEXEC_EXECUTABLE}
                  -DSCENE=${scenes}/tests/small_pour.toml -DSTOP=${scenes}/tests/overlap_stop.toml)
    set_tests_properties(App.MpiRunWritesTheFilesOfOneProcess PROPERTIES PROCESSORS 2 ENVIRONMENT "${mpi_env}")
  endif()
  cdem_app_test(ReadmeFirstSceneIsTheSceneFileAndComesToRest readme_scene 900 -DSOURCE=${PROJECT_SOURCE_DIR})
  cdem_app_test(ShapesMatchClosedFormsAndTheReport shapes 120 -DSCENE=${scenes}/tests/shapes_report.toml)
  cdem_app_test(StabilityWritesTheVerdictsAndRefusesBadOptions stability 300 -DSCENES=${scenes}/stability)
  # CROWDED: a count the region's fill estimate lets pass but random placement cannot place.
  cdem_app_test(SweepRunsEachCaseOnceAndGathersTheResults sweep 180 -DSTUDY=${scenes}/tests/sweep/study.toml
                -DCROWDED=26)
  cdem_app_test(PaperStudiesMakeThePaperScenes paper_studies 120 -DPAPERS=${scenes}/papers
                -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/app/same_scenes.py)
  cdem_app_test(SpeedAccuracyStudiesBuildEveryCase speed_accuracy_studies 300
                -DSTUDIES=${PROJECT_SOURCE_DIR}/docs/speed_accuracy/studies)
  # ParaView's own view of compact frames (pvbatch, off screen); skipped without ParaView.
  cdem_app_test(ParaViewDrawsCompactFramesAsTheFullSurfaces paraview_view 300 -DSCENE=${scenes}/tests/glyph_view.toml
                -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/app/paraview_check.py -DPARAVIEW_PYTHON=${CDEM_PARAVIEW_PYTHON})
endif()

# The Python module (app/python), with the interpreter it was built for, from the build tree.
if(CDEM_BUILD_PYTHON)
  set(python_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "PYTHONDONTWRITEBYTECODE=1"
    "OMP_NUM_THREADS=1" "OMP_WAIT_POLICY=PASSIVE" "CDEM_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/python")
  if(CDEM_BUILD_APP)
    list(APPEND python_env "CDEM=$<TARGET_FILE:cdem_app>")
  endif()
  if(CDEM_SANITIZE)
    # The interpreter is not built with ASan: its runtime must be loaded first, and the C++
    # runtime with it, or ASan finds no __cxa_throw to intercept (the interpreter does not
    # link libstdc++). Python's own allocations at exit are not leaks of ours.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                    OUTPUT_VARIABLE cxx_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND python_env "LD_PRELOAD=${asan_runtime}:${cxx_runtime}" "ASAN_OPTIONS=detect_leaks=0")
  endif()
  # The module, and docs/papers/friction_sweep.py in a quick form.
  foreach(case Module:test_cdem.py FrictionSweep:test_friction_sweep.py)
    string(REPLACE ":" ";" case ${case})
    list(GET case 0 name)
    list(GET case 1 file)
    add_test(NAME Python.${name}
      COMMAND ${Python3_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/python -p ${file})
    set_tests_properties(Python.${name} PROPERTIES TIMEOUT 300 ENVIRONMENT "${python_env}")
  endforeach()
endif()
