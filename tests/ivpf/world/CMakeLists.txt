ivpf_add_test(NAME test_ivpf_world SOURCES test_arm_world.cpp test_goal_search.cpp test_self.cpp LIBS ivpf::world)
