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
# The sweep of issue 11 (families, threads, shards, export, scene checks, result JSON); its CLI
# cases run ivpf-sim.
if(TARGET sim_experiments AND TARGET ivpf-sim)
  ivpf_add_test(NAME sim_sweep_test SOURCES test_sweep.cpp LIBS sim_experiments ARGS -xg SweepFamiliesSlow)
  add_test(NAME sim_sweep_families_200_seeds COMMAND sim_sweep_test -g SweepFamiliesSlow)
  set_tests_properties(sim_sweep_families_200_seeds PROPERTIES LABELS slow TIMEOUT 900)
  target_compile_definitions(sim_sweep_test PRIVATE IVPF_SIM_BINARY="$<TARGET_FILE:ivpf-sim>")
  add_dependencies(sim_sweep_test ivpf-sim)
endif()
