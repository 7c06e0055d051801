# Every public header compiles on its own: one generated translation unit per header (each
# includes its header twice, which also checks the include guard), plus two units that both
# include the umbrella header and are linked together (no multiply defined symbols).
file(GLOB_RECURSE lubdyn_public_headers RELATIVE ${PROJECT_SOURCE_DIR}/include
     CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/lubdyn/*.hpp)
set(header_units "")
foreach(header IN LISTS lubdyn_public_headers)
  string(MAKE_C_IDENTIFIER ${header} id)
  set(unit ${CMAKE_CURRENT_BINARY_DIR}/header_units/${id}.cpp)
  file(CONFIGURE OUTPUT ${unit} CONTENT "#include <${header}>\n#include <${header}>\n")
  list(APPEND header_units ${unit})
endforeach()
foreach(k 1 2)
  set(unit ${CMAKE_CURRENT_BINARY_DIR}/header_units/umbrella_${k}.cpp)
  file(CONFIGURE OUTPUT ${unit} CONTENT "#include <lubdyn/lubdyn.hpp>\nint umbrella_${k}() { return ${k}; }\n")
  list(APPEND header_units ${unit})
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/header_units/main.cpp
     CONTENT "int umbrella_1();\nint umbrella_2();\nint main() { return umbrella_1() + umbrella_2() == 3 ? 0 : 1; }\n")
add_executable(header_check ${header_units} ${CMAKE_CURRENT_BINARY_DIR}/header_units/main.cpp)
target_link_libraries(header_check PRIVATE lubdyn::lubdyn lubdyn_warnings)
add_test(NAME header_check COMMAND header_check)
