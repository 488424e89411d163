# can/device: the CiA 402 slave over a test axis, serving the shipped EDS.
if(TARGET can_config)
  ivpf_add_test(NAME test_can_device_cia402_slave SOURCES test_cia402_slave.cpp LIBS ivpf::can_device ivpf::can_master
                ivpf::can_config)
  target_include_directories(test_can_device_cia402_slave PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_definitions(test_can_device_cia402_slave PRIVATE IVPF_CAN_DIR="${PROJECT_SOURCE_DIR}/can")
endif()
