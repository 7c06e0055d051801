add_executable(lubdyn-neighbors main.cpp)
target_link_libraries(lubdyn-neighbors PRIVATE lubdyn::lubdyn lubdyn::io CLI11::CLI11 lubdyn_warnings)
