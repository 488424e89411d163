# can: CANopen (docs/can.md), one library per folder, each on the ones below it:
#   protocol/  can::co         frames, CiA 301 codecs, PDO mapping, the CiA 402 profile and units
#   master/    can::master     the CiA 402 bus master            (on protocol)
#   device/    can::device     the CiA 402 slave over an axis     (on protocol)
#   linux/     can::socketcan  SocketCAN, the master on a socket, rtnetlink   (on master)
#   config/    can::config     bus file and EDS reader, start-up only          (on master, device)
add_subdirectory(protocol)
add_subdirectory(master)
add_subdirectory(device)
add_subdirectory(linux)
add_subdirectory(config)
