add_executable(lubdyn-shear main.cpp output.cpp run_3d_squeezetangential.cpp run_3d_squeezeonly.cpp
               run_2d_squeezetangential.cpp run_2d_squeezeonly.cpp)
target_link_libraries(lubdyn-shear PRIVATE lubdyn::lubdyn lubdyn::io lubdyn::cholmod CLI11::CLI11 lubdyn_warnings)
install(TARGETS lubdyn-shear RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
