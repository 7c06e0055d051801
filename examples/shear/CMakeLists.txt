# The command line on its own, so that the fuzz targets can drive it without a run.
add_library(lubdyn_shear_options STATIC options.cpp)
target_link_libraries(lubdyn_shear_options PUBLIC CLI11::CLI11 PRIVATE lubdyn_warnings)
target_include_directories(lubdyn_shear_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(lubdyn_shear_options PUBLIC cxx_std_20)

add_executable(lubdyn-shear main.cpp output.cpp run_3d_squeezetangential.cpp run_3d_squeezeonly.cpp
               run_2d_squeezetangential.cpp run_2d_squeezeonly.cpp run_3d_nolubrication.cpp run_2d_nolubrication.cpp)
target_link_libraries(lubdyn-shear PRIVATE lubdyn_shear_options lubdyn::lubdyn lubdyn::io lubdyn::cholmod lubdyn::iterative lubdyn_warnings)
if(TARGET lubdyn::petsc)
  target_link_libraries(lubdyn-shear PRIVATE lubdyn::petsc)
endif()
install(TARGETS lubdyn-shear RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
