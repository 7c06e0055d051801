# install(EXPORT) of lubdyn::lubdyn and the compiled parts, with a Config and a version file.
include(CMakePackageConfigHelpers)
set(LUBDYN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/lubdyn)

install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS ${LUBDYN_EXPORTED_TARGETS} EXPORT lubdynTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT lubdynTargets NAMESPACE lubdyn:: DESTINATION ${LUBDYN_CMAKE_DIR})

configure_package_config_file(cmake/lubdynConfig.cmake.in
  ${PROJECT_BINARY_DIR}/lubdynConfig.cmake INSTALL_DESTINATION ${LUBDYN_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/lubdynConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/lubdynConfig.cmake ${PROJECT_BINARY_DIR}/lubdynConfigVersion.cmake
  cmake/FindCHOLMOD.cmake DESTINATION ${LUBDYN_CMAKE_DIR})
