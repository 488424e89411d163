// Running and tabulating sweeps (see sim/experiments/sweep_run.hpp); their JSON and merging: sweep_json.cpp.
#include "sim/experiments/sweep_run.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "sim/baselines/rrt_planner.hpp"
#include "sim/sitl/simulation.hpp"
#include "sweep_stats.hpp"

namespace sim::experiments {
namespace {

int planner_rank(const SweepConfig& c, Planner p) {
  for (std::size_t k = 0; k < c.planners.size(); ++k) {
    if (c.planners[k] == p) return static_cast<int>(k);
  }
  return static_cast<int>(c.planners.size());
}

// The --set overrides on a generated scene: every name known, every value finite, and the
// resulting parameter sets valid.
hal::Result<> sets_valid(const std::vector<std::pair<std::string, double>>& sets) {
  Scenario s = make_sweep_scene(1, 0).scenario;
  for (const auto& [name, value] : sets) {
    if (!std::isfinite(value)) {
      return hal::failure("--set " + name + ": the value must be a finite number");
    }
    if (!set_scenario_parameter(s, name, value)) {
      return hal::failure("--set: unknown parameter '" + name +
                          "' (names as in the scenario files' planner.overrides, safety.* and route.*)");
    }
  }
  std::string field;
  if (const std::string why = sensor_problem(s, field); !why.empty()) {
    return hal::failure("--set " + field + ": " + why);
  }
  const char* bad = ivpf::validate(s.params);
  if (bad == nullptr) bad = ivpf::validate(s.vpf_params);
  if (bad == nullptr) bad = ivpf::safety::validate(s.safety);
  if (bad == nullptr) bad = ivpf::route::validate(s.route);
  if (bad != nullptr) {
    return hal::failure(std::string("--set: invalid parameters: ") + bad);
  }
  return {};
}

}  // namespace

namespace sweep_detail {

void sort_records(const SweepConfig& c, std::vector<SweepRecord>& records) {
  std::stable_sort(records.begin(), records.end(), [&](const SweepRecord& a, const SweepRecord& b) {
    if (a.index != b.index) return a.index < b.index;
    return planner_rank(c, a.planner) < planner_rank(c, b.planner);
  });
}

// Rows of one planner: every family present, then the static and moving totals and all.
std::vector<std::pair<std::string, Stats>> rows_of(Planner p, const std::vector<SweepRecord>& records) {
  std::vector<Stats> fam(kSweepAllFamilies);
  Stats stat;
  Stats moving;
  Stats all;
  for (const SweepRecord& r : records) {
    if (r.planner != p) continue;
    fam[static_cast<std::size_t>(r.family)].add(r);
    (sweep_family_moving(r.family) ? moving : stat).add(r);
    all.add(r);
  }
  std::vector<std::pair<std::string, Stats>> rows;
  for (int f = 0; f < kSweepAllFamilies; ++f) {
    if (fam[static_cast<std::size_t>(f)].scenes > 0) {
      rows.emplace_back(to_string(static_cast<SweepFamily>(f)), fam[static_cast<std::size_t>(f)]);
    }
  }
  rows.emplace_back("all static", stat);
  rows.emplace_back("all moving", moving);
  rows.emplace_back("all", all);
  return rows;
}

}  // namespace sweep_detail

using sweep_detail::rows_of;
using sweep_detail::sort_records;

bool sweep_success(const Metrics& m) noexcept {
  return m.arrived && !m.collision && m.contacts.empty() && !m.planning_failed;
}

std::vector<int> shard_indices(const SweepConfig& c) {
  std::vector<int> out;
  for (int i = 0; i < c.n; ++i) {
    if (c.shard_count > 0 && i % c.shard_count == c.shard_index) {
      out.push_back(i);
    }
  }
  return out;
}

SweepFamily sweep_family(const SweepConfig& c, int index) noexcept {
  if (c.families.empty()) return sweep_family(index);
  return c.families[static_cast<std::size_t>(index) % c.families.size()];
}

SweepScene sweep_scene(const SweepConfig& c, int index) {
  SweepScene s = make_sweep_scene(c.seed, index, sweep_family(c, index));
  if (c.duration > 0.0) {
    s.scenario.duration = c.duration;
  }
  bool sensor_set = false;
  bool seed_set = false;
  for (const auto& [name, value] : c.sets) {
    set_scenario_parameter(s.scenario, name, value);  // checked by validate_sweep_config
    sensor_set = sensor_set || name.rfind("simulation.sensor_", 0) == 0;
    seed_set = seed_set || name == "simulation.sensor_seed";
  }
  // An imperfect sensor draws per scene, from the sweep's seed and the scene's index (unless
  // --sensor-seed fixes it): the same scene gets the same lists whatever the threads or shards.
  if (sensor_set && !seed_set) {
    s.scenario.sensor_seed = (static_cast<std::uint64_t>(c.seed) << 32U) + static_cast<std::uint64_t>(index) + 1U;
  }
  return s;
}

hal::Result<> validate_sweep_config(const SweepConfig& c) {
  if (c.n < 1) return hal::failure("--n must be >= 1");
  if (c.planners.empty()) return hal::failure("need at least one planner");
  if (c.shard_count < 1 || c.shard_index < 0 || c.shard_index >= c.shard_count) {
    return hal::failure("--shard i/n needs n >= 1 and 0 <= i < n");
  }
  if (c.threads < 1) return hal::failure("--threads must be >= 1");
  if (!(c.duration >= 0.0) || c.duration > 3600.0) {
    return hal::failure("--duration must be between 0 (the generator's) and 3600 s");
  }
  if (!(c.prove_time_s > 0.0)) return hal::failure("--prove-time must be > 0");
  if (hal::Result<> sets = sets_valid(c.sets); !sets) return sets;
  for (std::size_t a = 0; a < c.planners.size(); ++a) {
    for (std::size_t b = a + 1; b < c.planners.size(); ++b) {
      if (c.planners[a] == c.planners[b]) {
        return hal::failure(std::string("planner '") + to_string(c.planners[a]) + "' given twice");
      }
    }
  }
  return {};
}

std::vector<SweepRecord> run_sweep(const SweepConfig& c, const std::function<void(int, int)>& progress) {
  const std::vector<int> jobs = shard_indices(c);
  std::vector<std::vector<SweepRecord>> slots(jobs.size());
  std::atomic<std::size_t> next{0};
  std::mutex rrt_mutex;       // OMPL's random numbers are process-wide: one plan at a time
  std::mutex report_mutex;
  int done = 0;
  std::exception_ptr failure;
  const int total = static_cast<int>(jobs.size());
  auto worker = [&]() {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= jobs.size()) return;
      try {
        const SweepScene scene = sweep_scene(c, jobs[k]);
        std::vector<SweepRecord>& out = slots[k];
        bool controller_failed = false;
        for (Planner p : c.planners) {
          sitl::RunOptions opt;
          opt.record = false;
          opt.layers = c.layers;
          SweepRecord r;
          r.index = jobs[k];
          r.family = scene.family;
          r.attempts = scene.attempts;
          r.valid = scene.valid;
          r.planner = p;
          if (p == Planner::kRrt) {
            const std::lock_guard<std::mutex> lock(rrt_mutex);
            r.result = sitl::run(scene.scenario, p, opt);
          } else {
            r.result = sitl::run(scene.scenario, p, opt);
            controller_failed = controller_failed || !sweep_success(r.result.metrics);
          }
          out.push_back(std::move(r));
        }
        if (c.prove_blocked && controller_failed && !sweep_family_moving(scene.family)) {
          Scenario s = scene.scenario;
          s.rrt_time = c.prove_time_s;
          JointPath path;
          double planning = 0.0;
          bool found = false;
          {
            const std::lock_guard<std::mutex> lock(rrt_mutex);
            found = baselines::plan_rrt(s, path, planning).ok();
          }
          for (SweepRecord& r : out) r.blocked = found ? 0 : 1;
        }
      } catch (...) {
        const std::lock_guard<std::mutex> lock(report_mutex);
        if (!failure) failure = std::current_exception();
      }
      if (progress) {
        const std::lock_guard<std::mutex> lock(report_mutex);
        progress(++done, total);
      }
    }
  };
  const int threads = std::max(1, std::min(c.threads, total));
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads));
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  if (failure) {
    std::rethrow_exception(failure);
  }
  std::vector<SweepRecord> records;
  for (std::vector<SweepRecord>& s : slots) {
    for (SweepRecord& r : s) records.push_back(std::move(r));
  }
  sort_records(c, records);
  return records;
}

