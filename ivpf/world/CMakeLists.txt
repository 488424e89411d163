# ivpf::world: the arm's bodies at q, its clearance, certified motion and the IK goal search.
ivpf_library(ivpf_world ALIAS ivpf::world CYCLE_PATH
  SOURCES src/bodies.cpp src/self.cpp src/arm_world.cpp src/ik.cpp src/goal_search.cpp src/goal_check.cpp
  PUBLIC ivpf::kinematics ivpf::geometry)
