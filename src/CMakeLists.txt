# The compiled parts, one library each: file I/O and (optionally) the CHOLMOD solver.
add_library(lubdyn_io io/config_file.cpp)
add_library(lubdyn::io ALIAS lubdyn_io)
set_target_properties(lubdyn_io PROPERTIES EXPORT_NAME io OUTPUT_NAME lubdyn_io POSITION_INDEPENDENT_CODE ON)
target_link_libraries(lubdyn_io PUBLIC lubdyn PRIVATE $<BUILD_INTERFACE:lubdyn_warnings>)
set(exported lubdyn lubdyn_io)

set(LUBDYN_EXPORTED_TARGETS ${exported} PARENT_SCOPE)
