# The Debian package and the systemd units (cmake/Packaging.cmake, firmware/app/deploy/, docs/deploy.md).
# Label `package`. The install test needs root (CI is) and skips (77) elsewhere; each test that
# runs cpack holds the build's cpack lock (one _CPack_Packages/ per build tree).
# Not in a sanitizer build: no package is made from one (it would depend on libasan, and the
# asan preset builds the firmware without the simulator's yaml-cpp, hence without --bus).
if(NOT TARGET ivpf-fw OR NOT IVPF_DEB_ARCH OR IVPF_SANITIZE)
  return()
endif()
set(_pkg ${CMAKE_CURRENT_SOURCE_DIR})

add_test(NAME package_units_verify
  COMMAND bash ${_pkg}/units_verify.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE:ivpf-fw>)
set_tests_properties(package_units_verify PROPERTIES LABELS package TIMEOUT 60)

# The interface unit's script against a stand-in `ip`: CAN controller, vcan, missing, failed steps.
add_test(NAME package_can_script COMMAND bash ${_pkg}/can_script.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(package_can_script PROPERTIES LABELS package TIMEOUT 60)

# dpkg-deb -c and the binary of this build's package: arm64 in the aarch64 build (run under qemu-user).
add_test(NAME package_deb_contents
  COMMAND bash ${_pkg}/deb_contents.sh ${CMAKE_BINARY_DIR} ${IVPF_VERSION_STRING} ${IVPF_DEB_ARCH}
          ${CMAKE_CROSSCOMPILING_EMULATOR})
set_tests_properties(package_deb_contents PROPERTIES LABELS package TIMEOUT 180 RESOURCE_LOCK cpack_${CMAKE_BINARY_DIR})

if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME package_deb_install
    COMMAND bash ${_pkg}/deb_install.sh ${CMAKE_BINARY_DIR} ${IVPF_VERSION_STRING})
  set_tests_properties(package_deb_install PROPERTIES LABELS package TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL ON
    RESOURCE_LOCK cpack_${CMAKE_BINARY_DIR})
endif()
