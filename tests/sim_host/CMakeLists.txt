# sim_host suites: the informed RRT* baseline, the paper tables, the sweep generator.
if(NOT TARGET sim_core)
  return()
endif()
ivpf_add_test(NAME sim_rrt_test SOURCES test_rrt_planner.cpp LIBS sim_core)
if(TARGET sim_experiments)
  ivpf_add_test(NAME sim_experiments_test SOURCES test_experiments.cpp LIBS sim_experiments)
endif()
# The obstacle sensor's scenarios (ivpf-sim sensor, e2e) and the old obstacle file's spellings.
ivpf_add_test(NAME sim_sensor_scenario_test SOURCES test_sensor_scenario.cpp LIBS sim_core ivpf::hal)
ivpf_add_test(NAME sim_scenarios_test SOURCES test_scenarios.cpp LIBS sim_core LABELS scenario)
target_compile_definitions(sim_scenarios_test PRIVATE IVPF_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
# The controller's parameter sections: one reader for the firmware's configuration and the
# scenario files, one spelling per choice (firmware/app/parameter_yaml.hpp).
ivpf_add_test(NAME sim_parameter_yaml_test SOURCES test_parameter_yaml.cpp LIBS sim_core firmware::app)
# Software in the loop (the firmware's cycle in the simulator) and contact accounting (issue 11).
ivpf_add_test(NAME sim_sitl_test SOURCES test_sitl.cpp test_sim_port.cpp LIBS sim_core firmware::executive LABELS scenario)
target_include_directories(sim_sitl_test PRIVATE ${PROJECT_SOURCE_DIR}/sim_host/sitl ${PROJECT_SOURCE_DIR}/sim_host/src)
target_compile_definitions(sim_sitl_test PRIVATE IVPF_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
if(TARGET sim_replay)
  ivpf_add_test(NAME sim_replay_test SOURCES test_replay.cpp LIBS sim_replay)
endif()
if(TARGET sim_experiments AND TARGET sim_replay)
  ivpf_add_test(NAME sim_plots_test SOURCES test_plots.cpp LIBS sim_experiments)
endif()
# The sweep of issue 11 (families, threads, shards, export, scene checks, result JSON); its CLI
# cases run ivpf-sim.
if(TARGET sim_experiments AND TARGET ivpf-sim)
  ivpf_add_test(NAME sim_sweep_test SOURCES test_sweep.cpp LIBS sim_experiments ARGS -xg SweepFamiliesSlow)
  add_test(NAME sim_sweep_families_200_seeds COMMAND sim_sweep_test -g SweepFamiliesSlow)
  set_tests_properties(sim_sweep_families_200_seeds PROPERTIES LABELS slow TIMEOUT 900)
  target_compile_definitions(sim_sweep_test PRIVATE IVPF_SIM_BINARY="$<TARGET_FILE:ivpf-sim>")
  add_dependencies(sim_sweep_test ivpf-sim)
endif()
