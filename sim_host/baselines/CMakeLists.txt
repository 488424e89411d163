# sim::baselines: the planners the paper compares IVPF with that are not IVPF: informed RRT*
# (OMPL), its goal configuration by inverse kinematics and its validity test.
ivpf_library(sim_baselines ALIAS sim::baselines
  SOURCES src/rrt_planner.cpp src/rrt_world.cpp src/goal_ik.cpp
  PUBLIC sim::world
  PRIVATE ${OMPL_LIBRARIES})
target_include_directories(sim_baselines SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
