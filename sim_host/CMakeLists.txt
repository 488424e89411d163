# ivpf-sim: the host tool. Each subcommand is one cmd_*.cpp.
add_executable(ivpf-sim
  src/main.cpp
  src/cmd_fk.cpp
  src/cmd_distance.cpp
  src/cmd_drives.cpp
  src/cmd_sensor.cpp)
target_include_directories(ivpf-sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ivpf-sim PRIVATE ivpf::kinematics ivpf::geometry CLI11::CLI11 sim_can ivpf::can)
ivpf_strict(ivpf-sim)

# The drives' plant, shared by the CAN drive emulator and the in-process simulator.
add_library(sim_plant STATIC src/joint_plant.cpp)
target_include_directories(sim_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sim_plant PUBLIC ivpf::kinematics)
ivpf_strict(sim_plant)

# The CAN stand-ins: CiA 402 drive emulator, obstacle scenario parser (yaml-cpp).
add_library(sim_can STATIC src/drive_emulator.cpp src/obstacle_scenario.cpp)
target_include_directories(sim_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sim_can PUBLIC sim_plant ivpf::can_protocol PRIVATE yaml-cpp)
ivpf_strict(sim_can)
