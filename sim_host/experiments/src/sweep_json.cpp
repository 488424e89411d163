// Sweeps as JSON: a run's records and per-family summary, read back strictly, and the shards of a
// sweep merged (see sim/experiments/sweep_run.hpp).
#include <cmath>
#include <map>
#include <stdexcept>

#include "sim/experiments/sweep_run.hpp"
#include "sim/report/result_json.hpp"
#include "sweep_stats.hpp"

namespace sim::experiments {
namespace {

using nlohmann::json;
using sweep_detail::rows_of;
using sweep_detail::sort_records;
using sweep_detail::Stats;

constexpr const char* kFormat = "ivpf-sim sweep 1";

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
              {"contacts_self", s.contacts_self},
              {"contacts_approaching", s.contacts_approaching},
              {"contacts_stopped", s.contacts_stopped},
              {"planning_failures", s.planning_failures},
              {"invalid_scenes", s.invalid},
              {"proved_no_path", s.no_path},
              {"proved_path_exists", s.path_exists},
              {"min_distance_m", distribution_json(distribution(s.clearance))},
              {"time_s", distribution_json(distribution(s.time))}};
}

// Strict readers for sweep_from_json: j[key] when it is of the JSON type `is` tests, else an
// error naming the key (the field) and what was expected.
template <typename T>
bool get_typed(const json& j, const char* key, bool (json::*is)() const noexcept, const char* expected, T& out,
               hal::Error& error) {
  const auto it = j.find(key);
  if (it == j.end() || !((*it).*is)()) {
    error = hal::Error{"", key, std::string("expected ") + expected};
    return false;
  }
  out = it->get<T>();
  return true;
}

bool get_int(const json& j, const char* key, int& out, hal::Error& error) {
  long long v = 0;
  if (!get_typed(j, key, &json::is_number_integer, "an integer", v, error)) return false;
  if (v < -2147483647LL || v > 2147483647LL) {
    error = hal::Error{"", key, "out of range"};
    return false;
  }
  out = static_cast<int>(v);
  return true;
}

bool get_string(const json& j, const char* key, std::string& out, hal::Error& error) {
  return get_typed(j, key, &json::is_string, "a string", out, error);
}

bool get_bool(const json& j, const char* key, bool& out, hal::Error& error) {
  return get_typed(j, key, &json::is_boolean, "true or false", out, error);
}

bool get_number(const json& j, const char* key, double& out, hal::Error& error) {
  return get_typed(j, key, &json::is_number, "a number", out, error);
}

json sets_json(const std::vector<std::pair<std::string, double>>& sets) {
  json out = json::array();
  for (const auto& [name, value] : sets) out.push_back(json::array({name, value}));
  return out;
}

bool same_sweep(const SweepConfig& a, const SweepConfig& b) {
  return a.seed == b.seed && a.n == b.n && a.planners == b.planners && a.layers == b.layers &&
         a.duration == b.duration && a.prove_blocked == b.prove_blocked && a.prove_time_s == b.prove_time_s &&
         a.sets == b.sets && a.families == b.families;
}

}  // namespace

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
                          {"result", report::to_json(r.result)}});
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
  json out = json{{"format", kFormat},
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
  if (!c.families.empty()) {  // only with --family: the files of a round sweep are as before
    json families = json::array();
    for (SweepFamily f : c.families) families.push_back(to_string(f));
    out["families"] = families;
  }
  return out;
}

