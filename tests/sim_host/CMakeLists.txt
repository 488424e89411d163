# sim_host suites: the informed RRT* baseline, the paper tables, the sweep generator.
if(NOT TARGET sim_core)
  return()
endif()
ivpf_add_test(NAME sim_rrt_test SOURCES test_rrt_planner.cpp LIBS sim_core)
if(TARGET sim_experiments)
  ivpf_add_test(NAME sim_experiments_test SOURCES test_experiments.cpp LIBS sim_experiments)
endif()
