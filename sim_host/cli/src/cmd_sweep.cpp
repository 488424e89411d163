// ivpf-sim sweep: randomized scenes in eleven families (or the arm suite's five), every planner, a per-family table of
// success, arrival, contacts, clearance and time; threads, shards, JSON records and merging.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sim/experiments/sweep.hpp"
#include "sim/experiments/sweep_run.hpp"
#include "sim/scenario_writer.hpp"
#include "sim/sitl/simulation.hpp"
#include "sim/text_file.hpp"

namespace sim::cli {
namespace {

struct SweepCliOptions {
  int n = 30;
  unsigned seed = 1;
  std::string suite = "standard";
  std::string planners = "ivpf,vpf,rrt";
  std::string layers = "full";
  int threads = 0;  // 0: every core
  std::string shard = "0/1";
  std::string json_file;
  std::string export_dir;
  bool no_run = false;
  double duration = 0.0;
  std::vector<std::string> sets;     // NAME=VALUE
  bool prove_blocked = false;
  double prove_time = 10.0;
  std::vector<std::string> merge;
  std::vector<std::string> families;  // --family NAME
  // --sensor-*: the simulated sensor of every scene (simulation.sensor_*; NaN: the scene's own).
  std::vector<std::pair<std::string, double>> sensor;
};

// The sensor options: --sensor-rate -> simulation.sensor_rate, and so on.
constexpr const char* kSensorOptions[] = {"rate",           "latency", "latency_jitter", "noise",     "velocity_noise",
                                          "dropout",        "miss",    "miss_burst",     "max_accel", "seed"};
constexpr const char* kSensorHelp[] = {
    "Hz",
    "s, capture to arrival",
    "s, +- around the latency",
    "m, position error sigma per axis",
    "m/s, velocity error sigma per axis",
    "fraction of the lists lost",
    "chance per obstacle per list that a miss burst starts",
    "lists a miss burst lasts on average",
    "m/s^2 of the obstacles, as the firmware is told",
    "the sensor's draws"};

void progress(int done, int total) {
  if (isatty(STDERR_FILENO) == 0) {
    return;
  }
  constexpr int kWidth = 40;
  const int filled = total > 0 ? done * kWidth / total : kWidth;
  std::fprintf(stderr, "\r[%.*s%*s] %d/%d scenes", filled, "########################################",
               kWidth - filled, "", done, total);
  if (done == total) {
    std::fprintf(stderr, "\n");
  }
  std::fflush(stderr);
}

bool parse_shard(const std::string& text, int& index, int& count) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) return false;
  try {
    std::size_t a = 0;
    std::size_t b = 0;
    index = std::stoi(text.substr(0, slash), &a);
    count = std::stoi(text.substr(slash + 1), &b);
    return a == slash && b == text.size() - slash - 1 && count >= 1 && index >= 0 && index < count;
  } catch (const std::exception&) {
    return false;
  }
}

hal::Result<> write_text(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return {};
  }
  return sim::write_text_file(path, text);
}

hal::Result<> read_sweep_file(const std::string& path, experiments::SweepConfig& c, std::vector<experiments::SweepRecord>& records) {
  std::ifstream f(path);
  if (!f) {
    return hal::Error{path, "", "cannot open"};
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
  } catch (const nlohmann::json::parse_error& e) {
    return hal::Error{path, "", std::string("not JSON: ") + e.what()};
  }
  if (const hal::Result<> read = experiments::sweep_from_json(j, c, records); !read) {
    return read.error().within(path);
  }
  return {};
}

// The table on stdout (unless the JSON goes there), the JSON file when asked for.
int report(const experiments::SweepConfig& c, const std::vector<experiments::SweepRecord>& records, const std::string& json_file) {
  if (json_file != "-") {
    std::printf("%s", experiments::sweep_table(c, records).c_str());
  }
  if (!json_file.empty()) {
    if (const hal::Result<> written = write_text(json_file, experiments::sweep_to_json(c, records).dump() + "\n"); !written) {
      std::fprintf(stderr, "ivpf-sim sweep: %s\n", written.message().c_str());
      return kExitFailure;
    }
  }
  return kExitOk;
}

