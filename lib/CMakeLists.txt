# Layers: geometry -> collision -> contact -> dynamics -> world -> io -> analysis.
# Only cdem/collision/bullet_*.cpp include Bullet headers.

# Pure geometry: support functions, hulls, mass properties, surface meshes.
file(GLOB CDEM_GEOMETRY_SOURCES CONFIGURE_DEPENDS cdem/geometry/*.cpp)
add_library(cdem_geometry STATIC ${CDEM_GEOMETRY_SOURCES})
target_include_directories(cdem_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdem_geometry PUBLIC Eigen3::Eigen PRIVATE cdem_warnings)

# The simulation library.
file(GLOB CDEM_CORE_SOURCES CONFIGURE_DEPENDS
  cdem/collision/*.cpp cdem/contact/*.cpp cdem/dynamics/*.cpp cdem/world/*.cpp)
add_library(cdem STATIC ${CDEM_CORE_SOURCES})
target_link_libraries(cdem PUBLIC cdem_geometry OpenMP::OpenMP_CXX
  PRIVATE cdem_bullet cdem_warnings)

# Scene files, meshes and ParaView output. Only this library links VTK.
file(GLOB CDEM_IO_SOURCES CONFIGURE_DEPENDS cdem/io/*.cpp)
add_library(cdem_io STATIC ${CDEM_IO_SOURCES})
target_link_libraries(cdem_io PUBLIC cdem
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt assimp::assimp
          VTK::CommonCore VTK::CommonDataModel VTK::IOXML cdem_warnings)

# Measurements on runs and packings: the stability suite, packing analysis.
file(GLOB CDEM_ANALYSIS_SOURCES CONFIGURE_DEPENDS cdem/analysis/*.cpp)
add_library(cdem_analysis STATIC ${CDEM_ANALYSIS_SOURCES})
target_link_libraries(cdem_analysis PUBLIC cdem cdem_io PRIVATE fmt::fmt cdem_warnings)

# build_info.h: the commit and build type, regenerated at every build (build_info.cmake).
set(CDEM_BUILD_INFO_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(cdem_build_info_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CDEM_BUILD_INFO_DIR}/build_info.h
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE} -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${CDEM_BUILD_INFO_DIR}/build_info.h
  VERBATIM)
add_library(cdem_build_info INTERFACE)
target_include_directories(cdem_build_info INTERFACE ${CDEM_BUILD_INFO_DIR})
add_dependencies(cdem_build_info cdem_build_info_header)
