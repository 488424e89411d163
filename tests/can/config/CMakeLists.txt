# can/config: the bus file and the EDS reader (and the device dictionary it gives).
if(TARGET can_config)
  ivpf_add_test(NAME test_can_config_bus_file SOURCES test_bus_file.cpp LIBS ivpf::can_config)
  target_compile_definitions(test_can_config_bus_file PRIVATE IVPF_CAN_DIR="${PROJECT_SOURCE_DIR}/can")
  ivpf_add_test(NAME test_can_config_eds SOURCES test_eds.cpp LIBS ivpf::can_config)
  target_include_directories(test_can_config_eds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_definitions(test_can_config_eds PRIVATE IVPF_CAN_DIR="${PROJECT_SOURCE_DIR}/can")
endif()
