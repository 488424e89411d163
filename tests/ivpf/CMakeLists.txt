if(NOT TARGET ivpf::ivpf)
  return()
endif()
ivpf_add_test(NAME test_ivpf_fields SOURCES test_fields.cpp test_repulsive_gradient.cpp
  LIBS ivpf::ivpf)
ivpf_add_test(NAME test_ivpf_dls SOURCES test_dls.cpp LIBS ivpf::ivpf)
ivpf_add_test(NAME test_ivpf_controller SOURCES test_controller.cpp test_local_minimum.cpp
  LIBS ivpf::ivpf)
ivpf_add_test(NAME test_ivpf_safety SOURCES test_safety_filter.cpp LIBS ivpf::ivpf TIMEOUT 600)
if(CMAKE_CROSSCOMPILING)
  target_compile_definitions(test_ivpf_safety PRIVATE IVPF_EMULATED_TARGET=1)  # runs under qemu-user
endif()
ivpf_add_test(NAME test_ivpf_qp SOURCES test_qp.cpp LIBS ivpf::ivpf)
ivpf_add_test(NAME test_ivpf_route SOURCES test_route.cpp LIBS ivpf::ivpf)
