# can::device (ivpf::can_device): the device side of CANopen: a CiA 402 slave with its object
# dictionary and SDO server, over an abstract axis (the simulator's plant is one). No I/O.
ivpf_library(can_device ALIAS ivpf::can_device
  SOURCES src/cia402_slave.cpp src/objects.cpp src/sdo_server.cpp
  PUBLIC ivpf::can_protocol)
