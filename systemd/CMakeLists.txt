# systemd unit of the daemon. It names the installed daemon, configuration and docs, so it is
# made at install time for that install's prefix: the Debian package's /usr (configuration in
# /etc, as GNUInstallDirs puts it for /usr), or `cmake --install --prefix DIR`, which stays
# inside DIR.
include(GNUInstallDirs)
set(unit_template ${CMAKE_CURRENT_SOURCE_DIR}/shaketabled.service.in)
set(unit_made ${CMAKE_CURRENT_BINARY_DIR}/installed/shaketabled.service)
install(CODE "
  if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
    set(SHAKE_UNIT_SYSCONFDIR /etc)
  else()
    set(SHAKE_UNIT_SYSCONFDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_SYSCONFDIR}\")
  endif()
  set(SHAKE_UNIT_SBINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_SBINDIR}\")
  set(SHAKE_UNIT_DOCDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
  configure_file(\"${unit_template}\" \"${unit_made}\" @ONLY)
  file(INSTALL \"${unit_made}\" DESTINATION \"\${CMAKE_INSTALL_PREFIX}/lib/systemd/system\"
       PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
" COMPONENT runtime)

# `systemd-analyze verify` on the unit as installed, with ExecStart pointing at the build tree's
# daemon (verify checks that the binary exists). Any message fails the test too: verify only
# warns, exit 0, on an unknown key.
if(BUILD_TESTING)
  find_program(SYSTEMD_ANALYZE systemd-analyze)
  if(SYSTEMD_ANALYZE)
    set(SHAKE_UNIT_SBINDIR ${PROJECT_BINARY_DIR}/daemon)
    set(SHAKE_UNIT_DOCDIR ${PROJECT_SOURCE_DIR})
    set(SHAKE_UNIT_SYSCONFDIR /etc)
    configure_file(${unit_template} ${CMAKE_CURRENT_BINARY_DIR}/verify/shaketabled.service @ONLY)
    # `man:` links are checked against the installed manual, which a build tree has not.
    add_test(NAME systemd.UnitVerifies
             COMMAND sh -c "out=$(\"$0\" verify --man=no \"$1\" 2>&1); rc=$?; printf '%s' \"$out\"; \
test $rc -eq 0 && test -z \"$out\"" ${SYSTEMD_ANALYZE}
                     ${CMAKE_CURRENT_BINARY_DIR}/verify/shaketabled.service)
    set_tests_properties(systemd.UnitVerifies PROPERTIES LABELS systemd)
  else()
    message(STATUS "systemd-analyze not found: the unit-file check is not registered")
  endif()
endif()
