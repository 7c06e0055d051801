add_executable(lubdyn-convergence main.cpp)
target_link_libraries(lubdyn-convergence PRIVATE lubdyn::lubdyn lubdyn::cholmod lubdyn_warnings)
