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
if(CDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CDEM_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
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
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)

# Only these two Bullet libraries may be linked by the library.
add_library(cdem_bullet INTERFACE)
target_compile_definitions(cdem_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
target_include_directories(cdem_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIRS})
target_link_directories(cdem_bullet INTERFACE ${BULLET_LIBRARY_DIRS})
target_link_libraries(cdem_bullet INTERFACE BulletCollision-float64 LinearMath-float64)

add_subdirectory(lib)
if(CDEM_BUILD_APP)
  add_subdirectory(app)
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
