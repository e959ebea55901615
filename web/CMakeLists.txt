# The browser viewer of `stem view`: web/src/*.js bundled with esbuild (npm, installed into
# web/node_modules by scripts/install-deps.sh) into ${STEM_WEB_DIR}/viewer.js, next to index.html.
set(STEM_WEB_DIR ${CMAKE_BINARY_DIR}/web CACHE INTERNAL "Built viewer page (stem view)")
set(esbuild ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/esbuild/bin/esbuild)
file(GLOB web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.js)
if(EXISTS ${esbuild})
  add_custom_command(
    OUTPUT ${STEM_WEB_DIR}/viewer.js ${STEM_WEB_DIR}/index.html
    COMMAND ${esbuild} ${CMAKE_CURRENT_SOURCE_DIR}/src/main.js --bundle --minify --format=iife
            --target=es2020 --log-level=warning --outfile=${STEM_WEB_DIR}/viewer.js
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/src/index.html
            ${STEM_WEB_DIR}/index.html
    DEPENDS ${web_sources} ${CMAKE_CURRENT_SOURCE_DIR}/src/index.html
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "Bundling the viewer page (esbuild)")
  add_custom_target(stem_web ALL DEPENDS ${STEM_WEB_DIR}/viewer.js ${STEM_WEB_DIR}/index.html)
else()
  message(WARNING "web/node_modules is missing (run scripts/install-deps.sh): `stem view` has no "
                  "page until it is installed and the build re-run")
endif()
