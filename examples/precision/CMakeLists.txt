# lubdyn-precision drives lubdyn-shear: copied beside the build's shear/ folder, installed
# beside lubdyn-shear.
foreach(script lubdyn-precision plot_work_precision.py)
  configure_file(${script} ${CMAKE_CURRENT_BINARY_DIR}/${script} COPYONLY)
  install(PROGRAMS ${script} DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
