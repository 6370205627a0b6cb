# Every install() rule of the project lives here (issue 6), so the installed
# layout is one readable list. install(TARGETS) accepts targets defined in
# other directories (CMake >= 3.13); tools that may not exist yet are guarded.
#
# Layout (Debian policy / FHS), with CMAKE_INSTALL_PREFIX=/usr:
#   /usr/sbin/rapportd                 the daemon
#   /usr/bin/rapportctl, rapport-*     client and tools
#   /etc/rapportd/                     rapportd.toml, calibration.yml, fuzzy/*.fcl (conffiles)
#   /usr/share/rapportd/               pristine defaults, scenarios, models, rapport.dbc
#   /usr/share/man/man{1,5,8}/         manual pages
#   /lib/systemd/system/               units (installed by dh_installsystemd, not here)
# /run/rapportd and /var/lib/rapportd are made by systemd (RuntimeDirectory=,
# StateDirectory=) and by the maintainer scripts, never by `make install`.
include(GNUInstallDirs)

# GNUInstallDirs maps etc/var to /etc and /var only in the FULL variables when
# the prefix is /usr; debhelper also passes them explicitly.
set(RAPPORT_SYSCONFDIR "${CMAKE_INSTALL_FULL_SYSCONFDIR}/rapportd")
set(RAPPORT_PKGDATADIR "${CMAKE_INSTALL_FULL_DATADIR}/rapportd")

install(TARGETS rapportd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})

# rapportctl and every tools/rapport-* that defines a target of its own name.
file(GLOB _rapport_tool_dirs LIST_DIRECTORIES true RELATIVE ${PROJECT_SOURCE_DIR}/tools
     ${PROJECT_SOURCE_DIR}/tools/rapport*)
list(SORT _rapport_tool_dirs)
foreach(_tool IN LISTS _rapport_tool_dirs)
  if(TARGET ${_tool})
    install(TARGETS ${_tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/man/${_tool}.1)
      install(FILES man/${_tool}.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
    endif()
  endif()
endforeach()

# Configuration: conffiles under /etc/rapportd (dh_installdeb marks them).
set(_cfg ${PROJECT_SOURCE_DIR}/config)
set(_calib ${_cfg}/calibration.yml)
file(GLOB _fcl ${_cfg}/fuzzy/*.fcl)
list(SORT _fcl)
install(FILES ${_cfg}/rapportd.toml DESTINATION ${RAPPORT_SYSCONFDIR})
install(FILES ${_calib} DESTINATION ${RAPPORT_SYSCONFDIR} RENAME calibration.yml)
install(FILES ${_fcl} DESTINATION ${RAPPORT_SYSCONFDIR}/fuzzy)

# The same files, pristine, in /usr/share/rapportd/defaults: what an admin
# diffs against or copies back; never edited in place.
install(FILES ${_cfg}/rapportd.toml DESTINATION ${RAPPORT_PKGDATADIR}/defaults)
install(FILES ${_calib} DESTINATION ${RAPPORT_PKGDATADIR}/defaults RENAME calibration.yml)
install(FILES ${_fcl} DESTINATION ${RAPPORT_PKGDATADIR}/defaults/fuzzy)
if(EXISTS ${_cfg}/fuzzy/README.md)
  install(FILES ${_cfg}/fuzzy/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/rapportd RENAME README.fuzzy.md)
endif()

# The CAN link's layout for the controller's tools (candump, cantools, ...):
# a description, not read by the daemon, so data rather than a conffile.
install(FILES ${_cfg}/rapport.dbc DESTINATION ${RAPPORT_PKGDATADIR})
# The two protocols a client is written against, the status socket's and
# the robot link's, beside the DBC (not under /usr/share/doc, which
# dh_compress gzips, so the manual pages can name them).
install(FILES ${PROJECT_SOURCE_DIR}/daemon/PROTOCOL.md DESTINATION ${RAPPORT_PKGDATADIR} RENAME PROTOCOL.status.md)
install(FILES ${PROJECT_SOURCE_DIR}/drivers/link/PROTOCOL.md DESTINATION ${RAPPORT_PKGDATADIR} RENAME PROTOCOL.link.md)

# Trained models, when the tree has them.
if(IS_DIRECTORY ${_cfg}/models)
  install(DIRECTORY ${_cfg}/models/ DESTINATION ${RAPPORT_PKGDATADIR}/models PATTERN reference.yml EXCLUDE)
endif()

# Synthetic-world scenarios (the built-in default, as an editable example).
if(EXISTS ${PROJECT_SOURCE_DIR}/drivers/camera/synthetic/default.toml)
  install(FILES ${PROJECT_SOURCE_DIR}/drivers/camera/synthetic/default.toml
          DESTINATION ${RAPPORT_PKGDATADIR}/scenarios)
endif()

# Manual pages of the daemon, its config and the client (tools above).
install(FILES man/rapportd.8 DESTINATION ${CMAKE_INSTALL_MANDIR}/man8)
install(FILES man/rapportd.toml.5 DESTINATION ${CMAKE_INSTALL_MANDIR}/man5)
