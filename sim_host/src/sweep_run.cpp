// Running, recording, merging and tabulating sweeps (see sim/sweep_run.hpp).
#include "sim/sweep_run.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "sim/result_json.hpp"

namespace sim {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "ivpf-sim sweep 1";

int planner_rank(const SweepConfig& c, Planner p) {
  for (std::size_t k = 0; k < c.planners.size(); ++k) {
    if (c.planners[k] == p) return static_cast<int>(k);
  }
  return static_cast<int>(c.planners.size());
}

void sort_records(const SweepConfig& c, std::vector<SweepRecord>& records) {
  std::stable_sort(records.begin(), records.end(), [&](const SweepRecord& a, const SweepRecord& b) {
    if (a.index != b.index) return a.index < b.index;
    return planner_rank(c, a.planner) < planner_rank(c, b.planner);
  });
}

// What one table row (and one summary entry) counts.
struct Stats {
  int scenes = 0;
  int success = 0;
  int arrived = 0;
  int contact_scenes = 0;
  int contacts_static = 0;
  int contacts_approaching = 0;
  int contacts_stopped = 0;
  int planning_failures = 0;
  int invalid = 0;
  int no_path = 0;      // --prove-blocked: RRT* found no path
  int path_exists = 0;  //                  RRT* found one
  std::vector<double> clearance;
  std::vector<double> time;

  void add(const SweepRecord& r) {
    const Metrics& m = r.result.metrics;
    ++scenes;
    success += sweep_success(m) ? 1 : 0;
    arrived += m.arrived ? 1 : 0;
    contact_scenes += (m.collision || !m.contacts.empty()) ? 1 : 0;
    contacts_static += m.contacts_static;
    contacts_approaching += m.contacts_approaching;
    contacts_stopped += m.contacts_stopped;
    planning_failures += m.planning_failed ? 1 : 0;
    invalid += r.valid ? 0 : 1;
    no_path += r.blocked == 1 ? 1 : 0;
    path_exists += r.blocked == 0 ? 1 : 0;
    if (!m.planning_failed) {
      clearance.push_back(m.min_distance_m);
    }
    if (m.arrived) {
      time.push_back(m.time_s);
    }
  }
};

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json distribution_json(const Distribution& d) {
  return json{{"count", d.count}, {"min", number(d.min)}, {"median", number(d.median)},
              {"p90", number(d.p90)}, {"max", number(d.max)}};
}

json stats_json(const Stats& s) {
  const double n = s.scenes > 0 ? s.scenes : 1;
  return json{{"scenes", s.scenes},
              {"success", s.success},
              {"success_rate", s.success / n},
              {"arrived", s.arrived},
              {"arrival_rate", s.arrived / n},
              {"contact_scenes", s.contact_scenes},
              {"contacts_static", s.contacts_static},
              {"contacts_approaching", s.contacts_approaching},
              {"contacts_stopped", s.contacts_stopped},
              {"planning_failures", s.planning_failures},
              {"invalid_scenes", s.invalid},
              {"proved_no_path", s.no_path},
              {"proved_path_exists", s.path_exists},
              {"min_distance_m", distribution_json(distribution(s.clearance))},
              {"time_s", distribution_json(distribution(s.time))}};
}

// Rows of one planner: every family present, then the static and moving totals and all.
std::vector<std::pair<std::string, Stats>> rows_of(Planner p, const std::vector<SweepRecord>& records) {
  std::vector<Stats> fam(kSweepFamilies);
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
  for (int f = 0; f < kSweepFamilies; ++f) {
    if (fam[static_cast<std::size_t>(f)].scenes > 0) {
      rows.emplace_back(to_string(static_cast<SweepFamily>(f)), fam[static_cast<std::size_t>(f)]);
    }
  }
  rows.emplace_back("all static", stat);
  rows.emplace_back("all moving", moving);
  rows.emplace_back("all", all);
  return rows;
}

// Strict readers for sweep_from_json.
bool get_int(const json& j, const char* key, int& out, std::string& error) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number_integer()) {
    error = std::string(key) + ": expected an integer";
    return false;
  }
  const auto v = it->get<long long>();
  if (v < -2147483647LL || v > 2147483647LL) {
    error = std::string(key) + ": out of range";
    return false;
  }
  out = static_cast<int>(v);
  return true;
}

bool get_string(const json& j, const char* key, std::string& out, std::string& error) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_string()) {
    error = std::string(key) + ": expected a string";
    return false;
  }
  out = it->get<std::string>();
  return true;
}

bool get_bool(const json& j, const char* key, bool& out, std::string& error) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_boolean()) {
    error = std::string(key) + ": expected true or false";
    return false;
  }
  out = it->get<bool>();
  return true;
}