int merge_cmd(const SweepCliOptions& o) {
  std::vector<experiments::SweepConfig> configs;
  std::vector<std::vector<experiments::SweepRecord>> parts;
  for (const std::string& path : o.merge) {
    experiments::SweepConfig c;
    std::vector<experiments::SweepRecord> r;
    if (const hal::Result<> read = read_sweep_file(path, c, r); !read) {
      std::fprintf(stderr, "ivpf-sim sweep --merge: %s\n", read.message().c_str());
      return kExitUsage;
    }
    configs.push_back(c);
    parts.push_back(std::move(r));
  }
  experiments::SweepConfig merged;
  std::vector<experiments::SweepRecord> records;
  if (const hal::Result<> merged_ok = experiments::merge_sweeps(configs, parts, merged, records); !merged_ok) {
    std::fprintf(stderr, "ivpf-sim sweep --merge: %s\n", merged_ok.message().c_str());
    return kExitUsage;
  }
  return report(merged, records, o.json_file);
}

int sweep_cmd(const SweepCliOptions& o) {
  if (!o.merge.empty()) {
    return merge_cmd(o);
  }
  experiments::SweepConfig c;
  c.n = o.n;
  c.seed = o.seed;
  experiments::SweepSuite suite{};
  if (!experiments::parse_sweep_suite(o.suite, suite)) {
    std::fprintf(stderr, "ivpf-sim sweep: unknown suite '%s' (standard or arm)\n", o.suite.c_str());
    return kExitUsage;
  }
  if (suite != experiments::SweepSuite::kStandard && !o.families.empty()) {
    std::fprintf(stderr, "ivpf-sim sweep: give --suite or --family, not both\n");
    return kExitUsage;
  }
  c.families = experiments::sweep_suite_families(suite);
  c.planners.clear();
  std::stringstream list(o.planners);
  std::string item;
  while (std::getline(list, item, ',')) {
    Planner p{};
    if (!parse_planner(item, p)) {
      std::fprintf(stderr, "ivpf-sim sweep: unknown planner '%s' (ivpf, vpf or rrt)\n", item.c_str());
      return kExitUsage;
    }
    c.planners.push_back(p);
  }
  for (const std::string& name : o.families) {
    experiments::SweepFamily f{};
    if (!experiments::parse_sweep_family(name, f)) {
      std::fprintf(stderr, "ivpf-sim sweep: --family: unknown family '%s'\n", name.c_str());
      return kExitUsage;
    }
    c.families.push_back(f);
  }
  if (!parse_layers(o.layers, c.layers)) {
    std::fprintf(stderr, "ivpf-sim sweep: --layers: expected field, firmware or full, got '%s'\n",
                 o.layers.c_str());
    return kExitUsage;
  }
  if (!parse_shard(o.shard, c.shard_index, c.shard_count)) {
    std::fprintf(stderr, "ivpf-sim sweep: --shard: expected i/n with 0 <= i < n, got '%s'\n", o.shard.c_str());
    return kExitUsage;
  }
  const unsigned cores = std::thread::hardware_concurrency();
  c.threads = o.threads > 0 ? o.threads : static_cast<int>(cores > 0 ? cores : 1);
  c.duration = o.duration;
  if (!parse_set_options("sweep", o.sets, c.sets)) return kExitUsage;
  for (const auto& [name, value] : o.sensor) {
    if (!std::isnan(value)) c.sets.emplace_back("simulation.sensor_" + name, value);
  }
  c.prove_blocked = o.prove_blocked;
  c.prove_time_s = o.prove_time;
  const hal::Result<> valid =
      o.threads < 0 ? hal::Result<>{hal::failure("--threads must be >= 1 (0: every core)")} : experiments::validate_sweep_config(c);
  if (!valid) {
    std::fprintf(stderr, "ivpf-sim sweep: %s\n", valid.message().c_str());
    return kExitUsage;
  }
  if (!o.export_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.export_dir, ec);
    if (ec) {
      std::fprintf(stderr, "ivpf-sim sweep: %s: %s\n", o.export_dir.c_str(), ec.message().c_str());
      return kExitFailure;
    }
    for (int i : experiments::shard_indices(c)) {
      const experiments::SweepScene scene = experiments::sweep_scene(c, i);
      const std::string path = o.export_dir + "/" + scene.scenario.name + ".yaml";
      if (const hal::Result<> written = write_scenario(scene.scenario, path); !written) {
        std::fprintf(stderr, "ivpf-sim sweep: %s\n", written.message().c_str());
        return kExitFailure;
      }
    }
    std::fprintf(stderr, "ivpf-sim sweep: %zu scenes written to %s\n", experiments::shard_indices(c).size(),
                 o.export_dir.c_str());
    if (o.no_run) {
      return kExitOk;
    }
  }
  std::vector<experiments::SweepRecord> records;
  try {
    records = experiments::run_sweep(c, progress);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ivpf-sim sweep: a run failed: %s\n", e.what());
    return kExitFailure;
  }
  return report(c, records, o.json_file);
}

}  // namespace

