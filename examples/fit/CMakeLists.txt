add_executable(lubdyn-fit main.cpp)
target_link_libraries(lubdyn-fit PRIVATE lubdyn::lubdyn CLI11::CLI11 lubdyn_warnings)
install(TARGETS lubdyn-fit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/lubdyn-ensemble DESTINATION ${CMAKE_INSTALL_BINDIR})
