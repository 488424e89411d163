# sim::sitl: a scenario run in process: the field alone, the firmware's own cycle in the loop over
# hal's in-memory bus on a simulated clock, or a planned path executed open loop; the plant and the
# metrics every run shares (run_recorder.hpp) and the checks of a scene before it runs.
ivpf_library(sim_sitl ALIAS sim::sitl
  SOURCES src/simulation.cpp src/sitl.cpp src/run_recorder.cpp src/scene_checks.cpp src/sim_port.cpp
  PUBLIC sim::world sim::report sim::baselines
  PRIVATE firmware::executive firmware::app)
