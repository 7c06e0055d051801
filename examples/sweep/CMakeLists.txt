# lubdyn-sweep: needs toml++ (libtomlplusplus-dev); MPI (libopenmpi-dev) is optional.
find_package(tomlplusplus QUIET)
if(NOT tomlplusplus_FOUND)
  message(STATUS "lubdyn-sweep: not built (toml++ not found; scripts/install-deps installs libtomlplusplus-dev)")
  return()
endif()
add_executable(lubdyn-sweep main.cpp sweep_file.cpp task.cpp collect.cpp)
target_link_libraries(lubdyn-sweep PRIVATE lubdyn_shear_options lubdyn::lubdyn lubdyn::io tomlplusplus::tomlplusplus
                      lubdyn_warnings)
option(LUBDYN_SWEEP_MPI "Build lubdyn-sweep with MPI when it is found" ON)
if(LUBDYN_SWEEP_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # MPI's C interface from C++, without the deprecated C++ bindings
  find_package(MPI QUIET COMPONENTS CXX)
endif()
if(MPI_CXX_FOUND)
  target_link_libraries(lubdyn-sweep PRIVATE MPI::MPI_CXX)
  target_compile_definitions(lubdyn-sweep PRIVATE LUBDYN_SWEEP_MPI)
  set_property(GLOBAL PROPERTY LUBDYN_SWEEP_MPIEXEC "${MPIEXEC_EXECUTABLE}")  # for the ctest
  message(STATUS "lubdyn-sweep: with MPI (${MPI_CXX_LIBRARIES})")
else()
  message(STATUS "lubdyn-sweep: without MPI (tasks run one after another)")
endif()
install(TARGETS lubdyn-sweep RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
