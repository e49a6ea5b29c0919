# web: the live web map (docs/server.md "Web map"). Plain HTML, CSS and ES
# modules: nothing is built or bundled. The build copies the page into
# ${CMAKE_BINARY_DIR}/web, where vlp-server finds it beside its executable
# (server/web_files.h), and adds the JavaScript libraries that
# package-lock.json pins: `npm ci` installs them into the build tree (never
# the source tree; node_modules is never committed) and their files are
# copied beside the page with their licences. Installed with the server
# to share/vlp-server/web.
set(vlp_web_sources index.html style.css icon.svg app.js api.js feed_worker.js fleet.js map_view.js robot_list.js
  charts.js update_timing.js)
set(vlp_web_dir ${CMAKE_BINARY_DIR}/web)
set(vlp_web_deps_dir ${CMAKE_BINARY_DIR}/web-deps)

find_program(VLP_NPM npm REQUIRED)
# npm ci's working folder must exist before the command runs.
file(MAKE_DIRECTORY ${vlp_web_deps_dir})

set(vlp_web_outputs)
foreach(file ${vlp_web_sources})
  add_custom_command(
    OUTPUT ${vlp_web_dir}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${file} ${vlp_web_dir}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${file}
    VERBATIM)
  list(APPEND vlp_web_outputs ${vlp_web_dir}/${file})
endforeach()

# uPlot: the charts. The lock file pins its version and integrity; npm ci
# refuses a tarball that does not match. Scripts of packages never run.
set(vlp_uplot_dir ${vlp_web_dir}/vendor/uplot)
set(vlp_uplot_files ${vlp_uplot_dir}/uPlot.esm.js ${vlp_uplot_dir}/uPlot.min.css ${vlp_uplot_dir}/LICENSE.txt)
add_custom_command(
  OUTPUT ${vlp_uplot_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${vlp_uplot_dir}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
    ${vlp_web_deps_dir}
  COMMAND ${VLP_NPM} ci --ignore-scripts --no-audit --no-fund --omit=dev --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E copy node_modules/uplot/dist/uPlot.esm.js node_modules/uplot/dist/uPlot.min.css
    ${vlp_uplot_dir}
  COMMAND ${CMAKE_COMMAND} -E copy node_modules/uplot/LICENSE ${vlp_uplot_dir}/LICENSE.txt
  WORKING_DIRECTORY ${vlp_web_deps_dir}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "web map: npm ci (uPlot, pinned by web/package-lock.json)"
  VERBATIM)

add_custom_target(vlp_web ALL DEPENDS ${vlp_web_outputs} ${vlp_uplot_files})
install(DIRECTORY ${vlp_web_dir}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vlp-server/web COMPONENT server)
