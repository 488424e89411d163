// A task in the simulator (docs/scenarios.md, "Tasks"): the scenario's targets: read and written
// back, run through the firmware's goal queue in the loop, its legs in order with their dwell, a
// moving goal arriving only once it has stopped, and the layers that cannot run a task saying so.
#include <string>

#include "result_text.hpp"
#include "sim/scenario_writer.hpp"
#include "sim/sitl/simulation.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

namespace {

// Three goals in front of the home pose's tool (about (0.21, -0.26, 0.51)), no obstacle.
const char* kTask = R"(name: task
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
targets:
  - position: [0.3, -0.2, 0.4]
    dwell_s: 0.3
  - position: [0.4, 0.0, 0.35]
    tolerance: 0.02
    speed_scale: 0.5
  - waypoints:
      - {t: 0.0, position: [0.35, 0.1, 0.35]}
      - {t: 9.0, position: [0.35, 0.2, 0.35]}
simulation:
  duration: 20
)";

// yaml-cpp allocates some statics lazily (first parse, flow mappings, the first error paths);
// exercise them once before CppUTest's per-test leak detector starts counting.
const bool g_warm = [] {
  sim::Scenario s;
  std::string err;
  (void)passed(sim::parse_scenario(kTask, "w.yaml", s), err);
  (void)passed(sim::parse_scenario(sim::scenario_yaml(s), "w.yaml", s), err);
  (void)passed(sim::parse_scenario("name: [unclosed", "w.yaml", s), err);
  (void)passed(sim::parse_scenario(std::string(kTask) + "target: {position: [0.4, 0, 0.4]}\n", "w.yaml", s), err);
  return true;
}();

sim::Scenario parse(const char* text) {
  sim::Scenario s;
  std::string err;
  CHECK_TEXT(passed(sim::parse_scenario(text, "task.yaml", s), err), err.c_str());
  return s;
}

}  // namespace

// Defined first so that it runs last (CppUTest runs tests in reverse order): yaml-cpp's first
// use in a process allocates statics that the per-test leak check would count.
TEST_GROUP(ScenarioTask){};

TEST(ScenarioTask, GivenTargets_ThenEachGoalIsReadAndWrittenBackTheSame) {
  const sim::Scenario s = parse(kTask);
  CHECK_EQUAL(3U, s.targets.size());
  DOUBLES_EQUAL(0.3, s.targets[0].dwell_s, 0.0);
  DOUBLES_EQUAL(0.02, s.targets[1].tolerance, 0.0);
  DOUBLES_EQUAL(0.5, s.targets[1].speed_scale, 0.0);
  CHECK_EQUAL(2U, s.targets[2].waypoints.size());
  DOUBLES_EQUAL(0.15, sim::goal_position_at(s.targets[2], 4.5).y(), 1e-12);
  DOUBLES_EQUAL(0.2, sim::goal_position_at(s.targets[2], 30.0).y(), 0.0);
  // The first goal is the scenario's target.
  DOUBLES_EQUAL(0.3, s.target.position.x(), 0.0);
  const sim::Scenario back = parse(sim::scenario_yaml(s).c_str());
  CHECK_EQUAL(3U, back.targets.size());
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(back.targets[i].target.position == s.targets[i].target.position);
    DOUBLES_EQUAL(s.targets[i].dwell_s, back.targets[i].dwell_s, 0.0);
    DOUBLES_EQUAL(s.targets[i].speed_scale, back.targets[i].speed_scale, 0.0);
    CHECK_EQUAL(s.targets[i].waypoints.size(), back.targets[i].waypoints.size());
  }
}

TEST(ScenarioTask, GivenBadTargets_ThenAnErrorNamesTheField) {
  sim::Scenario s;
  std::string err;
  const std::string both = std::string(kTask) + "target: {position: [0.4, 0, 0.4]}\n";
  CHECK_FALSE(passed(sim::parse_scenario(both, "x.yaml", s), err));
  STRCMP_CONTAINS("targets: give either target or targets", err.c_str());
  const char* scale = R"(name: t
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
targets:
  - position: [0.4, 0.0, 0.4]
    speed_scale: 1.5
)";
  CHECK_FALSE(passed(sim::parse_scenario(scale, "x.yaml", s), err));
  STRCMP_CONTAINS("x.yaml:6: targets[0].speed_scale: must be in (0, 1]", err.c_str());
  const char* unknown = R"(name: t
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
targets:
  - position: [0.4, 0.0, 0.4]
    dwel_s: 1
)";
  CHECK_FALSE(passed(sim::parse_scenario(unknown, "x.yaml", s), err));
  STRCMP_CONTAINS("targets[0]", err.c_str());
  STRCMP_CONTAINS("dwel_s", err.c_str());
}