hal::Result<> sweep_from_json(const nlohmann::json& j, SweepConfig& c, std::vector<SweepRecord>& records) {
  hal::Error error;
  if (!j.is_object()) {
    return hal::failure("expected a JSON object (an `ivpf-sim sweep --json` file)");
  }
  std::string format;
  if (!get_string(j, "format", format, error)) return error;
  if (format != kFormat) {
    return hal::failure("format: '" + format + "' is not '" + kFormat + "'");
  }
  SweepConfig cfg;
  std::string layers;
  const auto sd = j.find("seed");
  if (sd == j.end() || !sd->is_number_integer() || sd->get<long long>() < 0 ||
      sd->get<long long>() > 4294967295LL) {
    return hal::failure("seed: expected an unsigned 32-bit integer");
  }
  cfg.seed = static_cast<unsigned>(sd->get<long long>());
  if (!get_int(j, "n", cfg.n, error) || !get_string(j, "layers", layers, error) ||
      !get_bool(j, "prove_blocked", cfg.prove_blocked, error) ||
      !get_number(j, "prove_time_s", cfg.prove_time_s, error)) {
    return error;
  }
  if (!parse_layers(layers, cfg.layers)) {
    return hal::failure("layers: unknown '" + layers + "'");
  }
  const auto dur = j.find("duration_s");
  if (dur == j.end() || !(dur->is_null() || dur->is_number())) {
    return hal::failure("duration_s: expected a number or null");
  }
  cfg.duration = dur->is_null() ? 0.0 : dur->get<double>();
  const auto st = j.find("sets");
  if (st != j.end()) {  // absent in files written before --set existed
    if (!st->is_array()) {
      return hal::failure("sets: expected a list of [name, value]");
    }
    for (const json& kv : *st) {
      if (!kv.is_array() || kv.size() != 2 || !kv[0].is_string() || !kv[1].is_number()) {
        return hal::failure("sets: expected a list of [name, value], got " + kv.dump());
      }
      cfg.sets.emplace_back(kv[0].get<std::string>(), kv[1].get<double>());
    }
  }
  const auto fm = j.find("families");
  if (fm != j.end()) {  // only with --family
    if (!fm->is_array()) return hal::failure("families: expected a list of family names");
    for (const json& f : *fm) {
      SweepFamily family{};
      if (!f.is_string() || !parse_sweep_family(f.get<std::string>(), family)) {
        return hal::failure("families: unknown family " + f.dump());
      }
      cfg.families.push_back(family);
    }
  }
  const auto pl = j.find("planners");
  if (pl == j.end() || !pl->is_array()) {
    return hal::failure("planners: expected a list");
  }
  cfg.planners.clear();
  for (const json& p : *pl) {
    Planner planner{};
    if (!p.is_string() || !parse_planner(p.get<std::string>(), planner)) {
      return hal::failure("planners: unknown planner " + p.dump());
    }
    cfg.planners.push_back(planner);
  }
  const auto sh = j.find("shard");
  if (sh == j.end() || !sh->is_object() || !get_int(*sh, "index", cfg.shard_index, error) ||
      !get_int(*sh, "count", cfg.shard_count, error)) {
    return hal::failure("shard: expected {index, count}" +
                        (error.reason.empty() ? "" : " (" + error.message() + ")"));
  }
  if (hal::Result<> valid = validate_sweep_config(cfg); !valid) return valid;
  const auto sc = j.find("scenes");
  if (sc == j.end() || !sc->is_array()) {
    return hal::failure("scenes: expected a list");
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
      return hal::failure(where + ": " + (error.reason.empty() ? "expected an object" : error.message()));
    }
    if (!parse_sweep_family(family, r.family) || !parse_planner(planner, r.planner)) {
      return hal::failure(where + ": unknown family '" + family + "' or planner '" + planner + "'");
    }
    if (r.index < 0 || r.index >= cfg.n || sweep_family(cfg, r.index) != r.family) {
      return hal::failure(where + ": index " + std::to_string(r.index) + " does not belong to family '" + family +
                          "' of a sweep of " + std::to_string(cfg.n));
    }
    const auto bl = e.find("blocked");
    if (bl == e.end() || !(bl->is_null() || bl->is_boolean())) {
      return hal::failure(where + ".blocked: expected true, false or null");
    }
    r.blocked = bl->is_null() ? -1 : (bl->get<bool>() ? 1 : 0);
    const auto res = e.find("result");
    if (res == e.end()) {
      return hal::failure(where + ".result: missing");
    }
    if (const hal::Result<> read = report::from_json(*res, r.result); !read) {
      return hal::failure(where + ".result." + read.message());
    }
    out.push_back(std::move(r));
  }
  c = cfg;
  records = std::move(out);
  return {};
}

hal::Result<> merge_sweeps(const std::vector<SweepConfig>& configs,
                           const std::vector<std::vector<SweepRecord>>& parts, SweepConfig& merged,
                           std::vector<SweepRecord>& records) {
  if (configs.empty() || configs.size() != parts.size()) {
    return hal::failure("nothing to merge");
  }
  const SweepConfig& first = configs.front();
  for (std::size_t k = 1; k < configs.size(); ++k) {
    if (!same_sweep(first, configs[k])) {
      return hal::failure("file " + std::to_string(k + 1) +
                          " is from another sweep (seed, n, planners, layers, duration and prove settings must match)");
    }
  }
  std::vector<int> owner(static_cast<std::size_t>(first.n), -1);
  std::vector<SweepRecord> all;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    std::map<int, int> per_scene;
    for (const SweepRecord& r : parts[k]) {
      const auto i = static_cast<std::size_t>(r.index);
      if (owner[i] >= 0 && owner[i] != static_cast<int>(k)) {
        return hal::failure("scene " + std::to_string(r.index) + " is in files " + std::to_string(owner[i] + 1) +
                            " and " + std::to_string(k + 1));
      }
      owner[i] = static_cast<int>(k);
      ++per_scene[r.index];
      all.push_back(r);
    }
    for (const auto& [index, count] : per_scene) {
      if (count != static_cast<int>(first.planners.size())) {
        return hal::failure("scene " + std::to_string(index) + " has " + std::to_string(count) + " runs in file " +
                            std::to_string(k + 1) + ", expected one per planner");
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
    return hal::failure(std::to_string(missing) + " of " + std::to_string(first.n) + " scenes missing (first: scene " +
                        std::to_string(first_missing) + "); give every shard's file");
  }
  merged = first;
  merged.shard_index = 0;
  merged.shard_count = 1;
  sort_records(merged, all);
  records = std::move(all);
  return {};
}

}  // namespace sim::experiments
