# The HTML replay of a run (issue 15): sim/replay.hpp. three.js is not part of the build; the
# writer reads Debian's libjs-three when it writes a page (scripts/install-deps installs it).
# Included from sim_host/CMakeLists.txt after sim_core and ivpf-sim.
add_library(sim_replay STATIC src/replay.cpp src/replay_page.cpp)
target_include_directories(sim_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sim_replay PUBLIC sim_core)
ivpf_strict(sim_replay)
target_link_libraries(ivpf-sim PRIVATE sim_replay)
target_link_libraries(sim_experiments PUBLIC sim_replay)  # plots.cpp: arm_bodies_at, closest_pair
