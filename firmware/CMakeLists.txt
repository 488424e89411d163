# firmware: the control program for the onboard computer (docs/firmware.md), one library per
# folder: cycle/ (the cycle logic over the hal interfaces and the configuration types; no CAN,
# no clock, no I/O, no parser), executive/ (the cyclic loop over a clock and a CyclePort, its exit
# rules, its report, the route planner service), config/ (the readers of the configuration file and
# of the parameter sections the scenario files share), app/ (ivpf-fw: the command line, start-up,
# the CAN port, the threads, the systemd service), command/ (the command socket: its protocol and
# server thread; needs nlohmann-json), ctl/ (ivpf-ctl, its client; CLI11).
ivpf_require_target(ivpf::ivpf STATUS "firmware: the controller is not built, firmware skipped")
add_subdirectory(cycle)
add_subdirectory(executive)
add_subdirectory(config)
if(TARGET nlohmann_json::nlohmann_json)
  add_subdirectory(command)
else()
  message(WARNING "firmware: nlohmann-json not found, ivpf-fw built without its command socket")
endif()
add_subdirectory(app)
if(TARGET firmware_command)
  add_subdirectory(ctl)
endif()
