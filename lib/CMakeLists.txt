# Layers, one target each, linked one way:
#   geometry, contact, dynamics -> collision -> world (cdem) -> io -> analysis
# and parallel (the world's processes over MPI, beside io),
# and validation (the narrow phase against exact answers and Bullet's own pipeline, and the
# statics suite; beside analysis), which only the app and the tests link. Only
# cdem/collision/bullet_*.cpp and cdem/validation/bullet_*.cpp include Bullet headers.

# Pure geometry: support functions, hulls, mass properties, surface meshes.
file(GLOB CDEM_GEOMETRY_SOURCES CONFIGURE_DEPENDS cdem/geometry/*.cpp)
add_library(cdem_geometry STATIC ${CDEM_GEOMETRY_SOURCES})
target_include_directories(cdem_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdem_geometry PUBLIC Eigen3::Eigen PRIVATE cdem_warnings)

# One contact as the force stage sees it, the force law, and the store of lasting contacts.
file(GLOB CDEM_CONTACT_SOURCES CONFIGURE_DEPENDS cdem/contact/*.cpp)
add_library(cdem_contact STATIC ${CDEM_CONTACT_SOURCES})
target_include_directories(cdem_contact PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdem_contact PUBLIC Eigen3::Eigen PRIVATE cdem_warnings)

# The particle store and the integrator.
file(GLOB CDEM_DYNAMICS_SOURCES CONFIGURE_DEPENDS cdem/dynamics/*.cpp)
add_library(cdem_dynamics STATIC ${CDEM_DYNAMICS_SOURCES})
target_include_directories(cdem_dynamics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cdem_dynamics PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE cdem_warnings)

# Broad and narrow phase, walls, contact points: Bullet stays behind this library.
file(GLOB CDEM_COLLISION_SOURCES CONFIGURE_DEPENDS cdem/collision/*.cpp)
add_library(cdem_collision STATIC ${CDEM_COLLISION_SOURCES})
target_link_libraries(cdem_collision PUBLIC cdem_geometry cdem_contact OpenMP::OpenMP_CXX
  PRIVATE cdem_bullet cdem_warnings)

# The simulation: the scene compiled into a world, insertion, the step.
file(GLOB CDEM_WORLD_SOURCES CONFIGURE_DEPENDS cdem/world/*.cpp)
add_library(cdem STATIC ${CDEM_WORLD_SOURCES})
target_link_libraries(cdem PUBLIC cdem_collision cdem_dynamics cdem_contact cdem_geometry
  OpenMP::OpenMP_CXX PRIVATE fmt::fmt cdem_warnings)


# The processes of one run over MPI, as the world's Communicator: only the app links it, so
# the world, the tests of one process and the Python module need no MPI.
if(CDEM_MPI)
  add_library(cdem_parallel STATIC cdem/parallel/mpi_communicator.cpp)
  target_include_directories(cdem_parallel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(cdem_parallel PUBLIC cdem PRIVATE MPI::MPI_CXX cdem_warnings)
endif()

# Scene files, meshes and ParaView output. Only this library links VTK.
file(GLOB CDEM_IO_SOURCES CONFIGURE_DEPENDS cdem/io/*.cpp)
# The ParaView script a run writes beside compact frames stays a Python file of its own;
# configure_file puts its text into a C++ string.
file(READ cdem/io/paraview_view.py CDEM_VIEW_SCRIPT)
configure_file(cdem/io/paraview_view_script.cpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/generated/paraview_view_script.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS cdem/io/paraview_view.py)
add_library(cdem_io STATIC ${CDEM_IO_SOURCES}
  ${CMAKE_CURRENT_BINARY_DIR}/generated/paraview_view_script.cpp)
target_link_libraries(cdem_io PUBLIC cdem nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt assimp::assimp
          VTK::CommonCore VTK::CommonDataModel VTK::IOXML cdem_warnings)

# Measurements on packings: solid fraction, profiles, order, coordination, contact fabric.
file(GLOB CDEM_ANALYSIS_SOURCES CONFIGURE_DEPENDS cdem/analysis/*.cpp)
add_library(cdem_analysis STATIC ${CDEM_ANALYSIS_SOURCES})
target_link_libraries(cdem_analysis PUBLIC cdem cdem_io PRIVATE fmt::fmt cdem_warnings)

# The narrow phase checked against exact answers and Bullet's own pipeline, and the statics
# suite: scenes with the answer rigid statics or Coulomb friction gives.
file(GLOB CDEM_VALIDATION_SOURCES CONFIGURE_DEPENDS cdem/validation/*.cpp)
add_library(cdem_validation STATIC ${CDEM_VALIDATION_SOURCES})
target_link_libraries(cdem_validation PUBLIC cdem cdem_io PRIVATE cdem_bullet fmt::fmt cdem_warnings)

# build_info.h: the commit and build type, regenerated at every build (build_info.cmake).
set(CDEM_BUILD_INFO_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(cdem_build_info_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CDEM_BUILD_INFO_DIR}/build_info.h
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE} -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${CDEM_BUILD_INFO_DIR}/build_info.h
  VERBATIM)
add_library(cdem_build_info INTERFACE)
target_include_directories(cdem_build_info INTERFACE ${CDEM_BUILD_INFO_DIR})
add_dependencies(cdem_build_info cdem_build_info_header)
