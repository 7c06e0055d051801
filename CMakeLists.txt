cmake_minimum_required(VERSION 3.20)
project(lubdyn VERSION 0.1.0 DESCRIPTION "Dense suspensions under shear: lubrication and frictional contacts"
        LANGUAGES CXX)

# Tests, examples and benchmarks build by default only when lubdyn is the top-level project,
# so that add_subdirectory(lubdyn) in a user's project stays quiet.
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(LUBDYN_TOP_LEVEL ON)
else()
  set(LUBDYN_TOP_LEVEL OFF)
endif()

option(LUBDYN_BUILD_TESTS "Build the Catch2 tests" ${LUBDYN_TOP_LEVEL})
option(LUBDYN_BUILD_EXAMPLES "Build the example drivers" ${LUBDYN_TOP_LEVEL})
option(LUBDYN_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${LUBDYN_TOP_LEVEL})
option(LUBDYN_BUILD_PYTHON "Build the Python module lubdyn where pybind11 and Python are found (needs the examples)"
       ${LUBDYN_TOP_LEVEL})
option(LUBDYN_WITH_CHOLMOD "Build the CHOLMOD solver (SuiteSparse)" ON)
option(LUBDYN_WITH_PETSC "Build the PETSc AMG solver (lubdyn::petsc) when PETSc is found" ON)
option(LUBDYN_WERROR "Treat compiler warnings as errors" OFF)
option(LUBDYN_INSTALL "Generate the install target" ON)
set(LUBDYN_SANITIZE "" CACHE STRING "Sanitizers for the whole build, e.g. 'address,undefined'")
option(LUBDYN_FUZZ "Build the libFuzzer targets in fuzz/ (clang; see scripts/fuzz)" OFF)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)  # before any target names an install directory
include(LubdynWarnings)

if(LUBDYN_SANITIZE)
  add_compile_options(-fsanitize=${LUBDYN_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${LUBDYN_SANITIZE})
endif()
if(LUBDYN_FUZZ)
  # Coverage for the fuzzer and the sanitizers in everything the targets link, not only in them.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES AND LUBDYN_TOP_LEVEL)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)  # the assembly's threads and lubdyn::iterative's

# The header part: everything but the compiled solver and file I/O.
add_library(lubdyn INTERFACE)
add_library(lubdyn::lubdyn ALIAS lubdyn)
target_include_directories(lubdyn INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(lubdyn INTERFACE cxx_std_20)
target_link_libraries(lubdyn INTERFACE Eigen3::Eigen OpenMP::OpenMP_CXX)
# lubdyn threads what --threads names; Eigen's own OpenMP products stay off, as without OpenMP.
target_compile_definitions(lubdyn INTERFACE EIGEN_DONT_PARALLELIZE)

add_subdirectory(src)

if(LUBDYN_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
# The module loads into an uninstrumented interpreter: not in sanitizer or fuzzer builds.
if(LUBDYN_BUILD_PYTHON AND LUBDYN_BUILD_EXAMPLES AND LUBDYN_WITH_CHOLMOD AND NOT LUBDYN_SANITIZE AND NOT LUBDYN_FUZZ)
  add_subdirectory(python)
endif()
if(LUBDYN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LUBDYN_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(LUBDYN_FUZZ)
  if(NOT LUBDYN_BUILD_EXAMPLES)
    message(FATAL_ERROR "LUBDYN_FUZZ needs LUBDYN_BUILD_EXAMPLES (the option parser lives with lubdyn-shear)")
  endif()
  add_subdirectory(fuzz)
endif()
if(LUBDYN_INSTALL)
  include(LubdynInstall)
endif()
