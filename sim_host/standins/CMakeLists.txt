# sim_standins: the CAN stand-ins `ivpf-sim drives`, `sensor` and e2e run: six emulated CiA 402
# drives (can::device slaves over the plant, with the shipped EDS compiled into can::config as their dictionary)
# and the obstacle sensor publishing a scenario's obstacles, each in its loop on SocketCAN.
if(NOT TARGET can_config)
  message(FATAL_ERROR "the drive emulator reads its dictionary from an EDS: install inih (libinih-dev) and yaml-cpp")
endif()
ivpf_library(sim_standins
  SOURCES src/drive_emulator.cpp src/drive_loop.cpp src/sensor_loop.cpp
  PUBLIC sim::world ivpf::can_device ivpf::can_config ivpf::can_linux
  PRIVATE firmware::cycle)
