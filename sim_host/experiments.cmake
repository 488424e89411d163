# The paper's experiments around the simulator (issue 5): gnuplot figures, the paper tables, the
# randomized sweep, and the `paper` and `sweep` commands. Informed RRT* (src/rrt_planner.cpp, its
# world src/rrt_world.cpp, its goal by IK src/goal_ik.cpp) is part of sim_core. Included from
# sim_host/CMakeLists.txt after sim_core and ivpf-sim.

add_library(sim_experiments STATIC src/paper.cpp src/plots.cpp src/sweep.cpp src/sweep_run.cpp src/sweep_json.cpp)
target_include_directories(sim_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sim_experiments PUBLIC sim_core)
ivpf_strict(sim_experiments)

target_sources(ivpf-sim PRIVATE src/cmd_paper.cpp src/cmd_sweep.cpp)
target_link_libraries(ivpf-sim PRIVATE sim_experiments)
target_compile_definitions(ivpf-sim PRIVATE
  IVPF_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios")
