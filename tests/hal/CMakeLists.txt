ivpf_add_test(NAME test_hal SOURCES test_hal_memory.cpp LIBS ivpf::hal)
if(TARGET hal_config)
  ivpf_add_test(NAME test_hal_config SOURCES config/test_reader.cpp LIBS hal::config)
endif()
