#pragma once
// What sweep_run.cpp and sweep_json.cpp share: the records' order and the per-family counts behind
// the table and the JSON summary.
#include <string>
#include <utility>
#include <vector>

#include "sim/experiments/sweep_run.hpp"

namespace sim::experiments::sweep_detail {

// Records sorted by scene index, then planner in c.planners order.
void sort_records(const SweepConfig& c, std::vector<SweepRecord>& records);

// What one table row (and one summary entry) counts.
struct Stats {
  int scenes = 0;
  int success = 0;
  int arrived = 0;
  int contact_scenes = 0;
  int contacts_static = 0;
  int contacts_self = 0;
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
    contacts_self += m.contacts_self;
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

// Rows of one planner: every family present, then the static and moving totals and all.
std::vector<std::pair<std::string, Stats>> rows_of(Planner p, const std::vector<SweepRecord>& records);

}  // namespace sim::experiments::sweep_detail
