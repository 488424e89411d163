# firmware::config: the configuration file reader and the --target flag.
ivpf_add_test(NAME test_firmware_config SOURCES test_config_file.cpp LIBS firmware::config)
# The cell: section's one reader and writer (fixed shapes and keep-out zones).
ivpf_add_test(NAME test_firmware_cell_yaml SOURCES test_cell_yaml.cpp LIBS firmware::config)
