# ivpf-sim: the host tool. Each subcommand is one cmd_*.cpp.
add_executable(ivpf-sim
  src/main.cpp
  src/cmd_fk.cpp
  src/cmd_ik.cpp
  src/cmd_run.cpp
  src/cmd_distance.cpp
  src/cmd_drives.cpp
  src/cmd_sensor.cpp
  src/drive_loop.cpp
  src/sensor_loop.cpp)
target_include_directories(ivpf-sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ivpf-sim PRIVATE ivpf::kinematics ivpf::geometry CLI11::CLI11 sim_can ivpf::can sim_core)
ivpf_strict(ivpf-sim)
# ivpf-sim e2e: drives, sensor and ivpf-fw as separate processes on a CAN bus (issue 7).
target_sources(ivpf-sim PRIVATE src/cmd_e2e.cpp)
target_link_libraries(ivpf-sim PRIVATE firmware::cycle)

# The drives' plant, shared by the CAN drive emulator and the in-process simulator.
add_library(sim_plant STATIC src/joint_plant.cpp)
target_include_directories(sim_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sim_plant PUBLIC ivpf::kinematics)
ivpf_strict(sim_plant)

# The CAN stand-ins' drives: the CiA 402 drive emulator. Its object dictionary is the shipped EDS,
# compiled in as text and read with the EDS reader (inih). (The sensor's obstacles are a
# scenario's: sim_core.)
if(NOT TARGET can_eds)
  message(FATAL_ERROR "the drive emulator reads its dictionary from an EDS: install inih (libinih-dev)")
endif()
set(IVPF_SHIPPED_EDS ${PROJECT_SOURCE_DIR}/can/eds/ivpf_cia402_drive.eds)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${IVPF_SHIPPED_EDS})
file(READ ${IVPF_SHIPPED_EDS} IVPF_SHIPPED_EDS_TEXT)
configure_file(src/shipped_eds.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/shipped_eds.cpp @ONLY)
add_library(sim_can STATIC src/drive_emulator.cpp src/drive_objects.cpp src/drive_sdo.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/shipped_eds.cpp)
target_include_directories(sim_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sim_can PUBLIC sim_plant ivpf::can_protocol can_eds)
ivpf_strict(sim_can)

# The in-process simulator: scenarios, plant, planners (IVPF, VPF, informed RRT*), metrics.
set(SIM_CORE_SOURCES src/scenario.cpp src/obstacles.cpp src/simulation.cpp src/run_metrics.cpp src/run_recorder.cpp src/sitl.cpp
    sitl/sim_port.cpp)
# The files and the metrics of `ivpf-sim e2e` (the firmware's config and telemetry).
list(APPEND SIM_CORE_SOURCES src/e2e.cpp)
# Results as JSON (nlohmann-json), scene checks before a run, scenario files written back (issue 11).
list(APPEND SIM_CORE_SOURCES src/result_json.cpp src/scene_checks.cpp src/scenario_writer.cpp src/text_file.cpp)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/rrt_planner.cpp)
  list(APPEND SIM_CORE_SOURCES src/rrt_planner.cpp src/rrt_world.cpp src/goal_ik.cpp)
endif()
add_library(sim_core STATIC ${SIM_CORE_SOURCES})
target_include_directories(sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(sim_core SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_include_directories(sim_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/sitl)
target_link_libraries(sim_core PUBLIC ivpf::ivpf sim_plant nlohmann_json::nlohmann_json
                      PRIVATE firmware::executive firmware::app yaml-cpp ${OMPL_LIBRARIES})
ivpf_strict(sim_core)
include(${CMAKE_CURRENT_SOURCE_DIR}/experiments.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/replay.cmake)
