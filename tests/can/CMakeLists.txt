# can: unit suites (no kernel needed) and the vcan integration suite (docs/can.md).
ivpf_add_test(NAME test_can_codecs SOURCES test_codecs.cpp LIBS ivpf::can_protocol)
ivpf_add_test(NAME test_can_master SOURCES test_master.cpp LIBS ivpf::can_protocol)
ivpf_add_test(NAME test_can_socket SOURCES test_socket.cpp LIBS ivpf::can)
if(TARGET sim_can)
  ivpf_add_test(NAME test_can_emulator SOURCES test_emulator.cpp LIBS sim_can ivpf::can_protocol)
  target_compile_definitions(test_can_emulator PRIVATE IVPF_GOLDEN_DEFAULT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
endif()
