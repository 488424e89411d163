# firmware::cycle: ControlCycle (watchdogs, tracker, step, safety layer, monitor, the route
# glue), telemetry records, the configuration types and their validation. The cycle path: -O3,
# no heap after start-up, no exceptions, no YAML.
ivpf_library(firmware_cycle ALIAS firmware::cycle CYCLE_PATH
  SOURCES src/config.cpp src/drive_limits.cpp src/obstacle_tracker.cpp src/safety_envelope.cpp src/telemetry.cpp
          src/control_cycle.cpp src/control_cycle_route.cpp src/control_cycle_goals.cpp
  PUBLIC ivpf::ivpf ivpf::hal)
