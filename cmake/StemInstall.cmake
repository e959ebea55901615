# `cmake --install`: libraries (lib/libstem_<module>.a) and headers (include/stem/<module>/, both
# from stem_add_module), the `stem` command (bin/), the method presets and built-in scenes
# (share/stem/config, share/stem/scenes), the viewer page when built (share/stem/web), a CMake
# package (lib/cmake/stem: find_package(stem) -> stem::<module>) and a pkg-config file
# (lib/pkgconfig/stem.pc). CPack makes a .deb of the same tree (make package / cpack -G DEB).
include(CMakePackageConfigHelpers)

set(STEM_INSTALL_DATA_DIR ${CMAKE_INSTALL_DATADIR}/stem)
set(STEM_INSTALL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/stem)

install(TARGETS stem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${STEM_INSTALL_DATA_DIR}/config)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${STEM_INSTALL_DATA_DIR}/scenes)
if(TARGET stem_web)
  install(FILES ${STEM_WEB_DIR}/index.html ${STEM_WEB_DIR}/viewer.js
          DESTINATION ${STEM_INSTALL_DATA_DIR}/web)
endif()
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})

install(EXPORT stemTargets NAMESPACE stem:: DESTINATION ${STEM_INSTALL_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/stemConfig.cmake.in
  ${PROJECT_BINARY_DIR}/stemConfig.cmake
  INSTALL_DESTINATION ${STEM_INSTALL_CMAKE_DIR}
  PATH_VARS STEM_INSTALL_DATA_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/stemConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/stemConfig.cmake ${PROJECT_BINARY_DIR}/stemConfigVersion.cmake
        DESTINATION ${STEM_INSTALL_CMAKE_DIR})

# pkg-config: the modules in link order (dependents first). The prefix is found from the .pc
# file's own place (${pcfiledir}), so the tree may be installed or unpacked anywhere.
get_property(stem_modules GLOBAL PROPERTY STEM_INSTALLED_MODULES)
set(STEM_PC_LIBS "")
foreach(module ${STEM_MODULES})
  if(module IN_LIST stem_modules)
    string(PREPEND STEM_PC_LIBS "-lstem_${module} ")
  endif()
endforeach()
string(STRIP "${STEM_PC_LIBS}" STEM_PC_LIBS)
file(RELATIVE_PATH STEM_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(${PROJECT_SOURCE_DIR}/cmake/stem.pc.in ${PROJECT_BINARY_DIR}/stem.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/stem.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# CPack: one .deb holding the tree above. The package installs under CMAKE_INSTALL_PREFIX (so the
# compiled-in install prefix of stem/core/paths.h matches: configure with
# -DCMAKE_INSTALL_PREFIX=/usr for a system package).
set(CPACK_PACKAGE_NAME stem)
set(CPACK_PACKAGE_VENDOR "stem developers")
set(CPACK_PACKAGE_CONTACT "stem developers <stem@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # the `stem` command's shared libraries
# The static libraries and headers need the -dev packages of their dependencies.
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libeigen3-dev, libyaml-cpp-dev, nlohmann-json3-dev, libnanoflann-dev, libembree-dev, libassimp-dev, libsdformat-dev")
include(CPack)
