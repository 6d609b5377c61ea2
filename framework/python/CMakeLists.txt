# The Python package `sensorflow`: the runtime in process (pybind11, Debian's pybind11-dev). Built
# into <build>/python/sensorflow, importable from there (PYTHONPATH=<build>/python), and installed
# into SENSORFLOW_INSTALL_PYTHONDIR; it finds the plugins by one path relative to itself in both.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter: python3-numpy and python3-pybind11 install there, and another python3
  # first on PATH would build a module that interpreter cannot import.
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 2.10 CONFIG QUIET)
if(Python_FOUND AND pybind11_FOUND)
  set(python_default ON)
else()
  set(python_default OFF)
endif()
option(SENSORFLOW_PYTHON "Build the Python module (needs Python 3 headers and pybind11)"
       ${python_default})
if(NOT SENSORFLOW_PYTHON)
  return()
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(SENSORFLOW_INSTALL_PYTHONDIR lib/python3/dist-packages CACHE STRING
  "Folder (relative to the install prefix) the Python package is installed into")
# For the tests (tests/python), which run the package with the interpreter it was built for.
set(SENSORFLOW_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "")
set(package_dir ${CMAKE_BINARY_DIR}/python/sensorflow)

pybind11_add_module(sensorflow_python MODULE NO_EXTRAS
  module.cpp array_io.cpp array_graph.cpp spec_dict.cpp python_block.cpp)
set_target_properties(sensorflow_python PROPERTIES
  OUTPUT_NAME _sensorflow
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(sensorflow_python PRIVATE sensorflow::runtime)
sensorflow_strict_warnings(sensorflow_python)

# The pure-Python files are copied at build time, so an edit is picked up by the next build.
set(package_files __init__.py __init__.pyi py.typed)
foreach(f ${package_files})
  configure_file(sensorflow/${f} ${package_dir}/${f} COPYONLY)
endforeach()
file(RELATIVE_PATH PLUGIN_DIR ${package_dir} ${SENSORFLOW_BUILD_PLUGIN_DIR})
configure_file(sensorflow/_paths.py.in ${package_dir}/_paths.py @ONLY)
file(RELATIVE_PATH PLUGIN_DIR
  ${CMAKE_INSTALL_PREFIX}/${SENSORFLOW_INSTALL_PYTHONDIR}/sensorflow
  ${CMAKE_INSTALL_PREFIX}/${SENSORFLOW_INSTALL_PLUGIN_DIR})
configure_file(sensorflow/_paths.py.in ${CMAKE_CURRENT_BINARY_DIR}/installed/_paths.py @ONLY)

install(TARGETS sensorflow_python LIBRARY DESTINATION ${SENSORFLOW_INSTALL_PYTHONDIR}/sensorflow)
list(TRANSFORM package_files PREPEND sensorflow/)
install(FILES ${package_files} ${CMAKE_CURRENT_BINARY_DIR}/installed/_paths.py
  DESTINATION ${SENSORFLOW_INSTALL_PYTHONDIR}/sensorflow)
