# can: unit suites (no kernel needed) and the vcan integration suite (docs/can.md).
ivpf_add_test(NAME test_can_codecs SOURCES test_codecs.cpp LIBS ivpf::can_protocol)
ivpf_add_test(NAME test_can_master SOURCES test_master.cpp LIBS ivpf::can_protocol)
ivpf_add_test(NAME test_can_socket SOURCES test_socket.cpp LIBS ivpf::can)
ivpf_add_test(NAME test_can_netlink SOURCES test_netlink.cpp LIBS ivpf::can)
ivpf_add_test(NAME test_can_budget SOURCES test_budget.cpp LIBS ivpf::can_protocol)
target_compile_definitions(test_can_budget PRIVATE IVPF_DBC_PATH="${PROJECT_SOURCE_DIR}/can/ivpf.dbc"
                          IVPF_GOLDEN_DEFAULT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
if(TARGET sim_can)
  ivpf_add_test(NAME test_can_emulator SOURCES test_emulator.cpp LIBS sim_can ivpf::can_protocol)
  target_compile_definitions(test_can_emulator PRIVATE IVPF_GOLDEN_DEFAULT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
  ivpf_add_test(NAME test_can_sdo SOURCES test_sdo.cpp LIBS sim_can ivpf::can_protocol)
  target_compile_definitions(test_can_sdo PRIVATE IVPF_GOLDEN_DEFAULT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
  if(TARGET can_config)
    ivpf_add_test(NAME test_can_bus_file SOURCES test_bus_file.cpp LIBS can_config sim_can)
    target_compile_definitions(test_can_bus_file PRIVATE IVPF_CAN_DIR="${PROJECT_SOURCE_DIR}/can")
  endif()
  if(TARGET firmware_cycle)
    ivpf_add_test(NAME test_can_firmware_over_can SOURCES test_firmware_over_can.cpp
                  LIBS firmware::cycle sim_can ivpf::can_protocol)
  endif()
endif()
if(TARGET sim_can)
  # vcan integration: the binary needs a live vcan0; vcan_runner.sh provides one natively or in qemu.
  add_executable(test_can_vcan test_vcan.cpp)
  target_link_libraries(test_can_vcan PRIVATE ivpf_test_support sim_can ivpf::can Threads::Threads)
  target_compile_definitions(test_can_vcan PRIVATE IVPF_GOLDEN_DEFAULT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
  ivpf_strict(test_can_vcan)
  add_test(NAME vcan_suite
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vcan_runner.sh --cache ${CMAKE_BINARY_DIR}/vcan-vm
            --golden ${CMAKE_CURRENT_SOURCE_DIR}/golden -- $<TARGET_FILE:test_can_vcan>)
  set_tests_properties(vcan_suite PROPERTIES LABELS vcan TIMEOUT 300)
endif()

# Golden traces decoded by an independent dissector: tshark's CANopen (Debian's tshark).
add_executable(candump_to_pcap candump_to_pcap.cpp)
target_link_libraries(candump_to_pcap PRIVATE ivpf::can_protocol)
ivpf_strict(candump_to_pcap)
# The host's tshark reads the traces; in a cross build the converter is a target binary, so the
# check runs in the host builds only (the traces and the converter's code are the same).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME can_golden_tshark
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tshark_golden.sh $<TARGET_FILE:candump_to_pcap>
            ${CMAKE_CURRENT_SOURCE_DIR}/golden ${CMAKE_CURRENT_BINARY_DIR}/tshark)
  set_tests_properties(can_golden_tshark PROPERTIES LABELS "unit;can" TIMEOUT 120)
endif()
