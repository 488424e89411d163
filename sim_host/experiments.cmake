# The paper's experiments around the simulator (issue 5): gnuplot figures, the paper tables, the
# randomized sweep, and the `paper` and `sweep` commands. Informed RRT* (src/rrt_planner.cpp) is
# part of sim_core. Included from sim_host/CMakeLists.txt after sim_core and ivpf-sim.
