# systemd unit of the daemon, with the install paths filled in. Relative to the install
# prefix (/usr/lib/systemd/system for a Debian-style /usr install; systemd reads both /lib and
# /usr/lib), so that `cmake --install --prefix DIR` stays inside DIR.
include(GNUInstallDirs)
configure_file(shaketabled.service.in ${CMAKE_CURRENT_BINARY_DIR}/shaketabled.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/shaketabled.service DESTINATION lib/systemd/system)
