ivpf_add_test(NAME test_hal SOURCES test_hal_memory.cpp LIBS ivpf::hal)
