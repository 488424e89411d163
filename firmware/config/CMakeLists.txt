# firmware::config: the readers of the firmware's configuration file (ivpf-fw.yaml) and of the
# controller's parameter sections (ivpf:, safety:, route:), which the scenario files share, into
# the config types of firmware::cycle. Start-up only (it allocates and links yaml-cpp); nothing on
# the cycle path links it. ivpf-fw (firmware::app) and the simulator's scenario reader use it.
if(NOT TARGET yaml-cpp)
  find_package(yaml-cpp QUIET)
endif()
ivpf_require_target(yaml-cpp WARNING "firmware: yaml-cpp not found, the config reader and ivpf-fw not built")
ivpf_library(firmware_config ALIAS firmware::config
  SOURCES src/config_file.cpp src/parameter_yaml.cpp src/cell_yaml.cpp
  PUBLIC firmware::cycle ivpf::hal
  PRIVATE hal::config yaml-cpp)
