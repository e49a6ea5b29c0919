# Debian packages with CPack (DEB): cmake --build build --target package,
# or cpack --config build/CPackConfig.cmake -B DIR (README, docs/server.md
# "Install as a Debian package"; tests/packaging checks the result).
#
# Four packages, the split a Debian user expects of a daemon, its client
# and a library:
#   vlp-server      the daemon with its systemd unit, user, state folder and
#                   example configuration (deploy/);
#   vlp-admin       the operators' CLI, which talks to a server over TCP and
#                   so is wanted on laptops that run no server;
#   libvlp-sdk0     libvlp_sdk.so.0, all a robot needs to run firmware;
#   libvlp-sdk-dev  headers, the .so link, the CMake package and the example,
#                   to build firmware (Depends on libvlp-sdk0 of the same
#                   version).
# The demo robots (component demo) are not packaged.

set(vlp_deb_release 1 CACHE STRING "Debian revision of the packages (the -N in 0.1.0-N)")
set(VLP_DEB_MAINTAINER "maintainers <maintainers@users.noreply.vlp.example>"
    CACHE STRING "Maintainer field of the Debian packages")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME vlp)
set(CPACK_PACKAGE_VENDOR vlp)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "visible-light positioning for robot fleets")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# Debug information would make vlp-server ~140 MB; packages carry none.
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL server admin sdk_runtime sdk)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # <name>_<version>-<release>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_RELEASE ${vlp_deb_release})
set(CPACK_DEBIAN_PACKAGE_MAINTAINER ${VLP_DEB_MAINTAINER})
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Maintainer scripts 0755, every other control file 0644, as lintian wants.
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

# Depends: from the libraries the binaries link (dpkg-shlibdeps, dpkg-dev).
find_program(VLP_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(VLP_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  message(STATUS "dpkg-shlibdeps not found (package dpkg-dev): Debian packages would lack their Depends; "
                 "cpack refuses to make them")
endif()
set(vlp_deb_version "${PROJECT_VERSION}-${vlp_deb_release}")

set(CPACK_DEBIAN_SERVER_PACKAGE_NAME vlp-server)
set(CPACK_DEBIAN_SERVER_PACKAGE_SECTION net)
# systemd-sysusers makes the vlp user (systemd Provides it); adduser where
# systemd is not installed, as in a container.
set(CPACK_DEBIAN_SERVER_PACKAGE_DEPENDS "systemd-sysusers | adduser")
set(CPACK_DEBIAN_SERVER_PACKAGE_RECOMMENDS "vlp-admin (= ${vlp_deb_version})")
# libmosquitto1 comes from dpkg-shlibdeps; a broker only if positions are
# to be published on this machine (docs/server.md "MQTT").
set(CPACK_DEBIAN_SERVER_PACKAGE_SUGGESTS "mosquitto")
set(CPACK_DEBIAN_SERVER_PACKAGE_CONTROL_EXTRA
  ${PROJECT_SOURCE_DIR}/deploy/debian/postinst
  ${PROJECT_SOURCE_DIR}/deploy/debian/prerm
  ${PROJECT_SOURCE_DIR}/deploy/debian/postrm)
set(CPACK_DEBIAN_SERVER_DESCRIPTION "vlp positioning server
 Positions indoor robots from their camera's view of blinking ceiling LEDs
 and their yaw. Runs under systemd as the vlp user; the map database is in
 /var/lib/vlp. The service is neither enabled nor started at install: set
 real tokens in /etc/vlp/vlp-server.json first.")

set(CPACK_DEBIAN_ADMIN_PACKAGE_NAME vlp-admin)
set(CPACK_DEBIAN_ADMIN_PACKAGE_SECTION net)
set(CPACK_DEBIAN_ADMIN_DESCRIPTION "vlp operators' command-line tool
 Credentials, building maps, survey streaming and calibration, frequency
 plans, sessions and statistics of a vlp-server, over the network.")

set(CPACK_DEBIAN_SDK_RUNTIME_PACKAGE_NAME libvlp-sdk${PROJECT_VERSION_MAJOR})
set(CPACK_DEBIAN_SDK_RUNTIME_PACKAGE_SECTION libs)
# A shlibs file, so that firmware packaged with dpkg-shlibdeps depends on
# this library at this version or later.
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)  # CPack has no per-package switch; only libvlp-sdk0 has a library
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS_POLICY ">=")
set(CPACK_DEBIAN_SDK_RUNTIME_DESCRIPTION "vlp robot SDK (shared library)
 The library robot firmware links to stream ceiling-LED crops and yaw to a
 vlp-server and receive positions.")

set(CPACK_DEBIAN_SDK_PACKAGE_NAME libvlp-sdk-dev)
set(CPACK_DEBIAN_SDK_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_SDK_PACKAGE_DEPENDS "libvlp-sdk${PROJECT_VERSION_MAJOR} (= ${vlp_deb_version})")
set(CPACK_DEBIAN_SDK_DESCRIPTION "vlp robot SDK (development files)
 Headers, the CMake package (find_package(vlp), target vlp::sdk) and an
 example program for building robot firmware against libvlp-sdk.")

include(CPack)
