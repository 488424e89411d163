# sim_host: the host simulator and its tools, one folder per library (docs/architecture.md):
#   world/        sim::world        the scenario model, its files, obstacles, the drives' plant
#   report/       sim::report       a run's metrics, result JSON, CSV series, plots, the HTML replay
#   baselines/    sim::baselines    informed RRT* (OMPL)
#   sitl/         sim::sitl         runs: the field alone, the firmware's cycle in the loop, paths
#   experiments/  sim::experiments  the paper's tables and the randomized sweep
#   cli/          ivpf-sim          the host tool, one cmd_*.cpp per subcommand
add_subdirectory(world)
add_subdirectory(report)
add_subdirectory(baselines)
add_subdirectory(sitl)
add_subdirectory(experiments)
# standins/: the CAN stand-ins (drive and sensor processes).

# The CAN stand-ins' drives: the CiA 402 drive emulator. Its object dictionary is the shipped EDS,
# compiled in as text and read with the EDS reader (inih). (The sensor's obstacles are a
# scenario's: sim::world.)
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
target_link_libraries(sim_can PUBLIC sim::world ivpf::can_protocol can_eds)
ivpf_strict(sim_can)

add_subdirectory(cli)
# The CAN stand-ins' loops behind `ivpf-sim drives`, `sensor` and `e2e`.
target_sources(ivpf-sim PRIVATE src/drive_loop.cpp src/sensor_loop.cpp)
target_include_directories(ivpf-sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ivpf-sim PRIVATE sim_can ivpf::can)