bool get_number(const json& j, const char* key, double& out, std::string& error) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) {
    error = std::string(key) + ": expected a number";
    return false;
  }
  out = it->get<double>();
  return true;
}

// The --set overrides on a generated scene: every name known, every value finite, and the
// resulting parameter sets valid.
bool sets_valid(const std::vector<std::pair<std::string, double>>& sets, std::string& error) {
  Scenario s = make_sweep_scene(1, 0).scenario;
  for (const auto& [name, value] : sets) {
    if (!std::isfinite(value)) {
      error = "--set " + name + ": the value must be a finite number";
      return false;
    }
    if (!set_scenario_parameter(s, name, value)) {
      error = "--set: unknown parameter '" + name + "' (names as in the scenario files' planner.overrides, "
              "safety.* and route.*)";
      return false;
    }
  }
  const char* bad = ivpf::validate(s.params);
  if (bad == nullptr) bad = ivpf::validate(s.vpf_params);
  if (bad == nullptr) bad = ivpf::validate(s.safety);
  if (bad == nullptr) bad = ivpf::validate(s.route);
  if (bad != nullptr) {
    error = std::string("--set: invalid parameters: ") + bad;
    return false;
  }
  return true;
}

json sets_json(const std::vector<std::pair<std::string, double>>& sets) {
  json out = json::array();
  for (const auto& [name, value] : sets) out.push_back(json::array({name, value}));
  return out;
}

bool same_sweep(const SweepConfig& a, const SweepConfig& b) {
  return a.seed == b.seed && a.n == b.n && a.planners == b.planners && a.layers == b.layers &&
         a.duration == b.duration && a.prove_blocked == b.prove_blocked && a.prove_time_s == b.prove_time_s &&
         a.sets == b.sets;
}

}  // namespace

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

SweepScene sweep_scene(const SweepConfig& c, int index) {
  SweepScene s = make_sweep_scene(c.seed, index);
  if (c.duration > 0.0) {
    s.scenario.duration = c.duration;
  }
  for (const auto& [name, value] : c.sets) {
    set_scenario_parameter(s.scenario, name, value);  // checked by validate_sweep_config
  }
  return s;
}

