add_subdirectory(neighbors)
if(LUBDYN_WITH_CHOLMOD)
  add_subdirectory(shear)
endif()
