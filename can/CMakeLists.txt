# can: SocketCAN, the CANopen codecs, the CiA 402 master and the CAN-backed hal (docs/can.md).
# can_protocol is pure (no kernel, no I/O) so the firmware's tests and the emulators can use it
# anywhere; can_socket adds SocketCAN.
ivpf_library(can_protocol ALIAS ivpf::can_protocol
  SOURCES src/canopen.cpp src/sdo_frame.cpp src/mapping.cpp src/master.cpp src/cia402_drive.cpp
          src/drive_config.cpp src/sdo_client.cpp src/candump.cpp src/bus_load.cpp
  PUBLIC ivpf::hal)
ivpf_library(can_socket ALIAS ivpf::can
  SOURCES src/socket.cpp src/socket_bus.cpp src/netlink.cpp
  PUBLIC can_protocol)

# The bus configuration file (YAML, ros2_canopen's bus.yml convention) and the EDS reader (inih):
# start-up only, so outside can_protocol. Built where yaml-cpp and inih are found.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(INIH QUIET IMPORTED_TARGET inih)
endif()
if(INIH_FOUND)
  # The EDS reader alone: the master's start-up check and the drive emulator's dictionary.
  add_library(can_eds STATIC src/eds.cpp)
  target_link_libraries(can_eds PUBLIC can_protocol PRIVATE PkgConfig::INIH)
  ivpf_strict(can_eds)
endif()
if(TARGET yaml-cpp AND TARGET can_eds)
  add_library(can_config STATIC src/bus_file.cpp)
  add_library(ivpf::can_config ALIAS can_config)
  target_link_libraries(can_config PUBLIC can_eds PRIVATE yaml-cpp)
  ivpf_strict(can_config)
endif()
