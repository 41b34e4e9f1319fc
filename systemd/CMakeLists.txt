# systemd unit of the daemon, with the install paths filled in. Relative to the install
# prefix (/usr/lib/systemd/system for a Debian-style /usr install; systemd reads both /lib and
# /usr/lib), so that `cmake --install --prefix DIR` stays inside DIR.
include(GNUInstallDirs)
configure_file(shaketabled.service.in ${CMAKE_CURRENT_BINARY_DIR}/shaketabled.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/shaketabled.service DESTINATION lib/systemd/system)

# `systemd-analyze verify` on the unit as installed, with ExecStart pointing at the build tree's
# daemon (verify checks that the binary exists). Any message fails the test too: verify only
# warns, exit 0, on an unknown key.
if(BUILD_TESTING)
  find_program(SYSTEMD_ANALYZE systemd-analyze)
  if(SYSTEMD_ANALYZE)
    set(CMAKE_INSTALL_FULL_SBINDIR_SAVED ${CMAKE_INSTALL_FULL_SBINDIR})
    set(CMAKE_INSTALL_FULL_SBINDIR ${PROJECT_BINARY_DIR}/daemon)
    configure_file(shaketabled.service.in ${CMAKE_CURRENT_BINARY_DIR}/verify/shaketabled.service
                   @ONLY)
    set(CMAKE_INSTALL_FULL_SBINDIR ${CMAKE_INSTALL_FULL_SBINDIR_SAVED})
    add_test(NAME systemd.UnitVerifies
             COMMAND sh -c "out=$(\"$0\" verify \"$1\" 2>&1); rc=$?; printf '%s' \"$out\"; \
test $rc -eq 0 && test -z \"$out\"" ${SYSTEMD_ANALYZE}
                     ${CMAKE_CURRENT_BINARY_DIR}/verify/shaketabled.service)
    set_tests_properties(systemd.UnitVerifies PROPERTIES LABELS systemd)
  else()
    message(STATUS "systemd-analyze not found: the unit-file check is not registered")
  endif()
endif()
