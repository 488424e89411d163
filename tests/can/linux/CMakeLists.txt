# can/linux: the socket's pure parts and the rtnetlink parser without a kernel; the vcan suite on a
# live vcan0 (natively or in the qemu VM of ../vcan_runner.sh: one boot for every vcan binary).
ivpf_add_test(NAME test_can_linux_socket SOURCES test_socket.cpp LIBS ivpf::can_linux)
ivpf_add_test(NAME test_can_linux_netlink SOURCES test_netlink.cpp LIBS ivpf::can_linux)
if(TARGET sim_standins)
  # The binary needs a live vcan0; vcan_runner.sh provides one natively or in qemu.
  add_executable(test_can_linux_vcan test_vcan.cpp)
  target_link_libraries(test_can_linux_vcan PRIVATE ivpf_test_support sim_standins ivpf::can_linux Threads::Threads)
  target_include_directories(test_can_linux_vcan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_definitions(test_can_linux_vcan PRIVATE IVPF_GOLDEN_DEFAULT_DIR="${IVPF_CAN_GOLDEN_DIR}")
  ivpf_strict(test_can_linux_vcan)
  add_test(NAME vcan_suite
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/../vcan_runner.sh --cache ${CMAKE_BINARY_DIR}/vcan-vm
            --golden ${IVPF_CAN_GOLDEN_DIR} -- $<TARGET_FILE:test_can_linux_vcan>)
  set_tests_properties(vcan_suite PROPERTIES LABELS vcan TIMEOUT 300)
endif()
