# sim_host/standins: the emulated drives (the plant as the can::device slave's axis) against the
# master, with the golden candump traces of tests/can/golden.
ivpf_add_test(NAME test_sim_standins_drive_emulator SOURCES test_drive_emulator.cpp LIBS sim_standins)
target_include_directories(test_sim_standins_drive_emulator PRIVATE ${PROJECT_SOURCE_DIR}/tests/can)
target_compile_definitions(test_sim_standins_drive_emulator PRIVATE
                           IVPF_GOLDEN_DEFAULT_DIR="${PROJECT_SOURCE_DIR}/tests/can/golden")
