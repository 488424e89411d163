# firmware::cycle over hal's in-memory bus and feed, time passed in (no sleeping): start-up,
# watchdogs, faults, recovery, the safety layer, the route glue; the tracker, the separation
# monitor, the telemetry ring, the bus file's joint limits.
ivpf_add_test(NAME test_firmware_cycle
  SOURCES test_control_cycle.cpp test_obstacle_tracker.cpp test_safety_envelope.cpp test_telemetry.cpp
          test_drive_limits.cpp test_goal_queue.cpp
  LIBS firmware::cycle)
target_include_directories(test_firmware_cycle PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
