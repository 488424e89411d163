# ivpf::field (namespace ivpf): the paper's method, ivpf::step and its stages, the fields, DLS,
# the limits and the parameters.
ivpf_library(ivpf_field ALIAS ivpf::field CYCLE_PATH
  SOURCES src/cell_obstacles.cpp src/parameters.cpp src/attractive_field.cpp src/repulsive_field.cpp src/tangential.cpp
          src/damped_least_squares.cpp src/broad_phase.cpp src/attraction.cpp src/repulsion.cpp
          src/limits.cpp src/controller.cpp
  PUBLIC ivpf::world ivpf::kinematics ivpf::geometry ivpf::hal)
