# cdem_peer_bullet: Bullet's rigid-body solver on a cdem packing (rigid_cubes.cpp; see
# ../README.md). Builds inside cdem's tree (add_subdirectory) or on its own:
#   cmake -S bench/peers/bullet -B <dir> && cmake --build <dir>
cmake_minimum_required(VERSION 3.25)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(cdem_peer_bullet LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
endif()

# Debian's libbullet-dev ships both precisions; bullet-float64.pc gives the double one
# (BT_USE_DOUBLE_PRECISION and the -float64 libraries), which must go together.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CDEM_PEER_BULLET REQUIRED bullet-float64)
set(_cdem_peer_bullet_libs)
foreach(_lib BulletDynamics BulletCollision LinearMath)
  find_library(CDEM_PEER_${_lib} NAMES ${_lib}-float64 HINTS ${CDEM_PEER_BULLET_LIBRARY_DIRS} REQUIRED)
  list(APPEND _cdem_peer_bullet_libs ${CDEM_PEER_${_lib}})
endforeach()
# The packing's TOML (Debian's libtomlplusplus-dev); inside cdem's tree already found.
find_package(tomlplusplus REQUIRED)

add_executable(cdem_peer_bullet rigid_cubes.cpp)
target_include_directories(cdem_peer_bullet SYSTEM PRIVATE ${CDEM_PEER_BULLET_INCLUDE_DIRS})
# cdem's header-only string escaping, so that the packing it writes reads as cdem's own.
target_include_directories(cdem_peer_bullet PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../../lib)
target_compile_options(cdem_peer_bullet PRIVATE ${CDEM_PEER_BULLET_CFLAGS_OTHER}
                       -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(cdem_peer_bullet PRIVATE ${_cdem_peer_bullet_libs} tomlplusplus::tomlplusplus)
# Inside cdem's tree: its stricter warning set as well.
if(TARGET cdem_warnings)
  target_link_libraries(cdem_peer_bullet PRIVATE cdem_warnings)
endif()
