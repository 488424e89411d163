# sim::experiments: the paper's tables (its numbers beside ours) and the randomized sweep (scene
# families, runs on threads and shards, its JSON and table).
ivpf_library(sim_experiments ALIAS sim::experiments
  SOURCES src/paper.cpp src/sweep.cpp src/sweep_run.cpp src/sweep_json.cpp
  PUBLIC sim::sitl)
