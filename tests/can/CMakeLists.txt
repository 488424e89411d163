# can: unit suites (no kernel needed) and the vcan integration suite (docs/can.md).
ivpf_add_test(NAME test_can_codecs SOURCES test_codecs.cpp LIBS ivpf::can_protocol)
ivpf_add_test(NAME test_can_master SOURCES test_master.cpp LIBS ivpf::can_protocol)
ivpf_add_test(NAME test_can_socket SOURCES test_socket.cpp LIBS ivpf::can)
