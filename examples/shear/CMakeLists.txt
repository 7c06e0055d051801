# The command line on its own, so that the fuzz targets can drive it without a run.
add_library(lubdyn_shear_options STATIC options.cpp protocol.cpp)
target_link_libraries(lubdyn_shear_options PUBLIC CLI11::CLI11 PRIVATE lubdyn_warnings)
# --protocol files are TOML (toml++, libtomlplusplus-dev); without it the option says so.
find_package(tomlplusplus QUIET)
if(tomlplusplus_FOUND)
  target_link_libraries(lubdyn_shear_options PRIVATE tomlplusplus::tomlplusplus)
  target_compile_definitions(lubdyn_shear_options PRIVATE LUBDYN_SHEAR_TOML)
endif()
target_include_directories(lubdyn_shear_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(lubdyn_shear_options PUBLIC cxx_std_20)

# The run (driver.hpp) with its compiled variants, which build in parallel: lubdyn-shear's and
# the Python module's (position-independent, to link into it).
add_library(lubdyn_shear_driver STATIC driver.cpp output.cpp run_3d_squeezetangential.cpp run_3d_squeezeonly.cpp
            run_2d_squeezetangential.cpp run_2d_squeezeonly.cpp run_3d_nolubrication.cpp run_2d_nolubrication.cpp)
target_link_libraries(lubdyn_shear_driver PUBLIC lubdyn_shear_options lubdyn::lubdyn lubdyn::io lubdyn::cholmod lubdyn::iterative
                      PRIVATE lubdyn_warnings)
if(TARGET lubdyn::petsc)
  target_link_libraries(lubdyn_shear_driver PUBLIC lubdyn::petsc)
endif()
set_target_properties(lubdyn_shear_options lubdyn_shear_driver PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(lubdyn-shear main.cpp)
target_link_libraries(lubdyn-shear PRIVATE lubdyn_shear_driver lubdyn_warnings)
install(TARGETS lubdyn-shear RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
