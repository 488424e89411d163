# ivpf/'s suites, one folder per library. geometry/ needs only the distance engine.
add_subdirectory(geometry)
if(NOT TARGET ivpf::ivpf)
  return()
endif()
add_subdirectory(world)
add_subdirectory(field)
add_subdirectory(safety)
add_subdirectory(route)
