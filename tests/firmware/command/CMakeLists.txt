# firmware::command: the protocol's parser on good and bad lines, the server over a temporary
# socket path with the cycle on hal's in-memory bus and feed, both driven from the test's thread
# (a poll round, a cycle, in turn: no sleeping, no timing).
ivpf_add_test(NAME test_firmware_command SOURCES test_protocol.cpp test_server.cpp LIBS firmware::command)
target_include_directories(test_firmware_command PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
