# firmware::executive: the cyclic executive over hal::MonotonicClock and its CyclePort (the bus
# phases), the exit policy, the report, the service-manager link and the route planner service
# (docs/firmware.md, "The cycle"). No CAN: the tests and the simulator run it on a hal::ManualClock.
ivpf_library(firmware_executive ALIAS firmware::executive CYCLE_PATH
  SOURCES src/executive.cpp src/exit_policy.cpp src/log.cpp src/report.cpp src/route_service.cpp
  PUBLIC firmware::cycle)
