# can::co (ivpf::can_protocol): CANopen as both ends speak it: frames, the CiA 301 codecs (NMT,
# SYNC, heartbeat, EMCY, SDO), the PDO mapping and sensor frames, the CiA 402 profile and its
# units, the candump trace format. Pure: no kernel, no I/O but a candump log's FILE*.
ivpf_library(can_protocol ALIAS ivpf::can_protocol
  SOURCES src/canopen.cpp src/sdo_frame.cpp src/mapping.cpp src/cia402.cpp src/candump.cpp
  PUBLIC ivpf::hal)
