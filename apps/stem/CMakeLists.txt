# The `stem` command line. Each subcommand lives in cmd_<name>.cpp and registers itself; it links
# only the modules it needs (listed in STEM_APP_MODULES, filtered to those that exist).
file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(stem ${app_sources})
set(STEM_APP_MODULES ${STEM_MODULES})
foreach(module ${STEM_APP_MODULES})
  if(TARGET stem_${module})
    target_link_libraries(stem PRIVATE stem::${module})
  endif()
endforeach()
target_link_libraries(stem PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::PLPLOT
                                   PkgConfig::HTTPLIB)
target_compile_definitions(stem PRIVATE STEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                        STEM_VERSION="${PROJECT_VERSION}"
                                        STEM_WEB_DIR="${STEM_WEB_DIR}")
stem_apply_warnings(stem)
if(TARGET stem_web)
  add_dependencies(stem stem_web)
endif()
