# ivpf::route: the way round a stall, the route planner and the route follower.
ivpf_library(ivpf_route ALIAS ivpf::route CYCLE_PATH
  SOURCES src/route.cpp src/route_planner.cpp src/route_follower.cpp
  PUBLIC ivpf::field ivpf::world ivpf::hal)
