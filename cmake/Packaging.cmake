# The Debian package of the onboard computer: ivpf-fw_<version>_<arch>.deb with CPack's DEB
# generator (no other tool): amd64 from preset default, arm64 from preset aarch64. Built by
# scripts/package; what is in it and why: docs/deploy.md.
#
#   /usr/bin/ivpf-fw                               stripped
#   /etc/ivpf/ivpf-fw.yaml, bus.yml, can.conf,     conffiles (firmware/app/deploy/, can/bus/default.yml,
#   /etc/ivpf/eds/ivpf_cia402_drive.eds             can/eds/)
#   /lib/systemd/system/ivpf-fw.service, ivpf-can@.service
#   /usr/lib/sysusers.d/ivpf-fw.conf               the service's user
#   /usr/share/doc/ivpf-fw/                        README, deploy, firmware and CAN docs
#
# Version: IVPF_VERSION_STRING (cmake/Version.cmake), the same one `ivpf-fw --version` prints.
# Runtime dependencies: dpkg-shlibdeps over the binary (CPACK_DEBIAN_PACKAGE_SHLIBDEPS), plus
# iproute2 for the interface unit; tests/package checks them against the binary's DT_NEEDED.
if(NOT TARGET ivpf-fw)
  return()
endif()

# `make install`/cpack install only what is built: scripts/package builds the ivpf-fw target alone.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)
set(IVPF_DEPLOY_DIR ${PROJECT_SOURCE_DIR}/firmware/app/deploy)

# The bus file: can/bus/default.yml (the built-in configuration, tested equal to it) with the EDS
# looked up beside it in /etc/ivpf/eds/.
file(READ ${PROJECT_SOURCE_DIR}/can/bus/default.yml _ivpf_bus)
string(REPLACE "dcf_path: ../eds" "dcf_path: eds   # /etc/ivpf/eds/" _ivpf_bus_etc "${_ivpf_bus}")
if(_ivpf_bus_etc STREQUAL _ivpf_bus)
  message(FATAL_ERROR "cmake/Packaging.cmake: can/bus/default.yml has no 'dcf_path: ../eds' to point at /etc/ivpf/eds")
endif()
string(REPLACE "what ivpf-fw does without --bus." "/etc/ivpf/bus.yml, generated from can/bus/default.yml (docs/can.md)."
       _ivpf_bus_etc "${_ivpf_bus_etc}")
file(WRITE ${CMAKE_BINARY_DIR}/deploy/bus.yml "${_ivpf_bus_etc}")

install(TARGETS ivpf-fw RUNTIME DESTINATION bin COMPONENT ivpf-fw)
if(TARGET ivpf-ctl)  # the operator's client of the command socket (docs/operate.md)
  install(TARGETS ivpf-ctl RUNTIME DESTINATION bin COMPONENT ivpf-fw)
endif()
install(FILES ${IVPF_DEPLOY_DIR}/ivpf-fw.yaml ${IVPF_DEPLOY_DIR}/can.conf ${CMAKE_BINARY_DIR}/deploy/bus.yml
        DESTINATION /etc/ivpf COMPONENT ivpf-fw)
install(FILES ${PROJECT_SOURCE_DIR}/can/eds/ivpf_cia402_drive.eds DESTINATION /etc/ivpf/eds COMPONENT ivpf-fw)
install(FILES ${IVPF_DEPLOY_DIR}/ivpf-fw.service ${IVPF_DEPLOY_DIR}/ivpf-can@.service
        DESTINATION /lib/systemd/system COMPONENT ivpf-fw)
install(FILES ${IVPF_DEPLOY_DIR}/ivpf-fw.conf DESTINATION lib/sysusers.d COMPONENT ivpf-fw)
install(PROGRAMS ${IVPF_DEPLOY_DIR}/ivpf-can DESTINATION libexec/ivpf-fw COMPONENT ivpf-fw)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs/deploy.md ${PROJECT_SOURCE_DIR}/docs/firmware.md
              ${PROJECT_SOURCE_DIR}/docs/can.md ${PROJECT_SOURCE_DIR}/docs/operate.md
        DESTINATION share/doc/ivpf-fw COMPONENT ivpf-fw)

# dpkg's architecture name of the target.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(IVPF_DEB_ARCH arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(IVPF_DEB_ARCH amd64)
else()
  execute_process(COMMAND dpkg --print-architecture OUTPUT_VARIABLE IVPF_DEB_ARCH OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()

# The conffiles dpkg keeps over upgrades and removes on purge (every file the package puts in /etc).
file(WRITE ${CMAKE_BINARY_DIR}/deploy/conffiles
     "/etc/ivpf/ivpf-fw.yaml\n/etc/ivpf/bus.yml\n/etc/ivpf/can.conf\n/etc/ivpf/eds/ivpf_cia402_drive.eds\n")
file(COPY ${IVPF_DEPLOY_DIR}/postinst ${IVPF_DEPLOY_DIR}/prerm ${IVPF_DEPLOY_DIR}/postrm
     DESTINATION ${CMAKE_BINARY_DIR}/deploy
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)

set(CPACK_GENERATOR DEB)
set(CPACK_SOURCE_GENERATOR TGZ)
set(CPACK_PACKAGE_NAME ivpf-fw)
set(CPACK_PACKAGE_VERSION ${IVPF_VERSION_STRING})
set(CPACK_PACKAGE_VENDOR "ivpf-arm")
set(CPACK_PACKAGE_CONTACT "ivpf-arm maintainers <ivpf-arm@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "IVPF obstacle-avoidance controller for the Kinova J2N6S200 arm over CANopen")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "The firmware of the arm's onboard computer: the improved velocity potential field (IVPF)\n\
controller with its safety layer and separation monitor, a CANopen CiA 402 master over\n\
SocketCAN, a systemd service (ivpf-fw.service, watchdog, dedicated user) and the CAN\n\
interface unit (ivpf-can@.service: bit rate, bus-off restart, transmit queue).")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_OUTPUT_FILE_PREFIX ${CMAKE_BINARY_DIR}/packages)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${IVPF_DEB_ARCH})
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "iproute2")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "can-utils")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${CMAKE_BINARY_DIR}/deploy/conffiles ${CMAKE_BINARY_DIR}/deploy/postinst
    ${CMAKE_BINARY_DIR}/deploy/prerm ${CMAKE_BINARY_DIR}/deploy/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_COMPONENTS_ALL ivpf-fw)
set(CPACK_DEB_COMPONENT_INSTALL OFF)
include(CPack)
