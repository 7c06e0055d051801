# The Python module `lubdyn` (pybind11-dev, python3-dev; numpy at run time): lubdyn-shear's run
# (examples/shear's driver library) from Python. It goes to <build>/python/lubdyn, so that
# PYTHONPATH=<build>/python imports it from the build tree, and installs into the Python path.
#
# The interpreter is Debian's /usr/bin/python3 where it exists, the one python3-numpy and
# python3-pytest are installed for (a pyenv or venv python3 first on PATH may have neither);
# -DPython_EXECUTABLE=... picks another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of lubdyn's module")
endif()
find_package(Python 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 QUIET CONFIG)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "lubdyn: no Python module (needs python3-dev and pybind11-dev; scripts/install-deps installs them)")
  return()
endif()

pybind11_add_module(lubdyn_python NO_EXTRAS module.cpp)  # no LTO: the same code as lubdyn-shear links
target_link_libraries(lubdyn_python PRIVATE lubdyn_shear_driver lubdyn_warnings)
set(LUBDYN_PYTHON_PACKAGE ${CMAKE_CURRENT_BINARY_DIR}/lubdyn)
set_target_properties(lubdyn_python PROPERTIES OUTPUT_NAME _lubdyn LIBRARY_OUTPUT_DIRECTORY ${LUBDYN_PYTHON_PACKAGE})
# The package's Python files beside the module in the build tree.
add_custom_command(TARGET lubdyn_python POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/lubdyn/__init__.py
                           ${LUBDYN_PYTHON_PACKAGE}/__init__.py)
message(STATUS "lubdyn: Python module for ${Python_EXECUTABLE} (${Python_VERSION})")

# Installed where the interpreter looks under the install prefix: lib/python3.X/dist-packages
# for Debian's (site-packages elsewhere).
if(Python_SITEARCH MATCHES "dist-packages")
  set(site dist-packages)
else()
  set(site site-packages)
endif()
set(LUBDYN_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${site}" CACHE PATH
    "Where the Python package lubdyn installs, relative to the install prefix")
install(TARGETS lubdyn_python LIBRARY DESTINATION ${LUBDYN_PYTHON_INSTALL_DIR}/lubdyn)
install(FILES lubdyn/__init__.py DESTINATION ${LUBDYN_PYTHON_INSTALL_DIR}/lubdyn)

set(LUBDYN_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
set(LUBDYN_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
