# ivpf-sim: the host tool. Each subcommand is one cmd_*.cpp.
add_executable(ivpf-sim
  src/main.cpp
  src/cmd_fk.cpp
  src/cmd_distance.cpp)
target_include_directories(ivpf-sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ivpf-sim PRIVATE ivpf::kinematics ivpf::geometry CLI11::CLI11)
ivpf_strict(ivpf-sim)
