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
cdem_test_suite(scenario_tests scenario cdem cdem_io cdem_analysis)
cdem_test_suite(io_tests io cdem cdem_io)

# The command line: what a stopped run leaves behind, and its restart.
if(CDEM_BUILD_APP)
  add_test(NAME App.StoppedRunKeepsTheLastGoodStepAndRestartsFromIt
    COMMAND ${CMAKE_COMMAND} -DCDEM=$<TARGET_FILE:cdem_app>
            -DSCENE=${PROJECT_SOURCE_DIR}/data/scenes/tests/overlap_stop.toml
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/app_run_stop -P ${CMAKE_CURRENT_SOURCE_DIR}/app/run_stop_test.cmake)
  set_tests_properties(App.StoppedRunKeepsTheLastGoodStepAndRestartsFromIt PROPERTIES TIMEOUT 120)
  add_test(NAME App.RestartRunsOnToAGivenEndTimeAsOneRunWould
    COMMAND ${CMAKE_COMMAND} -DCDEM=$<TARGET_FILE:cdem_app>
            -DSCENE=${PROJECT_SOURCE_DIR}/data/scenes/tests/small_pour.toml
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/app_restart_end_time -P ${CMAKE_CURRENT_SOURCE_DIR}/app/restart_end_time_test.cmake)
  set_tests_properties(App.RestartRunsOnToAGivenEndTimeAsOneRunWould PROPERTIES TIMEOUT 120)
  add_test(NAME App.AnalyzeNamesTheRunItMeasures
    COMMAND ${CMAKE_COMMAND} -DCDEM=$<TARGET_FILE:cdem_app>
            -DSCENE=${PROJECT_SOURCE_DIR}/data/scenes/tests/small_pour.toml
            -DSHALLOW=${PROJECT_SOURCE_DIR}/data/scenes/tests/shallow_bed.toml
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/app_analyze -P ${CMAKE_CURRENT_SOURCE_DIR}/app/analyze_test.cmake)
  set_tests_properties(App.AnalyzeNamesTheRunItMeasures PROPERTIES TIMEOUT 120)
  # What a run keeps when a file cannot be written, and the folders it writes into.
  foreach(case WriteFaults FullDisk OutputFolder RoughEdges)
    string(REGEX REPLACE "([a-z])([A-Z])" "\\1_\\2" file ${case})
    string(TOLOWER ${file} file)
    add_test(NAME App.${case}
      COMMAND ${CMAKE_COMMAND} -DCDEM=$<TARGET_FILE:cdem_app> -DSOURCE=${PROJECT_SOURCE_DIR}
              -DSCENE=${PROJECT_SOURCE_DIR}/data/scenes/tests/write_faults.toml
              -DOUT=${CMAKE_CURRENT_BINARY_DIR}/app_${file} -P ${CMAKE_CURRENT_SOURCE_DIR}/app/${file}_test.cmake)
    set_tests_properties(App.${case} PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "SKIPPED:")
  endforeach()
  add_test(NAME App.ShapesMatchClosedFormsAndTheReport
    COMMAND ${CMAKE_COMMAND} -DCDEM=$<TARGET_FILE:cdem_app>
            -DSCENE=${PROJECT_SOURCE_DIR}/data/scenes/tests/shapes_report.toml
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/app_shapes -P ${CMAKE_CURRENT_SOURCE_DIR}/app/shapes_test.cmake)
  set_tests_properties(App.ShapesMatchClosedFormsAndTheReport PROPERTIES TIMEOUT 120)
  add_test(NAME App.SweepRunsEachCaseOnceAndGathersTheResults
    COMMAND ${CMAKE_COMMAND} -DCDEM=$<TARGET_FILE:cdem_app>
            -DSTUDY=${PROJECT_SOURCE_DIR}/data/scenes/tests/sweep/study.toml
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/app_sweep -P ${CMAKE_CURRENT_SOURCE_DIR}/app/sweep_test.cmake)
  set_tests_properties(App.SweepRunsEachCaseOnceAndGathersTheResults PROPERTIES TIMEOUT 120)
  add_test(NAME App.PaperStudiesMakeThePaperScenes
    COMMAND ${CMAKE_COMMAND} -DCDEM=$<TARGET_FILE:cdem_app> -DPAPERS=${PROJECT_SOURCE_DIR}/data/scenes/papers
            -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/app/same_scenes.py
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/app_paper_studies -P ${CMAKE_CURRENT_SOURCE_DIR}/app/paper_studies_test.cmake)
  set_tests_properties(App.PaperStudiesMakeThePaperScenes PROPERTIES TIMEOUT 120 SKIP_REGULAR_EXPRESSION "SKIPPED:")
  # ParaView's own view of compact frames (pvbatch, off screen); skipped without ParaView.
  set(CDEM_PARAVIEW_PYTHON "${PROJECT_SOURCE_DIR}/build/paraview-python/usr/lib/python3/dist-packages"
    CACHE PATH "ParaView's Python modules for pvbatch (make deps unpacks Debian's python3-paraview there)")
  add_test(NAME App.ParaViewDrawsCompactFramesAsTheFullSurfaces
    COMMAND ${CMAKE_COMMAND} -DCDEM=$<TARGET_FILE:cdem_app>
            -DSCENE=${PROJECT_SOURCE_DIR}/data/scenes/tests/glyph_view.toml
            -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/app/paraview_check.py
            -DPARAVIEW_PYTHON=${CDEM_PARAVIEW_PYTHON}
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/app_paraview_view -P ${CMAKE_CURRENT_SOURCE_DIR}/app/paraview_view_test.cmake)
  set_tests_properties(App.ParaViewDrawsCompactFramesAsTheFullSurfaces PROPERTIES TIMEOUT 300
    SKIP_REGULAR_EXPRESSION "SKIPPED:")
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
