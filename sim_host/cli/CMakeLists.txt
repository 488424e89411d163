# ivpf-sim: the host tool. Each subcommand is one cmd_*.cpp; e2e.cpp holds the files and the
# metrics of `ivpf-sim e2e` (drives, sensor and ivpf-fw as separate processes on a CAN bus).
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
  src/cmd_lateness.cpp
  src/e2e.cpp)
target_include_directories(ivpf-sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ivpf-sim PRIVATE sim::experiments sim::sitl sim::report sim::world ivpf::kinematics
                      ivpf::geometry firmware::config CLI11::CLI11)
target_compile_definitions(ivpf-sim PRIVATE IVPF_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios")
ivpf_strict(ivpf-sim)