bool validate_sweep_config(const SweepConfig& c, std::string& error) {
  if (c.n < 1) {
    error = "--n must be >= 1";
  } else if (c.planners.empty()) {
    error = "need at least one planner";
  } else if (c.shard_count < 1 || c.shard_index < 0 || c.shard_index >= c.shard_count) {
    error = "--shard i/n needs n >= 1 and 0 <= i < n";
  } else if (c.threads < 1) {
    error = "--threads must be >= 1";
  } else if (!(c.duration >= 0.0) || c.duration > 3600.0) {
    error = "--duration must be between 0 (the generator's) and 3600 s";
  } else if (!(c.prove_time_s > 0.0)) {
    error = "--prove-time must be > 0";
  } else {
    if (!sets_valid(c.sets, error)) return false;
    for (std::size_t a = 0; a < c.planners.size(); ++a) {
      for (std::size_t b = a + 1; b < c.planners.size(); ++b) {
        if (c.planners[a] == c.planners[b]) {
          error = std::string("planner '") + to_string(c.planners[a]) + "' given twice";
          return false;
        }
      }
    }
    return true;
  }
  return false;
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
          RunOptions opt;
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
            r.result = run(scene.scenario, p, opt);
          } else {
            r.result = run(scene.scenario, p, opt);
            controller_failed = controller_failed || !sweep_success(r.result.metrics);
          }
          out.push_back(std::move(r));
        }
        if (c.prove_blocked && controller_failed && !sweep_family_moving(scene.family)) {
          Scenario s = scene.scenario;
          s.rrt_time = c.prove_time_s;
          JointPath path;
          double planning = 0.0;
          std::string error;
          bool found = false;
          {
            const std::lock_guard<std::mutex> lock(rrt_mutex);
            found = plan_rrt(s, path, planning, error);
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

nlohmann::json sweep_to_json(const SweepConfig& c, const std::vector<SweepRecord>& records) {
  json planners = json::array();
  for (Planner p : c.planners) planners.push_back(to_string(p));
  json scenes = json::array();
  for (const SweepRecord& r : records) {
    scenes.push_back(json{{"index", r.index},
                          {"family", to_string(r.family)},
                          {"attempts", r.attempts},
                          {"valid", r.valid},
                          {"planner", to_string(r.planner)},
                          {"blocked", r.blocked < 0 ? json(nullptr) : json(r.blocked == 1)},
                          {"result", to_json(r.result)}});
  }
  json summary = json::array();
  for (Planner p : c.planners) {
    for (const auto& [name, stats] : rows_of(p, records)) {
      json row = stats_json(stats);
      row["planner"] = to_string(p);
      row["family"] = name;
      summary.push_back(row);
    }
  }
  return json{{"format", kFormat},
              {"seed", c.seed},
              {"n", c.n},
              {"planners", planners},
              {"layers", to_string(c.layers)},
              {"duration_s", c.duration > 0.0 ? json(c.duration) : json(nullptr)},
              {"prove_blocked", c.prove_blocked},
              {"prove_time_s", c.prove_time_s},
              {"sets", sets_json(c.sets)},
              {"shard", json{{"index", c.shard_index}, {"count", c.shard_count}}},
              {"scenes", scenes},
              {"summary", summary}};
}

bool sweep_from_json(const nlohmann::json& j, SweepConfig& c, std::vector<SweepRecord>& records,
                     std::string& error) {
  if (!j.is_object()) {
    error = "expected a JSON object (an `ivpf-sim sweep --json` file)";
    return false;
  }
  std::string format;
  if (!get_string(j, "format", format, error)) return false;
  if (format != kFormat) {
    error = "format: '" + format + "' is not '" + kFormat + "'";
    return false;
  }
  SweepConfig cfg;
  std::string layers;
  const auto sd = j.find("seed");
  if (sd == j.end() || !sd->is_number_integer() || sd->get<long long>() < 0 ||
      sd->get<long long>() > 4294967295LL) {
    error = "seed: expected an unsigned 32-bit integer";
    return false;
  }
  cfg.seed = static_cast<unsigned>(sd->get<long long>());
  if (!get_int(j, "n", cfg.n, error) || !get_string(j, "layers", layers, error) ||
      !get_bool(j, "prove_blocked", cfg.prove_blocked, error) ||
      !get_number(j, "prove_time_s", cfg.prove_time_s, error)) {
    return false;
  }
  if (!parse_layers(layers, cfg.layers)) {
    error = "layers: unknown '" + layers + "'";
    return false;
  }
  const auto dur = j.find("duration_s");
  if (dur == j.end() || !(dur->is_null() || dur->is_number())) {
    error = "duration_s: expected a number or null";
    return false;
  }
  cfg.duration = dur->is_null() ? 0.0 : dur->get<double>();
  const auto st = j.find("sets");
  if (st != j.end()) {  // absent in files written before --set existed
    if (!st->is_array()) {
      error = "sets: expected a list of [name, value]";
      return false;
    }
    for (const json& kv : *st) {
      if (!kv.is_array() || kv.size() != 2 || !kv[0].is_string() || !kv[1].is_number()) {
        error = "sets: expected a list of [name, value], got " + kv.dump();
        return false;
      }
      cfg.sets.emplace_back(kv[0].get<std::string>(), kv[1].get<double>());
    }
  }
  const auto pl = j.find("planners");
  if (pl == j.end() || !pl->is_array()) {
    error = "planners: expected a list";
    return false;
  }
  cfg.planners.clear();
  for (const json& p : *pl) {
    Planner planner{};
    if (!p.is_string() || !parse_planner(p.get<std::string>(), planner)) {
      error = "planners: unknown planner " + p.dump();
      return false;
    }
    cfg.planners.push_back(planner);
  }
  const auto sh = j.find("shard");
  if (sh == j.end() || !sh->is_object() || !get_int(*sh, "index", cfg.shard_index, error) ||
      !get_int(*sh, "count", cfg.shard_count, error)) {
    error = "shard: expected {index, count}" + (error.empty() ? "" : " (" + error + ")");
    return false;
  }
  if (!validate_sweep_config(cfg, error)) return false;
  const auto sc = j.find("scenes");
  if (sc == j.end() || !sc->is_array()) {
    error = "scenes: expected a list";
    return false;
  }
  std::vector<SweepRecord> out;
  for (std::size_t i = 0; i < sc->size(); ++i) {
    const json& e = (*sc)[i];
    const std::string where = "scenes[" + std::to_string(i) + "]";
    SweepRecord r;
    std::string family;
    std::string planner;
    if (!e.is_object() || !get_int(e, "index", r.index, error) || !get_string(e, "family", family, error) ||
        !get_int(e, "attempts", r.attempts, error) || !get_bool(e, "valid", r.valid, error) ||
        !get_string(e, "planner", planner, error)) {
      error = where + ": " + (error.empty() ? "expected an object" : error);
      return false;
    }
    if (!parse_sweep_family(family, r.family) || !parse_planner(planner, r.planner)) {
      error = where + ": unknown family '" + family + "' or planner '" + planner + "'";
      return false;
    }
    if (r.index < 0 || r.index >= cfg.n || sweep_family(r.index) != r.family) {
      error = where + ": index " + std::to_string(r.index) + " does not belong to family '" + family +
              "' of a sweep of " + std::to_string(cfg.n);
      return false;
    }
    const auto bl = e.find("blocked");
    if (bl == e.end() || !(bl->is_null() || bl->is_boolean())) {
      error = where + ".blocked: expected true, false or null";
      return false;
    }
    r.blocked = bl->is_null() ? -1 : (bl->get<bool>() ? 1 : 0);
    const auto res = e.find("result");
    if (res == e.end()) {
      error = where + ".result: missing";
      return false;
    }
    if (!from_json(*res, r.result, error)) {
      error = where + ".result." + error;
      return false;
    }
    out.push_back(std::move(r));
  }
  c = cfg;
  records = std::move(out);
  return true;
}

bool merge_sweeps(const std::vector<SweepConfig>& configs, const std::vector<std::vector<SweepRecord>>& parts,
                  SweepConfig& merged, std::vector<SweepRecord>& records, std::string& error) {
  if (configs.empty() || configs.size() != parts.size()) {
    error = "nothing to merge";
    return false;
  }
  const SweepConfig& first = configs.front();
  for (std::size_t k = 1; k < configs.size(); ++k) {
    if (!same_sweep(first, configs[k])) {
      error = "file " + std::to_string(k + 1) +
              " is from another sweep (seed, n, planners, layers, duration and prove settings must match)";
      return false;
    }
  }
  std::vector<int> owner(static_cast<std::size_t>(first.n), -1);
  std::vector<SweepRecord> all;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    std::map<int, int> per_scene;
    for (const SweepRecord& r : parts[k]) {
      const auto i = static_cast<std::size_t>(r.index);
      if (owner[i] >= 0 && owner[i] != static_cast<int>(k)) {
        error = "scene " + std::to_string(r.index) + " is in files " + std::to_string(owner[i] + 1) + " and " +
                std::to_string(k + 1);
        return false;
      }
      owner[i] = static_cast<int>(k);
      ++per_scene[r.index];
      all.push_back(r);
    }
    for (const auto& [index, count] : per_scene) {
      if (count != static_cast<int>(first.planners.size())) {
        error = "scene " + std::to_string(index) + " has " + std::to_string(count) + " runs in file " +
                std::to_string(k + 1) + ", expected one per planner";
        return false;
      }
    }
  }
  int missing = 0;
  int first_missing = -1;
  for (int i = 0; i < first.n; ++i) {
    if (owner[static_cast<std::size_t>(i)] < 0) {
      if (missing++ == 0) first_missing = i;
    }
  }
  if (missing > 0) {
    error = std::to_string(missing) + " of " + std::to_string(first.n) + " scenes missing (first: scene " +
            std::to_string(first_missing) + "); give every shard's file";
    return false;
  }
  merged = first;
  merged.shard_index = 0;
  merged.shard_count = 1;
  sort_records(merged, all);
  records = std::move(all);
  return true;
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
                  "\n%s\n%-19s %6s %7s %7s %7s | %6s %6s %6s | %7s | %-30s | %-25s%s\n", to_string(p), "family",
                  "scenes", "success", "arrived", "contact", "static", "approa", "stoppd", "no plan",
                  "clearance (cm) min/med/p90/max", "time (s) min/med/p90/max",
                  c.prove_blocked ? " | no path / path" : "");
    out += line;
    for (const auto& [name, st] : rows_of(p, records)) {
      if (name == "all static") out += std::string(120, '-') + "\n";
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
      std::snprintf(line, sizeof line, "%-19s %6d %6.0f%% %6.0f%% %6.0f%% | %6d %6d %6d | %7d | %-30s | %-25s%s\n",
                    name.c_str(), st.scenes, 100.0 * st.success / n, 100.0 * st.arrived / n,
                    100.0 * st.contact_scenes / n, st.contacts_static, st.contacts_approaching,
                    st.contacts_stopped, st.planning_failures, dd, tt, proof);
      out += line;
    }
  }
  out +=
      "\nsuccess = arrived and no contact; contact = scenes with any contact; static / approa / stoppd = "
      "contacts with\na static obstacle, with the arm approaching faster than 1 cm/s, with the arm stopped or "
      "retreating;\nclearance = smallest arm-obstacle distance of the run; time over arrived runs only.\n";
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

}  // namespace sim
