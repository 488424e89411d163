# ivpf/: the algorithm. geometry/ is the distance engine; the rest is the controller.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/geometry/CMakeLists.txt)
  add_subdirectory(geometry)
endif()

ivpf_require_target(ivpf::geometry STATUS "ivpf: distance engine not present yet, controller not built")

ivpf_library(ivpf ALIAS ivpf::ivpf CYCLE_PATH
  SOURCES src/parameters.cpp src/attractive_field.cpp src/repulsive_field.cpp src/tangential.cpp
          src/damped_least_squares.cpp src/broad_phase.cpp src/attraction.cpp src/repulsion.cpp
          src/limits.cpp src/controller.cpp src/qp.cpp src/qp_factor.cpp src/safety_filter.cpp src/ik.cpp
          src/route.cpp src/arm_world.cpp src/route_planner.cpp src/route_follower.cpp
  PUBLIC ivpf::kinematics ivpf::geometry ivpf::hal)
