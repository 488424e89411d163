// A run's result as JSON (sim/report/result_json.hpp): every metric survives the round trip,
// non-finite numbers are null, broken input names the field.
#include <cmath>
#include <limits>
#include <string>

#include "sim/report/result_json.hpp"
#include "result_text.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

TEST_GROUP(ResultJson){};

// Given a result with every kind of field set by hand, from_json(to_json(r)) gives it back.
TEST(ResultJson, RoundTripKeepsEveryMetric) {
  sim::RunResult r;
  r.scenario = "wall \"quoted\"";
  r.planner = sim::Planner::kVpf;
  sim::Metrics& m = r.metrics;
  m.arrived = true;
  m.time_s = 3.1415926535897931;
  m.collision = true;
  m.collision_time_s = 0.48;
  m.collision_with = "O0";
  m.min_d1_m = -0.002;
  m.min_d2_m = std::numeric_limits<double>::infinity();
  m.min_distance_m = -0.002;
  m.final_d0_m = 0.0099;
  m.path_length_m = 0.51;
  m.peak_joint_speed = 0.62;
  m.jerk_cost = 1.5e3;
  m.note = "n";
  m.contacts.push_back(sim::Contact{0.48, "O0", 6, true, 0.2, 0.002});
  m.contacts.push_back(sim::Contact{1.25, "O1", 3, false, -0.01, 0.0005});
  m.contacts_static = 1;
  m.contacts_approaching = 1;
  m.contacts_stopped = 1;
  m.layers = sim::Layers::kFirmware;
  m.layer_counts.cycles = 1200;
  m.layer_counts.limits = 7;
  m.layer_counts.safety_active = 30;
  m.layer_counts.safety_stop = 2;
  m.layer_counts.monitor_limited = 410;
  m.layer_counts.min_monitor_scale = 0.0;
  m.layer_counts.faults = 1;
  m.layer_counts.first_fault = "feedback timeout";
  const nlohmann::json j = sim::report::to_json(r);
  // The `run --json` names of before, and the new ones.
  for (const char* key : {"scenario", "planner", "arrived", "collision", "time_s", "min_d1_m", "min_d2_m",
                          "final_d0_m", "path_length_m", "collision_time_s", "collision_with", "min_distance_m",
                          "peak_joint_speed_rad_s", "jerk_cost", "planning_time_s", "planning_failed", "note",
                          "contacts", "contacts_static", "contacts_approaching", "contacts_stopped", "layers",
                          "layer_counts"}) {
    CHECK_TEXT(j.contains(key), key);
  }
  CHECK(j["min_d2_m"].is_null());
  STRCMP_EQUAL("firmware", j["layers"].get<std::string>().c_str());
  sim::RunResult back;
  std::string err;
  CHECK_TEXT(passed(sim::report::from_json(nlohmann::json::parse(j.dump()), back), err), err.c_str());
  STRCMP_EQUAL(r.scenario.c_str(), back.scenario.c_str());
  CHECK(back.planner == sim::Planner::kVpf);
  DOUBLES_EQUAL(m.time_s, back.metrics.time_s, 0.0);
  CHECK(std::isinf(back.metrics.min_d2_m));
  LONGS_EQUAL(2, static_cast<long>(back.metrics.contacts.size()));
  STRCMP_EQUAL("O1", back.metrics.contacts[1].obstacle.c_str());
  LONGS_EQUAL(3, back.metrics.contacts[1].link);
  CHECK_FALSE(back.metrics.contacts[1].obstacle_static);
  DOUBLES_EQUAL(-0.01, back.metrics.contacts[1].approach_speed_m_s, 0.0);
  LONGS_EQUAL(410, back.metrics.layer_counts.monitor_limited);
  STRCMP_EQUAL("feedback timeout", back.metrics.layer_counts.first_fault.c_str());
  CHECK(back.metrics.layers == sim::Layers::kFirmware);
  STRCMP_EQUAL(j.dump().c_str(), sim::report::to_json(back).dump().c_str());
  STRCMP_EQUAL(j.dump().c_str(), sim::report::metrics_json(back).c_str());

  // Not arrived, no collision: time and collision fields are null and read back as "never".
  m.arrived = false;
  m.collision = false;
  const nlohmann::json k = sim::report::to_json(r);
  CHECK(k["time_s"].is_null());
  CHECK(k["collision_with"].is_null());
  CHECK_TEXT(passed(sim::report::from_json(k, back), err), err.c_str());
  DOUBLES_EQUAL(-1.0, back.metrics.time_s, 0.0);
  DOUBLES_EQUAL(-1.0, back.metrics.collision_time_s, 0.0);
}

TEST(ResultJson, BrokenInputNamesTheField) {
  sim::RunResult r;
  nlohmann::json j = sim::report::to_json(r);
  j["layer_counts"]["cycles"] = "many";
  std::string err;
  CHECK_FALSE(passed(sim::report::from_json(j, r), err));
  STRCMP_EQUAL("layer_counts.cycles: expected an integer", err.c_str());
  j = sim::report::to_json(r);
  j.erase("arrived");
  CHECK_FALSE(passed(sim::report::from_json(j, r), err));
  STRCMP_EQUAL("arrived: missing", err.c_str());
  CHECK_FALSE(passed(sim::report::from_json(nlohmann::json::array(), r), err));
}
