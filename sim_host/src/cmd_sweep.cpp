// ivpf-sim sweep: randomized scenarios, all planners, success / collision rates and the
// distributions of minimum distance and time.
#include <unistd.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "json.hpp"
#include "sim/simulation.hpp"
#include "sim/sweep.hpp"

namespace sim::cli {
namespace {

struct SweepCliOptions {
  int n = 30;
  unsigned seed = 1;
  std::string planners = "ivpf,vpf,rrt";
  bool json = false;
};

struct PlannerStats {
  Planner planner = Planner::kIvpf;
  int runs = 0;
  int arrived = 0;
  int arrived_clean = 0;  // arrived without collision
  int collisions = 0;
  int planning_failures = 0;
  std::vector<double> min_distance;
  std::vector<double> time;
};

void progress(int done, int total) {
  if (isatty(STDERR_FILENO) == 0) {
    return;
  }
  constexpr int kWidth = 40;
  const int filled = total > 0 ? done * kWidth / total : kWidth;
  std::fprintf(stderr, "\r[%.*s%*s] %d/%d", filled, "########################################",
               kWidth - filled, "", done, total);
  if (done == total) {
    std::fprintf(stderr, "\n");
  }
  std::fflush(stderr);
}

std::string dist_json(const Distribution& d) {
  return "{\"count\":" + std::to_string(d.count) + ",\"min\":" + json::number(d.min) +
         ",\"median\":" + json::number(d.median) + ",\"p90\":" + json::number(d.p90) +
         ",\"max\":" + json::number(d.max) + "}";
}

int sweep_cmd(const SweepCliOptions& o) {
  std::vector<PlannerStats> stats;
  std::stringstream list(o.planners);
  std::string item;
  while (std::getline(list, item, ',')) {
    Planner p{};
    if (!parse_planner(item, p)) {
      std::fprintf(stderr, "ivpf-sim sweep: unknown planner '%s' (ivpf, vpf or rrt)\n", item.c_str());
      return kExitUsage;
    }
    stats.push_back(PlannerStats{});
    stats.back().planner = p;
  }
  if (o.n < 1 || stats.empty()) {
    std::fprintf(stderr, "ivpf-sim sweep: need --n >= 1 and at least one planner\n");
    return kExitUsage;
  }
  const int total = o.n * static_cast<int>(stats.size());
  int done = 0;
  progress(0, total);
  for (int i = 0; i < o.n; ++i) {
    const Scenario s = make_sweep_scenario(o.seed, i);
    for (PlannerStats& st : stats) {
      RunOptions opt;
      opt.record = false;
      const RunResult r = run(s, st.planner, opt);
      const Metrics& m = r.metrics;
      ++st.runs;
      if (m.planning_failed) {
        ++st.planning_failures;
      } else {
        st.arrived += m.arrived ? 1 : 0;
        st.collisions += m.collision ? 1 : 0;
        st.arrived_clean += (m.arrived && !m.collision) ? 1 : 0;
        st.min_distance.push_back(m.min_distance_m);
        if (m.arrived) {
          st.time.push_back(m.time_s);
        }
      }
      progress(++done, total);
    }
  }
  if (o.json) {
    std::string out = "{\"n\":" + std::to_string(o.n) + ",\"seed\":" + std::to_string(o.seed) +
                      ",\"planners\":[";
    for (std::size_t k = 0; k < stats.size(); ++k) {
      const PlannerStats& st = stats[k];
      out += (k ? "," : "") + std::string("{\"planner\":\"") + to_string(st.planner) +
             "\",\"runs\":" + std::to_string(st.runs) +
             ",\"success_rate\":" + json::number(static_cast<double>(st.arrived_clean) / st.runs) +
             ",\"arrival_rate\":" + json::number(static_cast<double>(st.arrived) / st.runs) +
             ",\"collision_rate\":" + json::number(static_cast<double>(st.collisions) / st.runs) +
             ",\"planning_failures\":" + std::to_string(st.planning_failures) +
             ",\"min_distance_m\":" + dist_json(distribution(st.min_distance)) +
             ",\"time_s\":" + dist_json(distribution(st.time)) + "}";
    }
    std::printf("%s]}\n", out.c_str());
    return kExitOk;
  }
  std::printf("sweep: %d scenarios (seed %u; families approaching sphere / wall / clutter in turn)\n\n",
              o.n, o.seed);
  std::printf("%-6s %8s %8s %10s %9s | %-36s | %-30s\n", "", "success", "arrived", "collision",
              "no plan", "min distance (cm) min/med/p90/max", "time (s) min/med/p90/max");
  for (const PlannerStats& st : stats) {
    const Distribution d = distribution(st.min_distance);
    const Distribution t = distribution(st.time);
    char dd[64] = "-";
    char tt[64] = "-";
    if (d.count > 0) {
      std::snprintf(dd, sizeof dd, "%.1f / %.1f / %.1f / %.1f", 100 * d.min, 100 * d.median,
                    100 * d.p90, 100 * d.max);
    }
    if (t.count > 0) {
      std::snprintf(tt, sizeof tt, "%.2f / %.2f / %.2f / %.2f", t.min, t.median, t.p90, t.max);
    }
    std::printf("%-6s %7.0f%% %7.0f%% %9.0f%% %9d | %-36s | %-30s\n", to_string(st.planner),
                100.0 * st.arrived_clean / st.runs, 100.0 * st.arrived / st.runs,
                100.0 * st.collisions / st.runs, st.planning_failures, dd, tt);
  }
  std::printf("\nsuccess = arrived without collision; time over arrived runs only.\n");
  return kExitOk;
}

}  // namespace

void add_sweep_command(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<SweepCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sweep",
      "Run N randomized scenarios (a sphere approaching at 0.05-0.5 m/s, a wall between start\n"
      "and target, clutter of 3-8 static spheres) with the planners and print success and\n"
      "collision rates and the distributions of minimum distance and time.");
  cmd->add_option("--n", opts->n, "Number of scenarios (default 30)");
  cmd->add_option("--seed", opts->seed, "Seed (default 1); the same seed gives the same scenarios");
  cmd->add_option("--planners", opts->planners, "Comma-separated: ivpf,vpf,rrt (default all)");
  cmd->add_flag("--json", opts->json, "Print the statistics as JSON");
  cmd->callback([opts, &exit_code]() { exit_code = sweep_cmd(*opts); });
}

}  // namespace sim::cli
