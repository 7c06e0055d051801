find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(lubdyn_catch_main STATIC support/catch_main.cpp)
target_link_libraries(lubdyn_catch_main PUBLIC Catch2::Catch2)

# Under the sanitizers, LeakSanitizer leaves out what MPI keeps until exit (support/lsan.supp).
# Full stack unwinding on malloc lets the suppressions see through MPI's libraries.
set(lubdyn_test_environment "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/support/lsan.supp:print_suppressions=0:fast_unwind_on_malloc=0")

# A few test executables, each grouping the tests of several headers, to keep the build short.
function(lubdyn_test_executable name)
  cmake_parse_arguments(T "MPI" "" "SOURCES;LIBS" ${ARGN})
  set(lubdyn_discover_properties "")
  if(LUBDYN_SANITIZE AND T_MPI)  # a test that starts MPI: LeakSanitizer as above
    set(lubdyn_discover_properties PROPERTIES ENVIRONMENT "${lubdyn_test_environment}")
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE lubdyn_catch_main lubdyn_warnings ${T_LIBS})
  catch_discover_tests(${name} TEST_PREFIX "${name}: " ${lubdyn_discover_properties})
endfunction()

lubdyn_test_executable(test_foundation
  SOURCES box/test_lees_edwards_box.cpp neighbors/test_pair_list.cpp
          init/test_random_bidisperse.cpp io/test_config_file.cpp io/test_gsd_file.cpp
  LIBS lubdyn::lubdyn lubdyn::io)

include(header_check.cmake)
include(consumer/consumers.cmake)

# The physics tests compare against CHOLMOD and use it; a build without SuiteSparse runs the rest.
if(TARGET lubdyn::cholmod)
  lubdyn_test_executable(test_hydro
    SOURCES hydro/test_lubrication.cpp hydro/test_pair_operators.cpp hydro/test_assembly.cpp
            solver/test_velocity_solver.cpp solver/test_reused_factorization.cpp solver/test_conjugate_gradient.cpp
    LIBS lubdyn::lubdyn lubdyn::cholmod lubdyn::iterative)
  if(TARGET lubdyn::petsc)  # the optional AMG path, tested when it is built
    lubdyn_test_executable(test_petsc MPI
      SOURCES solver/test_petsc_amg.cpp
      LIBS lubdyn::lubdyn lubdyn::cholmod lubdyn::iterative lubdyn::petsc)
  endif()

  lubdyn_test_executable(test_dynamics
    SOURCES contact/test_contact_law.cpp integrate/test_integrators.cpp integrate/test_implicit_contacts.cpp
            integrate/test_thickening.cpp integrate/test_reversal.cpp
    LIBS lubdyn::lubdyn lubdyn::cholmod lubdyn::io)


  lubdyn_test_executable(test_stress
    SOURCES stress/test_stress.cpp stress/test_averaging.cpp stress/test_oscillation.cpp
    LIBS lubdyn::lubdyn lubdyn::cholmod)
endif()

# A policy that breaks its concept fails to compile, with a message that names the concept.
add_executable(bad_contact_law EXCLUDE_FROM_ALL compile_fail/bad_contact_law.cpp)
target_link_libraries(bad_contact_law PRIVATE lubdyn::lubdyn)
add_test(NAME compile_fail_contact_law
  COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target bad_contact_law)
set_tests_properties(compile_fail_contact_law PROPERTIES PASS_REGULAR_EXPRESSION "ContactLaw")

if(TARGET lubdyn-shear)
  if(TARGET lubdyn::petsc)
    set(with_petsc ON)
  else()
    set(with_petsc OFF)
  endif()
  add_test(NAME shear_cli COMMAND ${CMAKE_COMMAND} -DSHEAR=$<TARGET_FILE:lubdyn-shear> -DPETSC=${with_petsc}
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/shear_cli -P ${CMAKE_CURRENT_SOURCE_DIR}/drivers/shear_cli.cmake)
  if(LUBDYN_SANITIZE)
    set_tests_properties(shear_cli PROPERTIES ENVIRONMENT "${lubdyn_test_environment}")
  endif()
endif()


if(TARGET lubdyn-shear)
  add_test(NAME shear_restart
           COMMAND ${PROJECT_SOURCE_DIR}/tests/drivers/check_restart.py $<TARGET_FILE:lubdyn-shear>
                   ${CMAKE_CURRENT_BINARY_DIR}/shear_restart ${PROJECT_SOURCE_DIR}/scripts/reversal-transient)
