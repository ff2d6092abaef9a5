# The Python module cdem: the extension cdem._core and the pure-Python package around it,
# together in one folder of the build tree, so that PYTHONPATH=<build>/python imports it
# without an install step.
set(CDEM_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/cdem)
# Relative to CMAKE_INSTALL_PREFIX (/usr/local by default), a folder Debian's python3 has
# on its path.
set(CDEM_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
  CACHE PATH "Where cmake --install puts the package cdem (relative to the prefix, or absolute)")

# NO_EXTRAS: no link-time optimisation, which only slows the build of a thin layer.
pybind11_add_module(cdem_python MODULE NO_EXTRAS cdem_module.cpp)
set_target_properties(cdem_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CDEM_PYTHON_PACKAGE_DIR})
target_link_libraries(cdem_python PRIVATE cdem cdem_io cdem_analysis cdem_warnings)

set(CDEM_PYTHON_SOURCES cdem/__init__.py cdem/__init__.pyi cdem/py.typed cdem/_toml.py)
foreach(f ${CDEM_PYTHON_SOURCES})
  configure_file(${f} ${PROJECT_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

install(TARGETS cdem_python LIBRARY DESTINATION ${CDEM_PYTHON_INSTALL_DIR}/cdem)
install(FILES ${CDEM_PYTHON_SOURCES} DESTINATION ${CDEM_PYTHON_INSTALL_DIR}/cdem)
