# firmware: the cycle logic over hal's in-memory bus and feed (no sleeping), config, envelope.
if(TARGET firmware_core)
  ivpf_add_test(NAME test_firmware_cycle SOURCES test_control_cycle.cpp LIBS firmware_core)
  ivpf_add_test(NAME test_firmware_parts SOURCES test_parts.cpp LIBS firmware_core)
endif()
