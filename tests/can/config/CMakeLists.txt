# can/config: the bus file and the EDS reader (and the device dictionary it gives).
if(TARGET can_config)
  ivpf_add_test(NAME test_can_config_bus_file SOURCES test_bus_file.cpp LIBS ivpf::can_config)
  target_compile_definitions(test_can_config_bus_file PRIVATE IVPF_CAN_DIR="${PROJECT_SOURCE_DIR}/can")
  ivpf_add_test(NAME test_can_config_plan_refusals SOURCES test_plan_refusals.cpp LIBS ivpf::can_config)
  target_compile_definitions(test_can_config_plan_refusals PRIVATE IVPF_CAN_DIR="${PROJECT_SOURCE_DIR}/can")
  ivpf_add_test(NAME test_can_config_eds SOURCES test_eds.cpp LIBS ivpf::can_config)
  target_include_directories(test_can_config_eds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_definitions(test_can_config_eds PRIVATE IVPF_CAN_DIR="${PROJECT_SOURCE_DIR}/can")
endif()
# The four real drives' files of ${IVPF_REAL_EDS_DIR}: read, planned and accepted offline, each with
# its mode (skipped, loudly, where the folder is absent).
if(TARGET can_config)
  ivpf_add_test(NAME test_can_config_real_drives SOURCES test_real_drives.cpp LIBS ivpf::can_config)
  target_compile_definitions(test_can_config_real_drives PRIVATE IVPF_REAL_EDS_DIR="${IVPF_REAL_EDS_DIR}"
                             IVPF_CAN_DIR="${PROJECT_SOURCE_DIR}/can")
  target_include_directories(test_can_config_real_drives PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)  # device_rig.hpp
  set_tests_properties(test_can_config_real_drives PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: the real drives' EDS files are absent")
endif()
