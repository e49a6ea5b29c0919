# The web map in a real browser: headless Chromium (Debian's chromium)
# driven over the DevTools protocol by Node (cdp.mjs, no npm package), with
# the server and the demo's robots; the screenshot is left in
# ${CMAKE_CURRENT_BINARY_DIR}/webmap_browser/webmap.png.
if(TARGET vlp_web AND TARGET vlp-demo-fleet)
  add_test(NAME webmap_browser
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/webmap_browser_test.sh
      ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/webmap_browser)
  # Rendering the demo's camera stream the first time is most of it.
  set_tests_properties(webmap_browser PROPERTIES TIMEOUT 600)
endif()
