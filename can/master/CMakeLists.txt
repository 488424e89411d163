# can::master (ivpf::can_master): the CiA 402 bus master: each drive's bring-up (SDO client, the
# configuration plan) and cyclic control, SYNC and the master's heartbeat, the obstacle lists, the
# bus load of a configuration. Protocol logic only: time is an argument, frames go to a FrameSink.
ivpf_library(can_master ALIAS ivpf::can_master
  SOURCES src/master.cpp src/cia402_drive.cpp src/drive_config.cpp src/modes.cpp src/startup_fault.cpp src/sdo_client.cpp src/bus_load.cpp
  PUBLIC ivpf::can_protocol)
