# can: one folder per library of can/ (docs/can.md), each registering its suites; what they share
# stays here: the golden candump traces (golden/), their helpers (trace.hpp), the device rig
# (device_rig.hpp), the vcan runner and the tshark check of the traces.
set(IVPF_CAN_GOLDEN_DIR ${CMAKE_CURRENT_SOURCE_DIR}/golden)
foreach(lib protocol master device linux config)
  add_subdirectory(${lib})
endforeach()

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
