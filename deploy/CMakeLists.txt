# deploy: what the vlp-server Debian package installs besides the binary
# (cmake/VlpPackaging.cmake): the systemd unit, the vlp user and its state
# folder, the example configuration. Destinations are relative to the
# install prefix, /usr in the package, where systemd reads units,
# sysusers.d and tmpfiles.d from /usr/lib; the unit names the package's
# /usr/bin/vlp-server. Docs go to each package's /usr/share/doc/<package>.
install(FILES vlp-server.service DESTINATION lib/systemd/system COMPONENT server)
install(FILES vlp-server.sysusers DESTINATION lib/sysusers.d RENAME vlp-server.conf COMPONENT server)
install(FILES vlp-server.tmpfiles DESTINATION lib/tmpfiles.d RENAME vlp-server.conf COMPONENT server)
# The template postinst copies to /etc/vlp/vlp-server.json on a first
# install (deploy/debian/postinst says why it is not a conffile). Not in
# /usr/share/doc, which minimal images leave out (dpkg path-exclude).
install(FILES vlp-server.json DESTINATION ${CMAKE_INSTALL_DATADIR}/vlp-server COMPONENT server)
install(FILES ${PROJECT_SOURCE_DIR}/docs/server.md DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/vlp-server COMPONENT server)
install(FILES ${PROJECT_SOURCE_DIR}/docs/admin-cli.md DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/vlp-admin COMPONENT admin)
install(FILES ${PROJECT_SOURCE_DIR}/docs/sdk.md DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/libvlp-sdk-dev COMPONENT sdk)