endif()

if(TARGET lubdyn-shear)
  add_test(NAME shear_histories
           COMMAND ${PROJECT_SOURCE_DIR}/tests/drivers/check_histories.py $<TARGET_FILE:lubdyn-shear>
                   ${CMAKE_CURRENT_BINARY_DIR}/shear_histories ${PROJECT_SOURCE_DIR}/scripts/lissajous)
endif()

if(TARGET lubdyn-shear)
  # A few cases of each kind of the stability matrix (benchmarks/stability), 0.02 strain each.
  add_test(NAME stability_quick
           COMMAND ${PROJECT_SOURCE_DIR}/benchmarks/stability/stability_matrix.py $<TARGET_FILE:lubdyn-shear>
                   ${CMAKE_CURRENT_BINARY_DIR}/stability_quick --quick)
  set_tests_properties(stability_quick PROPERTIES LABELS stability)
endif()

if(TARGET lubdyn-fit)
  add_test(NAME ensemble_fit COMMAND ${CMAKE_COMMAND} -DENSEMBLE=${PROJECT_SOURCE_DIR}/scripts/lubdyn-ensemble
           -DFIT=$<TARGET_FILE:lubdyn-fit> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/ensemble_fit
           -P ${CMAKE_CURRENT_SOURCE_DIR}/drivers/ensemble_fit.cmake)
endif()

if(TARGET lubdyn-shear)
  add_test(NAME precision_tool
           COMMAND ${PROJECT_SOURCE_DIR}/tests/drivers/check_precision.py
                   ${PROJECT_BINARY_DIR}/examples/precision/lubdyn-precision ${CMAKE_CURRENT_BINARY_DIR}/precision)
endif()

if(TARGET lubdyn-shear)
  # Trajectories against python3-gsd's reader (scripts/install-deps installs it), and the movie script.
  add_executable(trajectory_probe drivers/trajectory_probe.cpp)
  target_link_libraries(trajectory_probe PRIVATE lubdyn::lubdyn lubdyn::io lubdyn::cholmod lubdyn_warnings)
  add_test(NAME trajectory
           COMMAND ${PROJECT_SOURCE_DIR}/tests/drivers/check_trajectory.py $<TARGET_FILE:trajectory_probe>
                   $<TARGET_FILE:lubdyn-shear> ${PROJECT_SOURCE_DIR}/scripts/movie ${CMAKE_CURRENT_BINARY_DIR}/trajectory)
endif()

if(TARGET lubdyn-shear)
  add_test(NAME step_error_tool
           COMMAND ${PROJECT_SOURCE_DIR}/tests/drivers/check_step_error.py $<TARGET_FILE:lubdyn-shear>
                   ${PROJECT_BINARY_DIR}/examples/precision/lubdyn-step-error ${CMAKE_CURRENT_BINARY_DIR}/step_error)
endif()

if(TARGET lubdyn-shear)
  add_test(NAME contact_step_existence
           COMMAND ${PROJECT_SOURCE_DIR}/tests/drivers/check_contact_step.py $<TARGET_FILE:lubdyn-shear>
                   $<TARGET_FILE:lubdyn-contact-step-dump> ${PROJECT_BINARY_DIR}/examples/precision/lubdyn-contact-step-existence
                   ${CMAKE_CURRENT_BINARY_DIR}/contact_step)
endif()

if(TARGET lubdyn-sweep)
  get_property(sweep_mpiexec GLOBAL PROPERTY LUBDYN_SWEEP_MPIEXEC)
  add_test(NAME sweep
           COMMAND ${PROJECT_SOURCE_DIR}/tests/drivers/check_sweep.py $<TARGET_FILE:lubdyn-sweep>
                   ${CMAKE_CURRENT_BINARY_DIR}/sweep "${sweep_mpiexec}" ${PROJECT_SOURCE_DIR}/scripts/paper-figures)
endif()

if(TARGET lubdyn_python)
  # The Python module with pytest (python3-pytest), against lubdyn-shear of the same build.
  add_test(NAME python COMMAND ${LUBDYN_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${LUBDYN_PYTHON_DIR};LUBDYN_SHEAR=$<TARGET_FILE:lubdyn-shear>"
                       TIMEOUT 600)
endif()
