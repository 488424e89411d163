# sim_host suites: the informed RRT* baseline, the paper tables, the sweep generator.
if(NOT TARGET sim_core)
  return()
endif()
ivpf_add_test(NAME sim_rrt_test SOURCES test_rrt_planner.cpp LIBS sim_core)
if(TARGET sim_experiments)
  ivpf_add_test(NAME sim_experiments_test SOURCES test_experiments.cpp LIBS sim_experiments)
endif()
ivpf_add_test(NAME sim_scenarios_test SOURCES test_scenarios.cpp LIBS sim_core LABELS scenario)
target_compile_definitions(sim_scenarios_test PRIVATE IVPF_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
# Software in the loop (the firmware's cycle in the simulator) and contact accounting (issue 11).
ivpf_add_test(NAME sim_sitl_test SOURCES test_sitl.cpp LIBS sim_core LABELS scenario)
target_compile_definitions(sim_sitl_test PRIVATE IVPF_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
