# The compiled parts, one library each: file I/O, the iterative solver and (optionally) the
# CHOLMOD solver.
add_library(lubdyn_io io/config_file.cpp io/gsd_file.cpp)
add_library(lubdyn::io ALIAS lubdyn_io)
set_target_properties(lubdyn_io PROPERTIES EXPORT_NAME io OUTPUT_NAME lubdyn_io POSITION_INDEPENDENT_CODE ON)
target_link_libraries(lubdyn_io PUBLIC lubdyn PRIVATE $<BUILD_INTERFACE:lubdyn_warnings>)
set(exported lubdyn lubdyn_io)

add_library(lubdyn_iterative solver/conjugate_gradient.cpp)
add_library(lubdyn::iterative ALIAS lubdyn_iterative)
set_target_properties(lubdyn_iterative PROPERTIES EXPORT_NAME iterative OUTPUT_NAME lubdyn_iterative
                      POSITION_INDEPENDENT_CODE ON)
target_link_libraries(lubdyn_iterative PUBLIC lubdyn PRIVATE OpenMP::OpenMP_CXX $<BUILD_INTERFACE:lubdyn_warnings>)
list(APPEND exported lubdyn_iterative)

if(LUBDYN_WITH_CHOLMOD)
  find_package(CHOLMOD REQUIRED)
  add_library(lubdyn_cholmod solver/cholmod_solver.cpp)
  add_library(lubdyn::cholmod ALIAS lubdyn_cholmod)
  set_target_properties(lubdyn_cholmod PROPERTIES EXPORT_NAME cholmod OUTPUT_NAME lubdyn_cholmod
                        POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(lubdyn_cholmod PUBLIC lubdyn
                        PRIVATE CHOLMOD::CHOLMOD OpenMP::OpenMP_CXX ${CMAKE_DL_LIBS} $<BUILD_INTERFACE:lubdyn_warnings>)
  target_compile_definitions(lubdyn_cholmod INTERFACE LUBDYN_HAVE_CHOLMOD=1)
  list(APPEND exported lubdyn_cholmod)
endif()

# PETSc's algebraic multigrid (libpetsc-real-dev), optional like MPI: built when found.
if(LUBDYN_WITH_PETSC)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(PETSC QUIET IMPORTED_TARGET GLOBAL PETSc)
  endif()
  if(PETSC_FOUND)  # Debian's PETSc.pc leaves out MPI's headers and libraries
    set(MPI_CXX_SKIP_MPICXX ON)
    find_package(MPI QUIET COMPONENTS CXX)
    if(MPI_CXX_FOUND)
      set_target_properties(MPI::MPI_CXX PROPERTIES IMPORTED_GLOBAL TRUE)
    else()
      set(PETSC_FOUND FALSE)
    endif()
  endif()
endif()
if(PETSC_FOUND)
  add_library(lubdyn_petsc solver/petsc_amg.cpp)
  add_library(lubdyn::petsc ALIAS lubdyn_petsc)
  set_target_properties(lubdyn_petsc PROPERTIES EXPORT_NAME petsc OUTPUT_NAME lubdyn_petsc POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(lubdyn_petsc PUBLIC lubdyn lubdyn_iterative PRIVATE PkgConfig::PETSC MPI::MPI_CXX $<BUILD_INTERFACE:lubdyn_warnings>)
  target_compile_definitions(lubdyn_petsc INTERFACE LUBDYN_HAVE_PETSC=1)
  list(APPEND exported lubdyn_petsc)
  message(STATUS "lubdyn: with PETSc ${PETSC_VERSION} (lubdyn::petsc, --solver amg)")
else()
  message(STATUS "lubdyn: without PETSc (libpetsc-real-dev): no lubdyn::petsc, no --solver amg")
endif()

set(LUBDYN_HAVE_PETSC ${PETSC_FOUND} PARENT_SCOPE)
set(LUBDYN_EXPORTED_TARGETS ${exported} PARENT_SCOPE)
