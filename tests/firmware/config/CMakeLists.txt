# firmware::config: the configuration file reader and the --target flag.
ivpf_add_test(NAME test_firmware_config SOURCES test_config_file.cpp LIBS firmware::config)