std::string sweep_table(const SweepConfig& c, const std::vector<SweepRecord>& records) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "sweep: %d scenes, seed %u, layers %s", c.n, c.seed, to_string(c.layers));
  out += line;
  if (c.shard_count > 1) {
    std::snprintf(line, sizeof line, ", shard %d/%d (%zu scenes)", c.shard_index, c.shard_count,
                  shard_indices(c).size());
    out += line;
  }
  if (c.duration > 0.0) {
    std::snprintf(line, sizeof line, ", %.3g s per scene", c.duration);
    out += line;
  }
  for (const auto& [name, value] : c.sets) {
    std::snprintf(line, sizeof line, ", %s=%.6g", name.c_str(), value);
    out += line;
  }
  out += "\n";
  int invalid = 0;
  for (const SweepRecord& r : records) invalid += r.valid ? 0 : 1;
  for (Planner p : c.planners) {
    std::snprintf(line, sizeof line,
                  "\n%s\n%-19s %6s %7s %7s %7s | %6s %6s %6s %6s | %7s | %-30s | %-25s%s\n", to_string(p),
                  "family", "scenes", "success", "arrived", "contact", "static", "self", "approa", "stoppd", "no plan",
                  "clearance (cm) min/med/p90/max", "time (s) min/med/p90/max",
                  c.prove_blocked ? " | no path / path" : "");
    out += line;
    for (const auto& [name, st] : rows_of(p, records)) {
      if (name == "all static") out += std::string(127, '-') + "\n";
      const Distribution d = distribution(st.clearance);
      const Distribution t = distribution(st.time);
      char dd[80] = "-";
      char tt[80] = "-";
      if (d.count > 0) {
        std::snprintf(dd, sizeof dd, "%.1f / %.1f / %.1f / %.1f", 100 * d.min, 100 * d.median, 100 * d.p90,
                      100 * d.max);
      }
      if (t.count > 0) {
        std::snprintf(tt, sizeof tt, "%.2f / %.2f / %.2f / %.2f", t.min, t.median, t.p90, t.max);
      }
      const double n = st.scenes > 0 ? st.scenes : 1;
      char proof[48] = "";
      if (c.prove_blocked) {
        std::snprintf(proof, sizeof proof, " | %7d / %d", st.no_path, st.path_exists);
      }
      std::snprintf(line, sizeof line, "%-19s %6d %6.0f%% %6.0f%% %6.0f%% | %6d %6d %6d %6d | %7d | %-30s | %-25s%s\n",
                    name.c_str(), st.scenes, 100.0 * st.success / n, 100.0 * st.arrived / n,
                    100.0 * st.contact_scenes / n, st.contacts_static, st.contacts_self, st.contacts_approaching,
                    st.contacts_stopped, st.planning_failures, dd, tt, proof);
      out += line;
    }
  }
  out +=
      "\nsuccess = arrived and no contact; contact = scenes with any contact; static / self / approa / stoppd = "
      "contacts with\na static obstacle or the mounting plane, of the arm with itself, with the arm approaching "
      "faster than 1 cm/s,\nwith the arm stopped or retreating; clearance = smallest arm-obstacle distance of the run; time over arrived runs only.\n";
  if (c.prove_blocked) {
    out +=
        "no path / path: failed scenes of static families where informed RRT* (" +
        std::to_string(static_cast<int>(c.prove_time_s)) +
        " s) found no collision-free path / found one.\n";
  }
  if (invalid > 0) {
    out += "warning: " + std::to_string(invalid / static_cast<int>(c.planners.size())) +
           " scenes had no valid draw within the attempt limit and ran as drawn.\n";
  }
  return out;
}

}  // namespace sim::experiments
