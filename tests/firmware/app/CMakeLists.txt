# firmware::app: the service side of ivpf-fw (sd_notify's protocol against a socket bound in the
# test, the journal stream test, the CAN interface check).
ivpf_add_test(NAME test_firmware_app SOURCES test_service.cpp LIBS firmware::app)

# End to end on a live vcan0 (natively or in the qemu VM of tests/can/vcan_runner.sh): drives,
# sensor and ivpf-fw as separate processes, compared with the in-process simulation.
if(TARGET ivpf-sim AND TARGET ivpf-fw)
  add_test(NAME fw_e2e_vcan
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/can/vcan_runner.sh --cache ${CMAKE_BINARY_DIR}/vcan-vm
            --extra $<TARGET_FILE:ivpf-sim> --extra $<TARGET_FILE:ivpf-fw>
            --extra ${PROJECT_SOURCE_DIR}/scenarios/paper_static_1.yaml
            --extra ${PROJECT_SOURCE_DIR}/scenarios/paper_dynamic_1.yaml
            --extra ${PROJECT_SOURCE_DIR}/scenarios/paper_dynamic_2.yaml
            -- ${CMAKE_CURRENT_SOURCE_DIR}/e2e_vcan.sh)
  set_tests_properties(fw_e2e_vcan PROPERTIES LABELS vcan TIMEOUT 900 RESOURCE_LOCK vcan_vm
    ENVIRONMENT "IVPF_VM_TIMEOUT=840;IVPF_E2E_BIN=$<TARGET_FILE_DIR:ivpf-sim>;IVPF_E2E_SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios")
  if(TEST vcan_suite)
    set_tests_properties(vcan_suite PROPERTIES RESOURCE_LOCK vcan_vm)  # one VM at a time per cache
  endif()
endif()
