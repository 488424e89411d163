# ivpf-ctl (firmware::ctl::run_ctl) in process against the command server on a temporary socket
# path, the cycle on hal's in-memory bus and feed in a thread of its own: the outcome of each
# command (its exit code and what it printed), never how long it took.
if(NOT TARGET yaml-cpp)
  find_package(yaml-cpp QUIET)
endif()
ivpf_add_test(NAME test_firmware_ctl SOURCES test_ctl.cpp LIBS firmware::ctl firmware::command)
target_include_directories(test_firmware_ctl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(test_firmware_ctl PRIVATE yaml-cpp)
