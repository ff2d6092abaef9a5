file(GLOB CDEM_APP_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(cdem_app ${CDEM_APP_SOURCES})
set_target_properties(cdem_app PROPERTIES OUTPUT_NAME cdem)
set_source_files_properties(view_command.cpp PROPERTIES
  COMPILE_DEFINITIONS "CDEM_PARAVIEW_PYTHON_DIR=\"${CDEM_PARAVIEW_PYTHON}\"")
target_link_libraries(cdem_app PRIVATE cdem cdem_io cdem_analysis cdem_validation CLI11::CLI11 fmt::fmt cdem_build_info cdem_warnings)
if(CDEM_MPI)
  target_link_libraries(cdem_app PRIVATE cdem_parallel)
  target_compile_definitions(cdem_app PRIVATE CDEM_HAVE_MPI)
endif()
# cdem analyze and cdem sweep run these scripts from beside the executable to draw their plots.
configure_file(plot_packing.py ${CMAKE_CURRENT_BINARY_DIR}/plot_packing.py COPYONLY)
configure_file(plot_sweep.py ${CMAKE_CURRENT_BINARY_DIR}/plot_sweep.py COPYONLY)

