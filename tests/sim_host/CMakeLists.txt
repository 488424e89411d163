# sim_host suites, one folder per library of sim_host/ (world, report, baselines, sitl, experiments,
# cli), one test_<unit>.cpp per unit.
if(NOT TARGET sim_world)
  return()
endif()
add_subdirectory(standins)

# world: the scenario files, the controller's parameter sections in them, the sensor's view.
ivpf_add_test(NAME test_sim_scenario SOURCES world/test_scenario.cpp LIBS sim::world LABELS scenario)
target_compile_definitions(test_sim_scenario PRIVATE IVPF_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
# One reader for the firmware's configuration and the scenario files (firmware/config/parameter_yaml.hpp).
ivpf_add_test(NAME test_sim_parameter_yaml SOURCES world/test_parameter_yaml.cpp LIBS sim::world firmware::config)
ivpf_add_test(NAME test_sim_sensor SOURCES world/test_sensor.cpp LIBS sim::world ivpf::hal)

# report: the result JSON, the HTML replay, the gnuplot figures.
ivpf_add_test(NAME test_sim_result_json SOURCES report/test_result_json.cpp LIBS sim::report)
ivpf_add_test(NAME test_sim_replay SOURCES report/test_replay.cpp LIBS sim::report sim::sitl)
ivpf_add_test(NAME test_sim_plots SOURCES report/test_plots.cpp LIBS sim::report)

# baselines: informed RRT*.
ivpf_add_test(NAME test_sim_rrt_planner SOURCES baselines/test_rrt_planner.cpp LIBS sim::baselines)

# sitl: the paper's experiments run in process, the firmware's cycle in the loop and contact
# accounting, the scene checks.
ivpf_add_test(NAME test_sim_simulation SOURCES sitl/test_simulation.cpp LIBS sim::sitl LABELS scenario)
target_compile_definitions(test_sim_simulation PRIVATE IVPF_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
ivpf_add_test(NAME test_sim_sitl SOURCES sitl/test_task.cpp sitl/test_sitl.cpp sitl/test_sim_port.cpp LIBS sim::sitl firmware::executive
              LABELS scenario)
target_include_directories(test_sim_sitl PRIVATE ${PROJECT_SOURCE_DIR}/sim_host/sitl/src)
target_compile_definitions(test_sim_sitl PRIVATE IVPF_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
ivpf_add_test(NAME test_sim_scene_checks SOURCES sitl/test_scene_checks.cpp LIBS sim::sitl)

# experiments: the paper tables; the sweep (families, threads, shards, export). The 200-seed
# family check is label slow.
ivpf_add_test(NAME test_sim_paper SOURCES experiments/test_paper.cpp LIBS sim::experiments)
ivpf_add_test(NAME test_sim_sweep SOURCES experiments/test_sweep.cpp LIBS sim::experiments ARGS -xg SweepFamiliesSlow)
add_test(NAME test_sim_sweep_families_200_seeds COMMAND test_sim_sweep -g SweepFamiliesSlow)
set_tests_properties(test_sim_sweep_families_200_seeds PROPERTIES LABELS slow TIMEOUT 900)

# cli: ivpf-sim run as a user runs it.
if(TARGET ivpf-sim)
  ivpf_add_test(NAME test_sim_cmd_run SOURCES cli/test_cmd_run.cpp LIBS sim::world ivpf::kinematics)
  target_compile_definitions(test_sim_cmd_run PRIVATE IVPF_SIM_BINARY="$<TARGET_FILE:ivpf-sim>")
  add_dependencies(test_sim_cmd_run ivpf-sim)
  # `ivpf-sim fk` and `ik` (output values, exit codes, help; the URDF chain in KDL as the oracle).
  ivpf_add_test(NAME test_sim_cmd_fk SOURCES cli/test_cmd_fk.cpp LIBS kinematics_kdl_oracle)
  # `ivpf-sim distance`.
  ivpf_add_test(NAME test_sim_cmd_distance SOURCES cli/test_cmd_distance.cpp LIBS nlohmann_json::nlohmann_json)
  # `ivpf-sim e2e`'s task: the firmware's configuration, the goals file, ivpf-ctl's lines, the
  # legs' metrics and their comparison (no bus: fw_e2e_vcan runs the processes).
  ivpf_add_test(NAME test_sim_e2e SOURCES cli/test_e2e.cpp LIBS sim_cli_e2e firmware::config)
  foreach(t test_sim_cmd_fk test_sim_cmd_distance)
    target_compile_definitions(${t} PRIVATE IVPF_SIM_BINARY="$<TARGET_FILE:ivpf-sim>")
    add_dependencies(${t} ivpf-sim)
  endforeach()
endif()
# scene_fixture.hpp, shared by the suites above.
foreach(t test_sim_scene_checks test_sim_cmd_run)
  if(TARGET ${t})
    target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
endforeach()
