ivpf_add_test(NAME test_ivpf_safety SOURCES test_safety_filter.cpp test_self_dampers.cpp LIBS ivpf::safety TIMEOUT 600)
if(CMAKE_CROSSCOMPILING)
  target_compile_definitions(test_ivpf_safety PRIVATE IVPF_EMULATED_TARGET=1)  # runs under qemu-user
endif()
ivpf_add_test(NAME test_ivpf_qp SOURCES test_qp.cpp LIBS ivpf::safety)
