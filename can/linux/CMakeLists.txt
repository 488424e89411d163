# can::socketcan (ivpf::can_linux): the Linux binding: a SocketCAN CAN_RAW socket, the master on
# it (SocketBus), the interface's bit rate over rtnetlink. (The namespace is not can::linux:
# `linux` is a predefined macro in GNU C++ modes, see can/linux/socket.hpp.)
ivpf_library(can_linux ALIAS ivpf::can_linux
  SOURCES src/socket.cpp src/socket_bus.cpp src/netlink.cpp
  PUBLIC ivpf::can_master)
