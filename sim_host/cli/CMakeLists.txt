# ivpf-sim: the host tool. Each subcommand is one cmd_*.cpp; e2e.cpp holds the files and the
# metrics of `ivpf-sim e2e` (drives, sensor and ivpf-fw as separate processes on a CAN bus), a
# library of its own so that its unit test (tests/sim_host/cli/test_e2e.cpp) links it.
add_library(sim_cli_e2e STATIC src/e2e.cpp)
target_include_directories(sim_cli_e2e PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sim_cli_e2e PUBLIC sim::sitl sim::report sim::world ivpf::hal
                      PRIVATE firmware::config nlohmann_json::nlohmann_json)
ivpf_strict(sim_cli_e2e)
add_executable(ivpf-sim
  src/main.cpp
  src/cmd_fk.cpp
  src/cmd_ik.cpp
  src/cmd_run.cpp
  src/cmd_paper.cpp
  src/cmd_sweep.cpp
  src/cmd_distance.cpp
  src/cmd_drives.cpp
  src/cmd_sensor.cpp
  src/cmd_e2e.cpp
  src/cmd_lateness.cpp)
target_include_directories(ivpf-sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ivpf-sim PRIVATE sim_cli_e2e sim::experiments sim::sitl sim::report sim::world ivpf::kinematics
                      ivpf::geometry firmware::config CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(ivpf-sim PRIVATE IVPF_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios")
ivpf_strict(ivpf-sim)
