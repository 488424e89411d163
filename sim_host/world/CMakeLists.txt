# sim::world (namespace sim): the scenario model (sim/scenario.hpp) and its YAML reader and writer,
# the obstacles' motion, a run's record (sim/run_result.hpp), the drives' plant and the files
# written whole. The parameter sections are read by the firmware's reader (firmware/config/parameter_yaml.hpp).
ivpf_library(sim_world ALIAS sim::world
  SOURCES src/scenario.cpp src/scenario_writer.cpp src/obstacles.cpp src/run_result.cpp src/joint_plant.cpp src/sensor_model.cpp
          src/text_file.cpp
  PUBLIC ivpf::ivpf ivpf::kinematics ivpf::hal
  PRIVATE firmware::config hal::config yaml-cpp)
