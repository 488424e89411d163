# firmware::executive on a hal::ManualClock and a port over the in-memory bus: the loop, its exit
# policy, the route planner service.
ivpf_add_test(NAME test_firmware_executive SOURCES test_executive.cpp test_service_link.cpp LIBS firmware::executive)
target_include_directories(test_firmware_executive PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
