# lubdyn-precision and lubdyn-step-error drive lubdyn-shear: copied beside the build's shear/ folder, installed
# beside lubdyn-shear.
foreach(script lubdyn-precision lubdyn-step-error plot_work_precision.py)
  configure_file(${script} ${CMAKE_CURRENT_BINARY_DIR}/${script} COPYONLY)
  install(PROGRAMS ${script} DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

add_executable(lubdyn-velocity-tolerance velocity_tolerance.cpp)
target_link_libraries(lubdyn-velocity-tolerance PRIVATE lubdyn::lubdyn lubdyn::io lubdyn::cholmod CLI11::CLI11 lubdyn_warnings)

# Issue 36's test of whether a consistent contact step exists: the dump and its analysis (build tree only, as
# lubdyn-velocity-tolerance).
configure_file(lubdyn-contact-step-existence ${CMAKE_CURRENT_BINARY_DIR}/lubdyn-contact-step-existence COPYONLY)
add_executable(lubdyn-contact-step-dump contact_step_dump.cpp)
target_link_libraries(lubdyn-contact-step-dump PRIVATE lubdyn::lubdyn lubdyn::io lubdyn::cholmod CLI11::CLI11 lubdyn_warnings)
