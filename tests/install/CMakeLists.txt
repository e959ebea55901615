# The installed tree as someone else's code sees it (cmake/StemInstall.cmake): install into a
# temporary prefix, build and run a consumer project with find_package(stem) and with pkg-config.
if(NOT TARGET stem OR NOT TARGET stem_mission)
  return()
endif()
# A sanitizer build installs instrumented libraries that a plain consumer cannot link (they need
# the sanitizer runtimes); packaging is tested by the ordinary builds (dev, ci).
if(STEM_SANITIZE)
  return()
endif()
# cmake --install, and the CPack .deb unpacked (dpkg-deb -x): the same checks on both trees.
foreach(mode install deb)
  add_test(NAME install.consumer_project_${mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${mode} ${CMAKE_COMMAND}
                   ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_GENERATOR})
  set_tests_properties(install.consumer_project_${mode} PROPERTIES
    TIMEOUT 900 PASS_REGULAR_EXPRESSION "PASS" RUN_SERIAL TRUE)
endforeach()
