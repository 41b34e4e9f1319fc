# The runtime component (what a lab installs: the two programs, the unit, the configuration,
# the accounts, the udev rules, the manual) and the Debian package made of it with CPack
# (./packaging/build-deb.sh). The libraries, headers and CMake package are the development
# component, which the Debian package leaves out.
include(GNUInstallDirs)

# Files for /etc: placed at install time, where GNUInstallDirs puts the configuration for that
# install's prefix (/etc for /usr, PREFIX/etc otherwise), so `cmake --install --prefix DIR`
# stays inside DIR and the package gets /etc.
function(shake_install_config subdir)
  set(files "")
  foreach(f IN LISTS ARGN)
    list(APPEND files "\"${f}\"")
  endforeach()
  list(JOIN files " " files)
  install(CODE "
    if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
      set(etc /etc)
    else()
      set(etc \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_SYSCONFDIR}\")
    endif()
    file(INSTALL ${files} DESTINATION \"\${etc}/${subdir}\"
         PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
  " COMPONENT runtime)
endfunction()

# /etc/shaketable/rig.yaml, the configuration the unit starts with: the simulated two-table
# rig of config/sim.yaml, its socket open to the group shaketable (who may watch) and motion
# for the group shaketable-motion (sysusers.d/shaketable.conf makes both).
file(READ ${PROJECT_SOURCE_DIR}/config/sim.yaml rig)
set(owner_only "  # no socket_group: the socket is its owner's only (0600), and the user who starts the\n  # daemon may move the simulated table; the Comedi example names a group\n")
string(FIND "${rig}" "${owner_only}" at)
string(FIND "${rig}" "  motion_groups: []\n" motion_at)
if(at EQUAL -1 OR motion_at EQUAL -1)
  message(FATAL_ERROR "config/sim.yaml: its daemon section changed; packaging/CMakeLists.txt "
                      "makes /etc/shaketable/rig.yaml from it")
endif()
string(REPLACE "${owner_only}" "  socket_group: shaketable\n" rig "${rig}")
string(REPLACE "  motion_groups: []\n" "  motion_groups: [shaketable-motion]\n" rig "${rig}")
string(PREPEND rig "# The configuration shaketabled.service starts with: the simulated two-table rig\n# (the project's config/sim.yaml) for the package's accounts. For a real rig, start from\n# examples/comedi-example.yaml and the commissioning checklist (docs/commissioning.md).\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/rig.yaml "${rig}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/sim.yaml)
shake_install_config(shaketable ${CMAKE_CURRENT_BINARY_DIR}/rig.yaml)
set(examples sim.yaml sim-bare.yaml sim-flexible.yaml sim-6dof.yaml sim-array4.yaml comedi-example.yaml)
list(TRANSFORM examples PREPEND ${PROJECT_SOURCE_DIR}/config/ OUTPUT_VARIABLE example_files)
shake_install_config(shaketable/examples ${example_files})

install(FILES shaketable.sysusers DESTINATION lib/sysusers.d RENAME shaketable.conf
        COMPONENT runtime)
install(FILES 60-shaketable.rules DESTINATION lib/udev/rules.d COMPONENT runtime)

# Manual pages and the changelog, compressed as Debian keeps them (gzip -9n: no timestamp).
find_program(SHAKE_GZIP gzip REQUIRED)
foreach(page man/shaketabled.8 man/shakectl.1 man/shaketable-web.1 changelog)
  get_filename_component(name ${page} NAME)
  set(gz ${CMAKE_CURRENT_BINARY_DIR}/${name}.gz)
  add_custom_command(OUTPUT ${gz} COMMAND ${SHAKE_GZIP} -9nc ${CMAKE_CURRENT_SOURCE_DIR}/${page} > ${gz}
                     DEPENDS ${page} VERBATIM)
  list(APPEND compressed ${gz})
endforeach()
add_custom_target(shake_packaging_files ALL DEPENDS ${compressed})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/shaketabled.8.gz
        DESTINATION ${CMAKE_INSTALL_MANDIR}/man8 COMPONENT runtime)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/shakectl.1.gz ${CMAKE_CURRENT_BINARY_DIR}/shaketable-web.1.gz
        DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz copyright ${PROJECT_SOURCE_DIR}/README.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
# lintian's findings that stay, each with the reason (build-deb.sh fails on any other).
install(FILES lintian-overrides DESTINATION ${CMAKE_INSTALL_DATADIR}/lintian/overrides
        RENAME shaketable COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs DESTINATION ${CMAKE_INSTALL_DOCDIR}
        COMPONENT runtime FILES_MATCHING PATTERN "*.md")

# ---- the Debian package (cpack -G DEB, from ./packaging/build-deb.sh) -------------------------
set(CPACK_PACKAGE_NAME shaketable)
set(CPACK_PACKAGE_VENDOR "The shaketable developers")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "real-time control of electro-hydraulic shaking tables")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "A Linux daemon (shaketabled) that runs the servo loop of a shaking-table rig\n\
through Comedi DAQ boards or a simulated rig of the same tables, with FRF\n\
identification and drive iteration (time waveform replication: traditional,\n\
adaptive and secant methods), its operator's tool shakectl and its web\n\
console shaketable-web. It runs under systemd as an unprivileged user.")
set(CPACK_GENERATOR DEB)
set(CPACK_SET_DESTDIR ON)  # absolute /etc paths land in the package, not on this machine
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# Not stripped at install: CPack's debuginfo step splits the symbols off (objcopy
# --only-keep-debug into shaketable-dbgsym, by build id) and then strips the programs.
set(CPACK_STRIP_FILES OFF)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME shaketable)
set(CPACK_DEBIAN_RUNTIME_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_RUNTIME_DEBUGINFO_PACKAGE ON)  # shaketable-dbgsym: the symbols split off
if(DEFINED ENV{DEBEMAIL})
  set(maintainer "$ENV{DEBFULLNAME} <$ENV{DEBEMAIL}>")
else()
  set(maintainer "shaketable developers <shaketable@example.org>")
endif()
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${maintainer}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # Depends from the shared libraries (dpkg-shlibdeps)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "adduser")  # and the essential init-system-helpers
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "python3-matplotlib")  # shakectl report
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst ${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm ${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles)
include(CPack)
