# Two consumer projects, configured and built by CTest: one finds the package installed into a
# temporary prefix, one adds the source tree with add_subdirectory.
set(consumer_prefix ${CMAKE_CURRENT_BINARY_DIR}/consumer/prefix)
# A sanitized lubdyn needs the sanitizer runtimes in the consumer's link too.
set(consumer_flags -DCMAKE_BUILD_TYPE=Release)
if(LUBDYN_SANITIZE)
  list(APPEND consumer_flags "-DCMAKE_CXX_FLAGS=-fsanitize=${LUBDYN_SANITIZE}"
       "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${LUBDYN_SANITIZE}")
endif()
add_test(NAME consumer_install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${consumer_prefix})
set_tests_properties(consumer_install PROPERTIES FIXTURES_SETUP lubdyn_installed)

add_test(NAME consumer_find_package
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
          ${CMAKE_CURRENT_SOURCE_DIR}/consumer/find_package ${CMAKE_CURRENT_BINARY_DIR}/consumer/find_package
          --build-generator ${CMAKE_GENERATOR}
          --build-options -DCMAKE_PREFIX_PATH=${consumer_prefix} ${consumer_flags}
          --test-command consumer)
set_tests_properties(consumer_find_package PROPERTIES FIXTURES_REQUIRED lubdyn_installed)

add_test(NAME consumer_add_subdirectory
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
          ${CMAKE_CURRENT_SOURCE_DIR}/consumer/add_subdirectory ${CMAKE_CURRENT_BINARY_DIR}/consumer/add_subdirectory
          --build-generator ${CMAKE_GENERATOR}
          --build-options -DLUBDYN_SOURCE_DIR=${PROJECT_SOURCE_DIR} ${consumer_flags}
          --test-command consumer)
