# can/linux: the socket's pure parts and the rtnetlink parser without a kernel; the vcan suite on a
# live vcan0 (natively or in the qemu VM of ../vcan_runner.sh: one boot for every vcan binary).
ivpf_add_test(NAME test_can_linux_socket SOURCES test_socket.cpp LIBS ivpf::can_linux)
ivpf_add_test(NAME test_can_linux_netlink SOURCES test_netlink.cpp LIBS ivpf::can_linux)
if(TARGET sim_standins)
  # The binary needs a live vcan0; vcan_runner.sh provides one natively or in qemu.
  add_executable(test_can_linux_vcan test_vcan.cpp)
  target_link_libraries(test_can_linux_vcan PRIVATE ivpf_test_support sim_standins ivpf::can_linux Threads::Threads)
  target_include_directories(test_can_linux_vcan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_definitions(test_can_linux_vcan PRIVATE IVPF_GOLDEN_DEFAULT_DIR="${IVPF_CAN_GOLDEN_DIR}"
                             IVPF_REAL_EDS_DIR="${IVPF_REAL_EDS_DIR}")
  ivpf_strict(test_can_linux_vcan)
  # The real drives' files go into the VM beside the binary (read there from /tests), never into the project.
  set(real_eds_extras)
  foreach(f maxon_epos4_module_50-5.eds zeroerr_driver_v1.5.eds pilz_prbt_0_1.dcf ros2_canopen_cia402_slave.eds)
    if(EXISTS ${IVPF_REAL_EDS_DIR}/${f})
      list(APPEND real_eds_extras --extra ${IVPF_REAL_EDS_DIR}/${f})
    endif()
  endforeach()
  add_test(NAME vcan_suite
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/../vcan_runner.sh --cache ${CMAKE_BINARY_DIR}/vcan-vm
            --golden ${IVPF_CAN_GOLDEN_DIR} ${real_eds_extras} -- $<TARGET_FILE:test_can_linux_vcan>)
  set_tests_properties(vcan_suite PROPERTIES LABELS vcan TIMEOUT 300)
endif()