TEST(ScenarioTask, GivenATask_WhenRunInTheLoop_ThenEveryLegArrivesInOrder) {
  const sim::Scenario s = parse(kTask);
  sim::sitl::RunOptions o;
  o.record = false;
  const sim::Metrics m = sim::sitl::run(s, sim::Planner::kIvpf, o).metrics;
  CHECK_TEXT(m.note.empty(), m.note.c_str());
  CHECK_EQUAL(3U, m.legs.size());
  for (const sim::LegMetrics& l : m.legs) {
    CHECK(l.arrived);
    CHECK(l.time_s > 0.0);
    CHECK_EQUAL(0, l.contacts);
  }
  CHECK(m.arrived);
  // Leg k + 1 starts when leg k arrived and dwelled (to a cycle of 4 ms).
  DOUBLES_EQUAL(m.legs[0].start_s + m.legs[0].time_s + 0.3, m.legs[1].start_s, 0.0041);
  DOUBLES_EQUAL(m.legs[1].start_s + m.legs[1].time_s, m.legs[2].start_s, 0.0041);
  // The moving goal arrives only once it has stopped (t = 9 s), and the run with it.
  CHECK(m.legs[2].start_s + m.legs[2].time_s >= 9.0);
  DOUBLES_EQUAL(m.legs[2].start_s + m.legs[2].time_s, m.time_s, 1e-9);
  // The half-speed leg: no faster than the joint cap allows at half the command (a sanity bound).
  CHECK(m.legs[1].time_s > 0.2);
}

TEST(ScenarioTask, GivenATask_WhenTheFieldAloneRuns_ThenTheRunSaysItCannot) {
  const sim::Scenario s = parse(kTask);
  sim::sitl::RunOptions o;
  o.record = false;
  o.layers = sim::Layers::kField;
  const sim::Metrics m = sim::sitl::run(s, sim::Planner::kIvpf, o).metrics;
  CHECK_FALSE(m.arrived);
  STRCMP_CONTAINS("a task (targets:) runs through the firmware's layers only", m.note.c_str());
}

TEST(ScenarioTask, GivenTheTaskOfTheBusRun_ThenEveryLegArrivesWithoutContactOrStall) {
  // scenarios/task_three_goals.yaml, which fw_e2e_vcan runs on the bus and compares with this
  // run: its header's figures (three legs, no contact, no route, sphere A delaying leg 2).
  sim::Scenario s;
  std::string err;
  CHECK_TEXT(passed(sim::load_scenario(std::string(IVPF_SCENARIO_DIR) + "/task_three_goals.yaml", s), err), err.c_str());
  sim::sitl::RunOptions o;
  o.record = false;
  const sim::Metrics m = sim::sitl::run(s, sim::Planner::kIvpf, o).metrics;
  CHECK_TEXT(m.note.empty(), m.note.c_str());
  CHECK(m.arrived);
  CHECK_FALSE(m.collision);
  CHECK_EQUAL(3U, m.legs.size());
  for (const sim::LegMetrics& l : m.legs) {
    CHECK(l.arrived);
    CHECK_EQUAL(0, l.contacts);
  }
  CHECK_EQUAL(0, m.layer_counts.route_plans);
  DOUBLES_EQUAL(1.904, m.legs[0].time_s, 0.02);
  DOUBLES_EQUAL(2.640, m.legs[1].time_s, 0.02);  // 1.68 s without A
  DOUBLES_EQUAL(1.572, m.legs[2].time_s, 0.02);
  DOUBLES_EQUAL(0.0124, m.min_d1_m, 0.002);
  DOUBLES_EQUAL(0.0254, m.min_d2_m, 0.002);
}
