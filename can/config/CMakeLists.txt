# can::config (ivpf::can_config): the start-up readers: the bus configuration file (YAML,
# yaml-cpp) and the EDS reader (inih) with its check of the master's plan and the dictionary a
# device serves. Outside the cycle path; built where both yaml-cpp and inih are found.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(INIH QUIET IMPORTED_TARGET inih)
endif()
if(INIH_FOUND AND TARGET yaml-cpp)
  # The shipped EDS compiled in (can::config::shipped_eds_text), re-generated when the file changes.
  set(IVPF_SHIPPED_EDS ${PROJECT_SOURCE_DIR}/can/eds/ivpf_cia402_drive.eds)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${IVPF_SHIPPED_EDS})
  file(READ ${IVPF_SHIPPED_EDS} IVPF_SHIPPED_EDS_TEXT)
  configure_file(src/shipped_eds.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/shipped_eds.cpp @ONLY)
  ivpf_library(can_config ALIAS ivpf::can_config
    SOURCES src/bus_file.cpp src/eds.cpp src/eds_check.cpp src/drive_plan.cpp src/device_dictionary.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/shipped_eds.cpp
    PUBLIC ivpf::can_master ivpf::can_device
    PRIVATE hal::config PkgConfig::INIH yaml-cpp)
endif()
# Real drives' EDS/DCF files (../shared/eds beside the project, read by the interoperability tests;
# never copied into the project). A clone without them skips those tests loudly.
set(IVPF_REAL_EDS_DIR "${PROJECT_SOURCE_DIR}/../shared/eds" CACHE PATH
    "folder of the real drives' EDS/DCF files (maxon EPOS4, ZeroErr eDriver, Pilz PRBT, ros2_canopen's slave)")
