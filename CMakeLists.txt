cmake_minimum_required(VERSION 3.25)
project(convex-dem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CDEM_WERROR "Treat compiler warnings as errors" OFF)
option(CDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CDEM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CDEM_BUILD_BENCH "Build the Google Benchmark kernels" ON)
option(CDEM_BUILD_APP "Build the cdem command" ON)
option(CDEM_FUZZ "Build the libFuzzer targets (clang; see tests/fuzz)" OFF)

# Warnings for our own targets only; third-party headers come in as SYSTEM.
add_library(cdem_warnings INTERFACE)
target_compile_options(cdem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wconversion
  -Wno-sign-conversion)
if(CDEM_WERROR)
  target_compile_options(cdem_warnings INTERFACE -Werror)
endif()
# Results must not depend on the compiler's choice to fuse multiply-adds (it does with
# -march=native): a seed and a scene give the same bits with GCC and Clang.
add_compile_options(-ffp-contract=off)

if(CDEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# The library's own invariants (CDEM_ASSERT, cdem/common.h) are checked in debug and
# sanitizer builds; a release build, whose speed is measured, leaves them out.
if(CDEM_SANITIZE OR CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_compile_definitions(CDEM_CHECKS)
endif()
if(CDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CDEM_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The Python module (app/python) needs pybind11 and an interpreter with numpy: Debian's,
# since python3-numpy installs for it, while a python3 earlier on PATH (pyenv, a virtual
# environment) may lack it.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(pybind11_FOUND AND NOT CDEM_FUZZ)
  set(cdem_python_default ON)
else()
  set(cdem_python_default OFF)
endif()
option(CDEM_BUILD_PYTHON "Build the Python module cdem (pybind11)" ${cdem_python_default})
if(CDEM_BUILD_PYTHON AND NOT pybind11_FOUND)
  message(FATAL_ERROR "CDEM_BUILD_PYTHON needs pybind11 and Python 3 with numpy "
                      "(Debian: pybind11-dev python3-dev python3-numpy)")
elseif(NOT CDEM_BUILD_PYTHON AND NOT pybind11_FOUND AND NOT CDEM_FUZZ)
  message(STATUS "Python module skipped: pybind11 or Python 3 with numpy not found "
                 "(Debian: pybind11-dev python3-dev python3-numpy; make deps installs them)")
endif()
if(CDEM_BUILD_PYTHON)
  # The extension links the static libraries. -fno-semantic-interposition: nothing
  # interposes their functions, so -fPIC need not stop GCC from inlining them.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

find_package(PkgConfig REQUIRED)
# Debian ships Bullet in both precisions. Only the float64 libraries with
# BT_USE_DOUBLE_PRECISION are consistent; FindBullet finds only float.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(assimp REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
# One run over several processes (mpirun, srun): Debian's Open MPI, when it is installed
# (make deps installs it). Without it cdem is built for one process, as with it and no mpirun.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND AND NOT CDEM_FUZZ)
  set(cdem_mpi_default ON)
else()
  set(cdem_mpi_default OFF)
endif()
option(CDEM_MPI "Build cdem run for several processes (Open MPI)" ${cdem_mpi_default})
if(CDEM_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "CDEM_MPI needs MPI (Debian: libopenmpi-dev openmpi-bin)")
elseif(NOT CDEM_MPI AND NOT CDEM_FUZZ)
  message(STATUS "MPI skipped: cdem runs on one process (Debian: libopenmpi-dev openmpi-bin)")
endif()

# Only these two Bullet libraries may be linked by the library.
add_library(cdem_bullet INTERFACE)
target_compile_definitions(cdem_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
target_include_directories(cdem_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIRS})
target_link_directories(cdem_bullet INTERFACE ${BULLET_LIBRARY_DIRS})
target_link_libraries(cdem_bullet INTERFACE BulletCollision-float64 LinearMath-float64)

# ParaView's Python modules for pvbatch and `cdem view` (make deps unpacks Debian's
# python3-paraview there: it conflicts with python3-vtk9, which libvtk9-dev needs).
set(CDEM_PARAVIEW_PYTHON "${PROJECT_SOURCE_DIR}/build/paraview-python/usr/lib/python3/dist-packages"
  CACHE PATH "ParaView's Python modules for pvbatch and cdem view")
add_subdirectory(lib)
if(CDEM_BUILD_APP)
  add_subdirectory(app)
endif()
if(CDEM_BUILD_PYTHON)
  add_subdirectory(app/python)
endif()
if(CDEM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(CDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CDEM_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
