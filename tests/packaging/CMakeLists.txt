# The Debian packages (cmake/VlpPackaging.cmake) made with cpack from this
# build, unpacked into a scratch root and checked: control fields and
# Depends, the files, the installed server answering /healthz, the
# maintainer scripts on the scratch root, the unit (systemd-analyze).
if(TARGET vlp-server AND TARGET vlp-admin)
  add_test(NAME deb_package
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh
      ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/deb_package)
  # Under a minute; stripping and compressing ~260 MB of binaries is most of it.
  set_tests_properties(deb_package PROPERTIES TIMEOUT 300)
endif()
