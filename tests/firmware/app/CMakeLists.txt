# firmware::app: the service side of ivpf-fw (sd_notify's protocol against a socket bound in the
# test, the journal stream test, the CAN interface check).
ivpf_add_test(NAME test_firmware_app SOURCES test_service.cpp LIBS firmware::app)

# End to end on a live vcan0 (natively or in the qemu VM of tests/can/vcan_runner.sh): drives,
# sensor and ivpf-fw as separate processes, compared with the in-process simulation; a task's
# goals by ivpf-ctl over the firmware's command socket.
if(TARGET ivpf-sim AND TARGET ivpf-fw AND TARGET ivpf-ctl)
  # Every real drive's file of ${IVPF_REAL_EDS_DIR} goes into the VM beside the script (read there,
  # never copied into the project): ivpf-fw and `ivpf-sim drives --eds` as separate processes.
  file(GLOB e2e_real_eds CONFIGURE_DEPENDS ${IVPF_REAL_EDS_DIR}/*.eds ${IVPF_REAL_EDS_DIR}/*.dcf)
  set(e2e_real_eds_extras)
  foreach(f ${e2e_real_eds})
    list(APPEND e2e_real_eds_extras --extra ${f})
  endforeach()
  add_test(NAME fw_e2e_vcan
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/can/vcan_runner.sh --cache ${CMAKE_BINARY_DIR}/vcan-vm
            --extra $<TARGET_FILE:ivpf-sim> --extra $<TARGET_FILE:ivpf-fw> --extra $<TARGET_FILE:ivpf-ctl>
            --extra ${PROJECT_SOURCE_DIR}/scenarios/paper_static_1.yaml
            --extra ${PROJECT_SOURCE_DIR}/scenarios/paper_dynamic_1.yaml
            --extra ${PROJECT_SOURCE_DIR}/scenarios/paper_dynamic_2.yaml
            --extra ${PROJECT_SOURCE_DIR}/scenarios/task_three_goals.yaml ${e2e_real_eds_extras}
            -- ${CMAKE_CURRENT_SOURCE_DIR}/e2e_vcan.sh)
  set_tests_properties(fw_e2e_vcan PROPERTIES LABELS vcan TIMEOUT 1200 RESOURCE_LOCK vcan_vm
    ENVIRONMENT "IVPF_VM_TIMEOUT=1140;IVPF_E2E_BIN=$<TARGET_FILE_DIR:ivpf-sim>;IVPF_E2E_SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios;IVPF_E2E_EDS=${IVPF_REAL_EDS_DIR}")
  if(TEST vcan_suite)
    set_tests_properties(vcan_suite PROPERTIES RESOURCE_LOCK vcan_vm)  # one VM at a time per cache
  endif()
endif()

# ivpf-fw --check-bus as a user runs it (the built binary): the whole plan per drive, every
# problem, the exit code. Host builds only (the binary is run directly).
if(TARGET ivpf-fw AND TARGET can_config AND NOT CMAKE_CROSSCOMPILING)
  ivpf_add_test(NAME test_firmware_check_bus SOURCES test_check_bus.cpp LIBS ivpf::can_config)
  add_dependencies(test_firmware_check_bus ivpf-fw)
  target_compile_definitions(test_firmware_check_bus PRIVATE IVPF_FW_BIN="$<TARGET_FILE:ivpf-fw>"
                             IVPF_CAN_DIR="${PROJECT_SOURCE_DIR}/can" IVPF_REAL_EDS_DIR="${IVPF_REAL_EDS_DIR}")
endif()
