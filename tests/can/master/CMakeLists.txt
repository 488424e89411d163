# can/master: the bus master against scripted drives, its bus load, its SDO client against a
# can::device slave, and the firmware's cycle over the master and six emulated drives.
ivpf_add_test(NAME test_can_master SOURCES test_master.cpp LIBS ivpf::can_master)
ivpf_add_test(NAME test_can_master_bus_load SOURCES test_bus_load.cpp LIBS ivpf::can_master)
target_compile_definitions(test_can_master_bus_load PRIVATE IVPF_DBC_PATH="${PROJECT_SOURCE_DIR}/can/ivpf.dbc"
                          IVPF_GOLDEN_DEFAULT_DIR="${IVPF_CAN_GOLDEN_DIR}")
if(TARGET can_config)
  ivpf_add_test(NAME test_can_master_sdo_client SOURCES test_sdo_client.cpp LIBS ivpf::can_master ivpf::can_config)
  target_include_directories(test_can_master_sdo_client PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_definitions(test_can_master_sdo_client PRIVATE IVPF_GOLDEN_DEFAULT_DIR="${IVPF_CAN_GOLDEN_DIR}"
                             IVPF_CAN_DIR="${PROJECT_SOURCE_DIR}/can")
endif()
if(TARGET sim_standins AND TARGET firmware_cycle)
  ivpf_add_test(NAME test_can_master_firmware_over_can SOURCES test_firmware_over_can.cpp
                LIBS firmware::cycle sim_standins)
  target_include_directories(test_can_master_firmware_over_can PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
endif()
ivpf_add_test(NAME test_can_master_modes SOURCES test_modes.cpp LIBS ivpf::can_master)
target_include_directories(test_can_master_modes PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)  # device_rig.hpp
