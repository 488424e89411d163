// ivpf-sim run: one scenario with one planner.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sim/report/replay.hpp"
#include "sim/report/result_json.hpp"
#include "sim/report/series_csv.hpp"
#include "sim/sitl/scene_checks.hpp"
#include "sim/sitl/simulation.hpp"

namespace sim::cli {
namespace {

struct RunCliOptions {
  std::string scenario;
  std::string planner = "ivpf";
  std::string out;
  std::string parameters;            // tuned | table1 | paper: replaces the scenario's parameter set
  std::vector<std::string> sets;     // name=value overrides, applied last
  bool json = false;
  bool no_replay = false;            // skip SCENARIO_PLANNER.html
  std::string layers = "full";       // field | firmware | full
};

void print_metrics(const RunResult& r, double tolerance) {
  const Metrics& m = r.metrics;
  std::printf("scenario %s, planner %s\n", r.scenario.c_str(), to_string(r.planner));
  if (m.planning_failed) {
    std::printf("  planning failed: %s (after %.2f s)\n", m.note.c_str(), m.planning_time_s);
    return;
  }
  if (r.planner == Planner::kRrt) {
    std::printf("  planning time      %.3f s\n", m.planning_time_s);
  }
  std::printf("  arrived            %s", m.arrived ? "yes" : "no");
  if (m.arrived) {
    std::printf(" at %.3f s (d0 < %.3f m)", m.time_s, tolerance);
  }
  std::printf("\n  collision          %s", m.collision ? "yes" : "no");
  if (m.collision) {
    std::printf(" at %.3f s with %s", m.collision_time_s, m.collision_with.c_str());
  }
  std::printf("\n  minimum d1         %.4f m\n", m.min_d1_m);
  std::printf("  minimum d2         %.4f m\n", m.min_d2_m);
  std::printf("  minimum distance   %.4f m (any obstacle)\n", m.min_distance_m);
  std::printf("  arm to itself      %.4f m (closest self pair, or body to the cell: plane, shapes, zones)\n", m.min_self_distance_m);
  std::printf("  final d0           %.4f m\n", m.final_d0_m);
  std::printf("  path length        %.4f m\n", m.path_length_m);
  std::printf("  peak joint speed   %.4f rad/s\n", m.peak_joint_speed);
  std::printf("  jerk cost          %.4g rad^2/s^5\n", m.jerk_cost);
  if (r.planner != Planner::kRrt) {
    const LayerCounts& lc = m.layer_counts;
    std::printf("  layers             %s", to_string(m.layers));
    if (m.layers != Layers::kField) {
      std::printf(": %d cycles; limited by the field's limits %d, safety layer %d (evading %d, stops %d), monitor %d",
                  lc.cycles, lc.limits, lc.safety_active, lc.safety_evade, lc.safety_stop, lc.monitor_limited);
      if (lc.monitor_limited > 0) std::printf(" (min scale %.3f)", lc.min_monitor_scale);
      if (lc.faults > 0) std::printf("; %d fault(s), first: %s", lc.faults, lc.first_fault.c_str());
    }
    std::printf("\n");
    if (lc.route_plans > 0) {
      std::printf("  way round          %d stall(s) planned (%lld samples), %d route(s) followed for %d cycles, %d abandoned",
                  lc.route_plans, lc.route_samples, lc.routes_found, lc.route_cycles, lc.routes_abandoned);
      if (!lc.route_failure.empty()) std::printf("; first failure: %s", lc.route_failure.c_str());
      std::printf("\n");
    }
  }
  std::printf("  contacts           %zu (static %d, self %d, arm approaching > %.0f cm/s %d, arm stopped or retreating %d)\n",
              m.contacts.size(), m.contacts_static, m.contacts_self, kContactApproachThreshold * 100.0,
              m.contacts_approaching, m.contacts_stopped);
  for (const Contact& c : m.contacts) {
    std::printf("    t %.3f s  %-10s link %d  %s  approach %+.4f m/s  depth %.4f m\n", c.t, c.obstacle.c_str(), c.link,
                c.obstacle_static ? "static" : "moving", c.approach_speed_m_s, c.depth_m);
  }
  if (!m.note.empty()) {
    std::printf("  note               %s\n", m.note.c_str());
  }
}

int run_cmd(const RunCliOptions& o) {
  Scenario s;
  if (const hal::Result<> loaded = load_scenario(o.scenario, s); !loaded) {
    std::fprintf(stderr, "ivpf-sim run: %s\n", loaded.message().c_str());
    return kExitUsage;
  }
  if (const hal::Result<> start = sitl::check_start(s); !start) {  // a bad start (sim/sitl/scene_checks.hpp)
    std::fprintf(stderr, "ivpf-sim run: %s\n", start.message().c_str());
    return kExitUsage;
  }
  for (const std::string& w : sitl::target_warnings(s)) {
    std::fprintf(stderr, "ivpf-sim run: warning: %s\n", w.c_str());
  }
  if (std::string why; sitl::mover_hits_fixed_body(s, 0.0, sitl::kMoverSampleStep, why)) {
    std::fprintf(stderr, "ivpf-sim run: warning: %s: no motion of the arm avoids that contact\n", why.c_str());
  }
  if (!o.parameters.empty()) {
    use_parameter_set(s, o.parameters);
  }
  std::vector<std::pair<std::string, double>> sets;
  if (!parse_set_options("run", o.sets, sets)) return kExitUsage;
  for (const auto& [name, v] : sets) {
    if (!set_scenario_parameter(s, name, v)) {
      std::fprintf(stderr, "ivpf-sim run: --set: unknown parameter '%s'\n", name.c_str());
      return kExitUsage;
    }
  }
  if (const char* bad = ivpf::validate(s.params)) {
    std::fprintf(stderr, "ivpf-sim run: invalid parameters: %s\n", bad);
    return kExitUsage;
  }
  if (const char* bad = ivpf::safety::validate(s.safety)) {
    std::fprintf(stderr, "ivpf-sim run: invalid safety parameters: %s\n", bad);
    return kExitUsage;
  }
  if (const char* bad = ivpf::route::validate(s.route)) {
    std::fprintf(stderr, "ivpf-sim run: invalid route parameters: %s\n", bad);
    return kExitUsage;
  }
  Planner planner{};
  if (!parse_planner(o.planner, planner)) {
    std::fprintf(stderr, "ivpf-sim run: unknown planner '%s' (ivpf, vpf or rrt)\n", o.planner.c_str());
    return kExitUsage;
  }
  sitl::RunOptions opt;
  opt.record = !o.out.empty();
  if (!parse_layers(o.layers, opt.layers)) {
    std::fprintf(stderr, "ivpf-sim run: unknown --layers '%s' (field, firmware or full)\n", o.layers.c_str());
    return kExitUsage;
  }
  const RunResult r = sitl::run(s, planner, opt);
  if (!o.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    const std::string csv = o.out + "/" + s.name + "_" + to_string(planner) + ".csv";
    if (ec) {
      std::fprintf(stderr, "ivpf-sim run: %s: %s\n", o.out.c_str(), ec.message().c_str());
      return kExitFailure;
    }
    if (const hal::Result<> written = report::write_csv(r, csv); !written) {
      std::fprintf(stderr, "ivpf-sim run: %s\n", written.message().c_str());
      return kExitFailure;
    }
    if (!o.json) {
      std::printf("time series written to %s\n", csv.c_str());
    }
    if (!o.no_replay) {
      const std::string html = o.out + "/" + report::replay_file_name(r);
      if (const hal::Result<> written = report::write_replay(s, r, html, report::ReplayOptions{}); !written) {
        std::fprintf(stderr, "ivpf-sim run: replay: %s\n", written.message().c_str());
        return kExitFailure;
      }
      if (!o.json) {
        std::printf("replay written to %s\n", html.c_str());
      }
    }
  }
  if (o.json) {
    std::printf("%s\n", report::metrics_json(r).c_str());
  } else {
    print_metrics(r, s.tolerance);
  }
  return kExitOk;
}

}  // namespace

bool parse_set_options(const char* command, const std::vector<std::string>& options,
                       std::vector<std::pair<std::string, double>>& out) {
  out.clear();
  for (const std::string& kv : options) {
    const auto eq = kv.find('=');
    char* end = nullptr;
    const char* number = kv.c_str() + (eq == std::string::npos ? kv.size() : eq + 1);
    const double value = std::strtod(number, &end);
    if (eq == std::string::npos || eq == 0 || end == number || *end != '\0' || !std::isfinite(value)) {
      std::fprintf(stderr, "ivpf-sim %s: --set expects NAME=NUMBER, got '%s'\n", command, kv.c_str());
      return false;
    }
    out.emplace_back(kv.substr(0, eq), value);
  }
  return true;
}

void add_run_command(CLI::App& app, int& exit_code) {
  const auto [cmd, opts] = add_command<RunCliOptions>(
      app, exit_code, "run", run_cmd,
      "Simulate one scenario with one planner and print the paper's metrics (arrival, collision,\n"
      "time, minimum distances to obstacles A and B, final distance to target, path length).");
  cmd->add_option("scenario", opts->scenario, "Scenario file (YAML), e.g. scenarios/paper_static_1.yaml")
      ->required();
  cmd->add_option("--planner", opts->planner, "ivpf (default), vpf or rrt (informed RRT*)")
      ->check(CLI::IsMember({"ivpf", "vpf", "rrt"}));
  cmd->add_option("--out", opts->out, "Directory for the time series CSV (SCENARIO_PLANNER.csv) and the replay (SCENARIO_PLANNER.html)");
  cmd->add_option("--parameters", opts->parameters,
                  "Controller parameter set replacing the scenario's: tuned, table1 (the paper's Table 1 "
                  "taken literally) or paper (Table 1 with s, rho_g0, a and k changed; docs/ivpf.md)")
      ->check(CLI::IsMember({"tuned", "table1", "paper"}));
  cmd->add_option("--set", opts->sets,
                  "Override one controller parameter, NAME=VALUE (repeatable; names as in the scenario "
                  "files' planner.overrides, e.g. --set k=1e-8 --set rho_01=0.12)");
  cmd->add_flag("--json", opts->json, "Print the metrics as one JSON object");
  cmd->add_flag("--no-replay", opts->no_replay,
                "With --out: skip the interactive 3D replay SCENARIO_PLANNER.html (three.js, libjs-three)");
  cmd->add_option("--layers", opts->layers,
                  "What commands the arm (IVPF and VPF): full = the firmware's cycle with the safety layer "
                  "(default), firmware = the firmware's cycle without the safety layer, field = ivpf::step "
                  "alone (the paper's method, no firmware)")
      ->check(CLI::IsMember({"field", "firmware", "full"}));
}

}  // namespace sim::cli
