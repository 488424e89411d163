# sim_host/standins: the emulated drives (the plant as the can::device slave's axis) against the
# master, with the golden candump traces of tests/can/golden.
ivpf_add_test(NAME test_sim_standins_drive_emulator SOURCES test_drive_emulator.cpp LIBS sim_standins)
target_include_directories(test_sim_standins_drive_emulator PRIVATE ${PROJECT_SOURCE_DIR}/tests/can)
target_compile_definitions(test_sim_standins_drive_emulator PRIVATE
                           IVPF_GOLDEN_DEFAULT_DIR="${PROJECT_SOURCE_DIR}/tests/can/golden")
# The emulator as each real drive of ${IVPF_REAL_EDS_DIR} under the master planned from the same file.
ivpf_add_test(NAME test_sim_standins_real_drives SOURCES test_real_drives.cpp LIBS sim_standins)
target_compile_definitions(test_sim_standins_real_drives PRIVATE IVPF_REAL_EDS_DIR="${IVPF_REAL_EDS_DIR}")
target_include_directories(test_sim_standins_real_drives PRIVATE ${PROJECT_SOURCE_DIR}/tests/can)  # device_rig.hpp
set_tests_properties(test_sim_standins_real_drives PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: the real drives' EDS files are absent")
