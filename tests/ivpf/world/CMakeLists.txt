ivpf_add_test(NAME test_ivpf_world SOURCES test_arm_world.cpp test_goal_search.cpp test_goal_check.cpp test_self.cpp LIBS ivpf::world
  TIMEOUT 600)
if(CMAKE_CROSSCOMPILING)
  target_compile_definitions(test_ivpf_world PRIVATE IVPF_EMULATED_TARGET=1)  # runs under qemu-user: fewer samples
endif()
