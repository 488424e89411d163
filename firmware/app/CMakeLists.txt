# firmware::app: ivpf-fw. The library holds everything but main(): the command line (the config
# file read through firmware::config), start-up, the CAN binding of the executive's port, the threads off the hot path, the systemd
# service (sd_notify, the journal, the CAN interface check; docs/deploy.md). deploy/ holds the
# units and the packaged configuration (cmake/Packaging.cmake).
if(NOT TARGET yaml-cpp)
  find_package(yaml-cpp QUIET)
endif()
ivpf_require_target(yaml-cpp WARNING "firmware: yaml-cpp not found, ivpf-fw not built")

configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/firmware/app/version.hpp @ONLY)
ivpf_library(firmware_app ALIAS firmware::app
  SOURCES src/service.cpp src/cli.cpp src/startup.cpp src/check_bus.cpp src/can_port.cpp src/workers.cpp
  PUBLIC firmware::executive firmware::config ivpf::can_linux Threads::Threads
  PRIVATE yaml-cpp ivpf::world)
target_include_directories(firmware_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
if(TARGET firmware_command)  # the command socket (docs/operate.md)
  target_link_libraries(firmware_app PUBLIC firmware::command)
  target_compile_definitions(firmware_app PUBLIC IVPF_HAVE_COMMAND_SOCKET=1)
endif()
if(TARGET can_config)  # --bus FILE (bus.yml + EDS); needs yaml-cpp and inih
  target_link_libraries(firmware_app PRIVATE can_config)
  target_compile_definitions(firmware_app PRIVATE IVPF_HAVE_BUS_FILE=1)
endif()

add_executable(ivpf-fw src/main.cpp)
target_link_libraries(ivpf-fw PRIVATE firmware::app)
ivpf_strict(ivpf-fw)
