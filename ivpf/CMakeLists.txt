# ivpf/: the algorithm, one library per folder (docs/architecture.md):
#   geometry/  shapes and distances            world/  the arm's bodies, clearance, motion, IK
#   field/     the paper's method (ivpf::step) safety/ the safety layer and its QP
#   route/     the way round a stall
# ivpf::ivpf links them all, for the firmware and the simulator.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/geometry/CMakeLists.txt)
  add_subdirectory(geometry)
endif()

ivpf_require_target(ivpf::geometry STATUS "ivpf: distance engine not present yet, controller not built")

add_subdirectory(world)
add_subdirectory(field)
add_subdirectory(safety)
add_subdirectory(route)

add_library(ivpf INTERFACE)
add_library(ivpf::ivpf ALIAS ivpf)
target_link_libraries(ivpf INTERFACE ivpf::world ivpf::field ivpf::safety ivpf::route)
