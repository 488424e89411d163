# sim_host: the host simulator and its tools, one folder per library (docs/architecture.md):
#   world/        sim::world        the scenario model, its files, obstacles, the drives' plant
#   report/       sim::report       a run's metrics, result JSON, CSV series, plots, the HTML replay
#   baselines/    sim::baselines    informed RRT* (OMPL)
#   sitl/         sim::sitl         runs: the field alone, the firmware's cycle in the loop, paths
#   experiments/  sim::experiments  the paper's tables and the randomized sweep
#   standins/     sim::standins     the CAN stand-ins: emulated CiA 402 drives and the obstacle sensor
#   cli/          ivpf-sim          the host tool, one cmd_*.cpp per subcommand
add_subdirectory(world)
add_subdirectory(report)
add_subdirectory(baselines)
add_subdirectory(sitl)
add_subdirectory(experiments)
add_subdirectory(standins)  # the CAN stand-ins: drive and sensor processes over can/device
add_subdirectory(cli)
target_link_libraries(ivpf-sim PRIVATE sim_standins)
