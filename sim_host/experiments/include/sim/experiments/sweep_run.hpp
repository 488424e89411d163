#pragma once
// Running a sweep (threads, shards), its per-scene records as JSON, merging shard files, and the
// per-family table. `ivpf-sim sweep` is a thin command line over these.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "hal/base/result.hpp"
#include "sim/experiments/sweep.hpp"
#include "sim/run_result.hpp"

namespace sim::experiments {

struct SweepConfig {
  unsigned seed = 1;
  int n = 30;                       // scenes 0..n-1 (before sharding)
  std::vector<Planner> planners = {Planner::kIvpf, Planner::kVpf, Planner::kRrt};
  Layers layers = Layers::kFull;
  double duration = 0.0;            // > 0: replaces every scene's duration (s)
  int shard_index = 0;              // this run: the scenes with index % shard_count == shard_index
  int shard_count = 1;
  bool prove_blocked = false;       // informed RRT* with a long budget where a controller failed
  double prove_time_s = 10.0;       //   on a static family
  // --set NAME=VALUE: controller, safety (safety.*) and route (route.*) parameters applied to
  // every scene after it is generated, in this order (names as in the scenario files).
  std::vector<std::pair<std::string, double>> sets;
  // --family NAME (repeatable): scene i is of families[i % size]; empty: the round of the
  // eleven (sweep_family). The task families run only so.
  std::vector<SweepFamily> families;
  int threads = 1;                  // not part of the results
};
// The family of scene `index` under c.
SweepFamily sweep_family(const SweepConfig& c, int index) noexcept;

// One planner's run of one scene.
struct SweepRecord {
  int index = 0;
  SweepFamily family = SweepFamily::kApproachingSphere;
  int attempts = 1;
  bool valid = true;
  Planner planner = Planner::kIvpf;
  RunResult result;                 // metrics only (no series)
  // --prove-blocked, per scene (the same on each of its records): -1 not tried, 0 RRT* found a
  // collision-free path, 1 it found none within prove_time_s.
  int blocked = -1;
};

// Success: arrived and no contact.
bool sweep_success(const Metrics& m) noexcept;

// The scene indices of a shard: index % shard_count == shard_index (strided, so that every shard
// gets every family in turn).
std::vector<int> shard_indices(const SweepConfig& c);

// The scene as the sweep runs it (the generator's, with c.duration applied).
SweepScene sweep_scene(const SweepConfig& c, int index);

// Runs the shard's scenes on c.threads threads; records sorted by scene index, then planner in
// c.planners order, whatever the thread count. `progress(done, total)` is called after each scene
// (from one thread at a time) when given. IVPF and VPF runs are deterministic; RRT* runs have a
// time limit (their outcome depends on the machine) and run one at a time.
std::vector<SweepRecord> run_sweep(const SweepConfig& c, const std::function<void(int, int)>& progress);

// Checks a configuration; the error is a message for the command line.
hal::Result<> validate_sweep_config(const SweepConfig& c);

// Every record and the per-family summary as one JSON document (the `--json FILE` format).
nlohmann::json sweep_to_json(const SweepConfig& c, const std::vector<SweepRecord>& records);
// Reads such a document back (the summary is not read: it follows from the records).
hal::Result<> sweep_from_json(const nlohmann::json& j, SweepConfig& c, std::vector<SweepRecord>& records);

// Combines shard files of one sweep (same seed, n, planners, layers, duration, prove settings)
// into the records of the unsharded run: every scene exactly once. The result's shard is 0/1.
hal::Result<> merge_sweeps(const std::vector<SweepConfig>& configs,
                           const std::vector<std::vector<SweepRecord>>& parts, SweepConfig& merged,
                           std::vector<SweepRecord>& records);

// The per-family table of every planner, with totals over static and moving families and over
// all scenes.
std::string sweep_table(const SweepConfig& c, const std::vector<SweepRecord>& records);

}  // namespace sim::experiments
