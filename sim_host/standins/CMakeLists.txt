# sim_standins: the CAN stand-ins `ivpf-sim drives`, `sensor` and e2e run: six emulated CiA 402
# drives (can::device slaves over the plant, with the shipped EDS compiled in as their dictionary)
# and the obstacle sensor publishing a scenario's obstacles, each in its loop on SocketCAN.
if(NOT TARGET can_config)
  message(FATAL_ERROR "the drive emulator reads its dictionary from an EDS: install inih (libinih-dev) and yaml-cpp")
endif()
set(IVPF_SHIPPED_EDS ${PROJECT_SOURCE_DIR}/can/eds/ivpf_cia402_drive.eds)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${IVPF_SHIPPED_EDS})
file(READ ${IVPF_SHIPPED_EDS} IVPF_SHIPPED_EDS_TEXT)
configure_file(src/shipped_eds.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/shipped_eds.cpp @ONLY)
ivpf_library(sim_standins
  SOURCES src/drive_emulator.cpp ${CMAKE_CURRENT_BINARY_DIR}/shipped_eds.cpp src/drive_loop.cpp src/sensor_loop.cpp
  PUBLIC sim::world ivpf::can_device ivpf::can_config ivpf::can_linux)
