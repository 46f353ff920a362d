# Installation: the SDK a plugin in its own repository builds against, and the
# tools. `cmake --install build --prefix P` (or the .deb from `cpack -G DEB`) gives
#   P/bin/skinning, skinning-viewer, skinning-conformance
#   P/lib/libskinning_core.so, P/lib/skinning/plugins/skinning_plugin_*.so
#   P/include/skinning/...                (core's public headers)
#   P/include/skinning/testing/...        (test fixtures for plugin suites)
#   P/lib/cmake/skinning/skinningConfig.cmake  -> find_package(skinning):
#       skinning::core, skinning::plugin_test_support, skinning_add_plugin()
#   P/share/skinning/data/default         (the default character)
include(CMakePackageConfigHelpers)

install(TARGETS skinning_core EXPORT skinningTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sdk
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/skinning DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT sdk)
if(TARGET skinning_test_support)
  install(TARGETS skinning_test_support EXPORT skinningTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sdk)
  install(FILES ${PROJECT_SOURCE_DIR}/tests/support/test_data.h ${PROJECT_SOURCE_DIR}/tests/support/deformer_fixtures.h
                ${PROJECT_SOURCE_DIR}/tests/support/weight_fixtures.h
                ${PROJECT_SOURCE_DIR}/tests/support/crease_fixture.h
                ${PROJECT_SOURCE_DIR}/tests/support/scratch_folder.h
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skinning/testing COMPONENT sdk)
endif()
install(EXPORT skinningTargets NAMESPACE skinning:: DESTINATION ${SKINNING_CMAKE_INSTALL_DIR} COMPONENT sdk)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/skinningConfig.cmake.in
  ${PROJECT_BINARY_DIR}/skinningConfig.cmake INSTALL_DESTINATION ${SKINNING_CMAKE_INSTALL_DIR}
  PATH_VARS SKINNING_PLUGIN_INSTALL_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/skinningConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/skinningConfig.cmake ${PROJECT_BINARY_DIR}/skinningConfigVersion.cmake
  ${PROJECT_SOURCE_DIR}/cmake/SkinningPlugin.cmake DESTINATION ${SKINNING_CMAKE_INSTALL_DIR} COMPONENT sdk)

if(NOT SKINNING_CORE_ONLY)
  # The plugins install themselves (skinning_add_plugin).
  install(TARGETS skinning RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
  if(TARGET skinning-viewer)
    install(TARGETS skinning-viewer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
  endif()
  if(TARGET skinning-conformance)
    install(TARGETS skinning-conformance RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
  endif()
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/default DESTINATION ${SKINNING_DATA_INSTALL_DIR} COMPONENT tools)
  install(PROGRAMS ${PROJECT_SOURCE_DIR}/docs/examples/python/plot_evaluation.py
          DESTINATION ${CMAKE_INSTALL_DATADIR}/skinning COMPONENT tools)
endif()

# cpack -G DEB (run from the build folder): one package with everything above.
set(CPACK_PACKAGE_NAME skinning)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "skinning framework maintainers <skinning@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Skeletal skinning framework: core SDK, method plugins, CLI and viewer")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Headers of the SDK need Eigen; building plugins against it needs cmake and gtest.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libeigen3-dev, libgtest-dev")
include(CPack)
