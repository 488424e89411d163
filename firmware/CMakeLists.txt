# firmware: the control program for the onboard computer (docs/firmware.md).
# firmware_core is the cycle logic over the hal interfaces (no CAN, no clock, no I/O on the cycle
# path) plus configuration; ivpf-fw binds it to the CAN master and the Linux clock.
ivpf_require_target(ivpf::ivpf STATUS "firmware: the controller is not built, firmware skipped")
if(NOT TARGET yaml-cpp)
  find_package(yaml-cpp QUIET)
endif()
ivpf_require_target(yaml-cpp WARNING "firmware: yaml-cpp not found, ivpf-fw not built")

ivpf_library(firmware_core ALIAS ivpf::firmware CYCLE_PATH
  SOURCES src/config.cpp src/parameter_yaml.cpp src/drive_limits.cpp src/obstacle_tracker.cpp
          src/safety_envelope.cpp src/telemetry.cpp src/control_cycle.cpp src/control_cycle_route.cpp
  PUBLIC ivpf::ivpf ivpf::hal
  PRIVATE yaml-cpp)

# What ivpf-fw needs as a systemd service: sd_notify's protocol and the watchdog schedule, the
# journal's priority prefixes, the CAN interface check (firmware/service.hpp, docs/deploy.md).
ivpf_library(firmware_service SOURCES src/service.cpp PUBLIC ivpf::hal)  # hal::Result
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/firmware/version.hpp @ONLY)

# The cyclic executive over hal::MonotonicClock and its port (the bus phases), the exit policy,
# the report (docs/firmware.md, "The cycle"): no CAN, so the tests run it on a hal::ManualClock.
add_library(firmware_executive STATIC src/executive.cpp src/report.cpp)
target_link_libraries(firmware_executive PUBLIC firmware_core firmware_service)
ivpf_strict(firmware_executive)
ivpf_cycle_path(firmware_executive)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  # main() wires; fw/: the command line, start-up, the CAN port, the threads.
  add_executable(ivpf-fw src/main.cpp src/fw/cli.cpp src/fw/startup.cpp src/fw/can_port.cpp src/fw/workers.cpp)
  target_include_directories(ivpf-fw PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(ivpf-fw PRIVATE firmware_executive ivpf::can_linux Threads::Threads)
  if(TARGET can_config)  # --bus FILE (bus.yml + EDS); needs yaml-cpp and inih
    target_link_libraries(ivpf-fw PRIVATE can_config)
    target_compile_definitions(ivpf-fw PRIVATE IVPF_HAVE_BUS_FILE=1)
  endif()
  ivpf_strict(ivpf-fw)
endif()