void add_sweep_command(CLI::App& app, int& exit_code) {
  const auto [cmd, opts] = add_command<SweepCliOptions>(
      app, exit_code, "sweep", sweep_cmd,
      "Run N randomized scenes in eleven families (approaching sphere, wall, clutter, wall with\n"
      "obstacles behind, target between obstacles, rotated boxes, moving box or capsule, several\n"
      "movers, obstacle faster than the arm, target near the table, random start pose) with the\n"
      "planners and print a per-family table: success (arrived, no contact), arrival, contacts\n"
      "(static / arm approaching / arm stopped), clearance and time. Scene k is the same whatever\n"
      "N, the threads or the shard. docs/results.md describes the families.");
  cmd->add_option("--n", opts->n, "Number of scenes (default 30)");
  cmd->add_option("--seed", opts->seed, "Seed (default 1); the same seed gives the same scenes");
  cmd->add_option("--suite", opts->suite,
                  "standard (the eleven families above, default) or arm: the arm against its own body and "
                  "its cell, no sensed obstacles, as --family near_base --family low_target --family "
                  "behind_base --family folded_start --family cell_shapes (docs/results.md)");
  cmd->add_option("--planners", opts->planners, "Comma-separated: ivpf,vpf,rrt (default all)");
  cmd->add_option("--layers", opts->layers,
                  "Controller layers for IVPF/VPF: field (ivpf::step alone), firmware (the firmware's "
                  "cycle without the safety layer) or full (default)");
  cmd->add_option("--threads", opts->threads,
                  "Scenes run in parallel (default: every core); results are identical to --threads 1");
  cmd->add_option("--shard", opts->shard,
                  "i/n: run only the scenes with index % n == i (default 0/1); combine the shards' "
                  "--json files with --merge");
  cmd->add_option("--json", opts->json_file,
                  "Write every scene's results and the per-family summary as JSON to FILE ('-': "
                  "stdout, instead of the table)");
  cmd->add_option("--export", opts->export_dir,
                  "Write each scene of the run as DIR/NAME.yaml (a scenario file `ivpf-sim run` "
                  "reproduces exactly)");
  cmd->add_flag("--no-run", opts->no_run, "With --export: write the scenes and stop");
  cmd->add_option("--duration", opts->duration, "Seconds per scene (default: the generator's 20 s)");
  cmd->add_option("--set", opts->sets,
                  "Override one controller parameter in every scene, NAME=VALUE (repeatable; names as in `run --set`: "
                  "the scenario files' planner.overrides, safety.NAME and route.NAME)");
  opts->sensor.clear();
  for (const char* name : kSensorOptions) opts->sensor.emplace_back(name, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < opts->sensor.size(); ++i) {
    std::string flag = std::string("--sensor-") + kSensorOptions[i];
    std::replace(flag.begin(), flag.end(), '_', '-');
    cmd->add_option(flag, opts->sensor[i].second,
                    std::string("The simulated sensor of every scene: simulation.sensor_") + kSensorOptions[i] + " (" +
                        kSensorHelp[i] + "; docs/scenarios.md \"The sensor\")");
  }
  cmd->add_flag("--prove-blocked", opts->prove_blocked,
                "Where IVPF or VPF failed on a static family, run informed RRT* with a long budget "
                "to show whether a collision-free path exists at all");
  cmd->add_option("--prove-time", opts->prove_time, "RRT* budget of --prove-blocked (default 10 s)");
  cmd->add_option("--family", opts->families,
                  "Run only this family (repeatable; scene i is of the i-th mod the count); the task "
                  "families pick_place and follow run only so");
  cmd->add_option("--merge", opts->merge,
                  "Combine the --json files of a sharded sweep: print the same table (and with "
                  "--json, the same JSON) as the unsharded run; other options are ignored")
      ->expected(1, -1);
}

}  // namespace sim::cli
