# The booted-system test (booted_runner.sh, guest.sh; docs/deploy.md "Tests"): a Debian 12 guest
# with systemd under qemu, the package of this build (made here with cpack, under the build's cpack
# lock) installed with apt, the stand-ins as services. Label `systemd`, in the default stage. The
# image is cached in build/systemd-vm like the vcan VM's kernel. Not in sanitizer or cross builds
# (no package or no ivpf-sim there).
if(NOT TARGET ivpf-fw OR NOT TARGET ivpf-sim OR NOT IVPF_DEB_ARCH OR IVPF_SANITIZE OR CMAKE_CROSSCOMPILING)
  return()
endif()
add_test(NAME systemd_booted
  COMMAND bash -c "cd '${CMAKE_BINARY_DIR}' && cpack -G DEB --config CPackConfig.cmake > packages-cpack-systemd.log 2>&1 || { cat packages-cpack-systemd.log; exit 1; }; exec bash '${CMAKE_CURRENT_SOURCE_DIR}/booted_runner.sh' --cache '${CMAKE_BINARY_DIR}/systemd-vm' --deb '${CMAKE_BINARY_DIR}/packages/ivpf-fw_${IVPF_VERSION_STRING}_${IVPF_DEB_ARCH}.deb' --sim '$<TARGET_FILE:ivpf-sim>' --scenario '${PROJECT_SOURCE_DIR}/scenarios/paper_static_1.yaml'")
set_tests_properties(systemd_booted PROPERTIES LABELS systemd TIMEOUT 1800
  RESOURCE_LOCK "cpack_${CMAKE_BINARY_DIR};vcan_vm")
