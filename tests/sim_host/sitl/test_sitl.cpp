// Software in the loop and contact accounting (docs/safety.md): the simulator runs the
// firmware's own cycle, the layers can be compared, and every contact is counted by who caused it.
#include <cmath>
#include <string>

#include "sim/sitl/simulation.hpp"
#include "result_text.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

#ifndef IVPF_SCENARIO_DIR
#error "IVPF_SCENARIO_DIR must point at scenarios/"
#endif

namespace {

sim::Scenario load(const std::string& name) {
  sim::Scenario s;
  std::string err;
  const std::string path = std::string(IVPF_SCENARIO_DIR) + "/" + name + ".yaml";
  CHECK_TEXT(passed(sim::load_scenario(path, s), err), err.c_str());
  return s;
}

sim::Metrics simulate(const sim::Scenario& s, sim::Layers layers, sim::Planner p = sim::Planner::kIvpf) {
  sim::sitl::RunOptions o;
  o.record = false;
  o.layers = layers;
  return sim::sitl::run(s, p, o).metrics;
}

}  // namespace

// Defined first so that it runs last (CppUTest runs tests in reverse order): yaml-cpp's first
// use in a process allocates statics that the per-test leak check would count.
TEST_GROUP(ScenarioSafetySection){};

TEST(ScenarioSafetySection, BadSafetyParametersAreAnErrorNamingTheField) {
  sim::Scenario s;
  std::string err;
  const char* text = R"(name: t
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
target:
  position: [0.45, 0.0, 0.4]
safety:
  gian: 0.2
)";
  CHECK_FALSE(passed(sim::parse_scenario(text, "x.yaml", s), err));
  STRCMP_CONTAINS("safety.gian", err.c_str());
  const char* bad = R"(name: t
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
target:
  position: [0.45, 0.0, 0.4]
safety:
  stopping_distance: 0.5
)";
  CHECK_FALSE(passed(sim::parse_scenario(bad, "x.yaml", s), err));
  STRCMP_CONTAINS("stopping_distance", err.c_str());
}

TEST_GROUP(ContactAccounting){};

TEST(ContactAccounting, GivenTheFieldAloneDrivesIntoAWall_ThenOneStaticContactApproachingFast) {
  const sim::Scenario s = load("regressions/wall_tangent_contact");
  const sim::Metrics m = simulate(s, sim::Layers::kField);
  CHECK(m.collision);
  CHECK(m.contacts.size() >= 1U);
  const sim::Contact& c = m.contacts.front();
  STRCMP_EQUAL("O0", c.obstacle.c_str());
  CHECK(c.obstacle_static);
  CHECK(c.link >= 1 && c.link <= 6);
  CHECK_TEXT(c.approach_speed_m_s > sim::kContactApproachThreshold, std::to_string(c.approach_speed_m_s).c_str());
  CHECK(c.depth_m >= 0.0);
  CHECK(m.contacts_static >= 1);
  CHECK(m.contacts_approaching >= 1);
  LONGS_EQUAL(static_cast<long>(m.contacts.size()), m.contacts_approaching + m.contacts_stopped);
  DOUBLES_EQUAL(0.29, m.collision_time_s, 0.05);  // measured: contact at 0.29 s (0.48 s with the old, thinner bodies)
}

// The cell's wall and post: the field alone (which repels from them as from obstacles) still
// touches the wall (counted as a static contact named by the cell), every layer keeps off it
// and arrives round it (measured: 4.1 s over the wall, the closest approach to the cell 7.3 mm).
TEST(ContactAccounting, GivenTheCellsWall_TheFieldAloneTouchesItAndEveryLayerKeepsOff) {
  const sim::Scenario s = load("cell_wall");
  LONGS_EQUAL(2, s.cell.num_shapes);
  LONGS_EQUAL(1, s.cell.num_zones);
  const sim::Metrics field = simulate(s, sim::Layers::kField);
  CHECK(field.collision);
  CHECK(field.contacts_static >= 1);
  STRCMP_EQUAL("cell: wall", field.contacts.front().obstacle.c_str());
  CHECK(field.contacts.front().obstacle_static);
  CHECK(field.min_self_distance_m < 0.0);
  const sim::Metrics full = simulate(s, sim::Layers::kFull);
  CHECK_TEXT(full.arrived, full.note.c_str());
  CHECK_FALSE(full.collision);
  LONGS_EQUAL(0, static_cast<long>(full.contacts.size()));
  CHECK(full.min_self_distance_m > 0.0);
  DOUBLES_EQUAL(4.1, full.time_s, 1.0);
}

TEST(ContactAccounting, GivenASphereThrownAtAStoppedArm_ThenTheContactCountsAsArmStopped) {
  const sim::Scenario s = load("regressions/sphere_at_stopped_arm");
  const sim::Metrics m = simulate(s, sim::Layers::kField);
  CHECK(m.collision);
  LONGS_EQUAL(1, static_cast<long>(m.contacts.size()));
  const sim::Contact& c = m.contacts.front();
  STRCMP_EQUAL("thrown", c.obstacle.c_str());
  CHECK_FALSE(c.obstacle_static);
  CHECK(std::abs(c.approach_speed_m_s) <= sim::kContactApproachThreshold);
  LONGS_EQUAL(0, m.contacts_static);
  LONGS_EQUAL(0, m.contacts_approaching);
  LONGS_EQUAL(1, m.contacts_stopped);
}

TEST_GROUP(SoftwareInTheLoop){};

TEST(SoftwareInTheLoop, GivenTheWallScene_TheLayersBehaveAsMeasured) {
  const sim::Scenario s = load("regressions/wall_tangent_contact");
  // Without the safety layer (and without the way round, as first measured) the firmware's
  // separation monitor prevents the contact by holding the arm: safe, but stuck short of the target.
  sim::Scenario no_route = s;
  no_route.route.enabled = false;
  const sim::Metrics fw = simulate(no_route, sim::Layers::kFirmware);
  CHECK(fw.layers == sim::Layers::kFirmware);
  CHECK_FALSE(fw.collision);
  CHECK_FALSE(fw.arrived);
  CHECK(fw.final_d0_m > 0.1);
  CHECK(fw.layer_counts.monitor_limited > fw.layer_counts.cycles / 2);
  DOUBLES_EQUAL(0.0, fw.layer_counts.min_monitor_scale, 1e-9);
  LONGS_EQUAL(0, fw.layer_counts.safety_active);
  // Every layer: around the wall, arrived, no contact; the monitor never has to act.
  const sim::Metrics full = simulate(s, sim::Layers::kFull);
  CHECK(full.layers == sim::Layers::kFull);
  CHECK(full.arrived);
  CHECK_FALSE(full.collision);
  LONGS_EQUAL(0, static_cast<long>(full.contacts.size()));
  CHECK(full.min_distance_m > 0.0);
  CHECK(full.layer_counts.safety_active > 0);
  LONGS_EQUAL(0, full.layer_counts.monitor_limited);
  LONGS_EQUAL(0, full.layer_counts.faults);
}

// The way round (docs/route.md): the field stalls 5 cm short of the target (20 cm with the old,
// thinner bodies), 5 mm from the wall;
// the firmware plans a route over it, follows it through the safety layer and arrives.
TEST(SoftwareInTheLoop, GivenAStallBehindAWall_TheWayRoundArrives) {
  const sim::Scenario s = load("regressions/wall_stall_way_round");
  sim::Scenario no_route = s;
  no_route.route.enabled = false;
  const sim::Metrics stuck = simulate(no_route, sim::Layers::kFull);
  CHECK_FALSE(stuck.arrived);
  CHECK(stuck.final_d0_m > 0.04);
  LONGS_EQUAL(0, stuck.layer_counts.route_plans);
  const sim::Metrics m = simulate(s, sim::Layers::kFull);
  CHECK(m.arrived);
  LONGS_EQUAL(0, static_cast<long>(m.contacts.size()));
  CHECK(m.min_distance_m > 0.004);
  LONGS_EQUAL(1, m.layer_counts.route_plans);
  LONGS_EQUAL(1, m.layer_counts.routes_found);
  LONGS_EQUAL(0, m.layer_counts.routes_abandoned);
  CHECK(m.layer_counts.route_cycles > 250);  // the route, not the field, commanded for > 1 s
  CHECK(m.layer_counts.route_failure.empty());
  // Deterministic, like every SITL run.
  const sim::Metrics again = simulate(s, sim::Layers::kFull);
  DOUBLES_EQUAL(m.time_s, again.time_s, 0.0);
  LONGS_EQUAL(m.layer_counts.route_cycles, again.layer_counts.route_cycles);
}

TEST(SoftwareInTheLoop, RunsAreDeterministic) {
  const sim::Scenario s = load("paper_dynamic_2");
  const sim::Metrics a = simulate(s, sim::Layers::kFull);
  const sim::Metrics b = simulate(s, sim::Layers::kFull);
  DOUBLES_EQUAL(a.time_s, b.time_s, 0.0);
  DOUBLES_EQUAL(a.min_d1_m, b.min_d1_m, 0.0);
  DOUBLES_EQUAL(a.path_length_m, b.path_length_m, 0.0);
  LONGS_EQUAL(a.layer_counts.safety_active, b.layer_counts.safety_active);
}

TEST(SoftwareInTheLoop, WhereNoLayerActsTheFirmwareRunsTheFieldsPath) {
  // No obstacle anywhere near: the firmware's cycle (tracker, watchdogs, monitor, safety layer)
  // changes nothing, so it follows the field-only run to within the sensor's sampling.
  sim::Scenario s = load("paper_static_1");
  s.obstacles.clear();
  s.obstacle_a.clear();
  s.obstacle_b.clear();
  const sim::Metrics field = simulate(s, sim::Layers::kField);
  const sim::Metrics full = simulate(s, sim::Layers::kFull);
  CHECK(field.arrived);
  CHECK(full.arrived);
  LONGS_EQUAL(0, full.layer_counts.faults);
  LONGS_EQUAL(0, full.layer_counts.monitor_limited);
  // The safety layer's acceleration boxes may act, never a damper (there is no obstacle).
  DOUBLES_EQUAL(field.time_s, full.time_s, std::max(0.1, 0.05 * field.time_s));
  DOUBLES_EQUAL(field.path_length_m, full.path_length_m, 0.03 * field.path_length_m + 0.005);
}

TEST(SoftwareInTheLoop, ASlowSensorStillKeepsTheArmClear) {
  // The sensor at 10 Hz with 50 ms latency: the tracker extrapolates, the layer keeps its margin.
  sim::Scenario s = load("paper_dynamic_2");
  s.sensor_rate = 10.0;
  s.sensor_latency = 0.05;
  const sim::Metrics m = simulate(s, sim::Layers::kFull);
  CHECK_FALSE(m.collision);
  LONGS_EQUAL(0, m.layer_counts.faults);
  CHECK(m.min_distance_m > 0.0);
}

TEST(SoftwareInTheLoop, GivenASensorAt15HzWith70msLatencyThenTheFirmwareStartsAndArrives) {
  // The lists in flight overlap (70 ms > the 66.7 ms period): one in-flight slot had replaced every
  // list before it arrived, and the firmware never started ("start-up timed out").
  sim::Scenario s = load("paper_dynamic_1");
  s.sensor_rate = 15.0;
  s.sensor_latency = 0.07;
  const sim::Metrics m = simulate(s, sim::Layers::kFull);
  LONGS_EQUAL(0, m.layer_counts.faults);
  CHECK(m.arrived);
  CHECK_FALSE(m.collision);
}

TEST(SoftwareInTheLoop, GivenAnImperfectSensorThenTheStaticScenesKeepClearAndTheRunIsTheSameForTheSameSeed) {
  // (15 Hz, 100 ms, 5 mm, 5 % dropout) on the paper's static scenes: no contact, no fault.
  for (const char* name : {"paper_static_1", "paper_static_2"}) {
    sim::Scenario s = load(name);
    s.sensor_rate = 15.0;
    s.sensor_latency = 0.1;
    s.sensor_noise = 0.005 / 3.0;
    s.sensor_dropout = 0.05;
    s.sensor_seed = 3;
    const sim::Metrics a = simulate(s, sim::Layers::kFull);
    CHECK_TEXT(!a.collision, name);
    LONGS_EQUAL(0, a.layer_counts.faults);
    const sim::Metrics b = simulate(s, sim::Layers::kFull);
    DOUBLES_EQUAL(a.min_distance_m, b.min_distance_m, 0.0);
    DOUBLES_EQUAL(a.time_s, b.time_s, 0.0);
  }
}

// Defined last, so it runs first (CppUTest runs tests in reverse order): the process's first
// yaml-cpp parse allocates statics that live until exit, which the per-test leak check would
// blame on whichever test parsed first.
TEST_GROUP(ScenarioFirstLoad){};

TEST(ScenarioFirstLoad, TheRegressionScenesLoad) {
  IGNORE_ALL_LEAKS_IN_TEST();
  const sim::Scenario wall = load("regressions/wall_tangent_contact");
  LONGS_EQUAL(2, static_cast<long>(wall.obstacles.size()));
  const sim::Scenario thrown = load("regressions/sphere_at_stopped_arm");
  LONGS_EQUAL(1, static_cast<long>(thrown.obstacles.size()));
  CHECK(thrown.params.max_joint_speed < 1e-5);
  const sim::Scenario exported = load("regressions/wall_stall_way_round");
  LONGS_EQUAL(1, static_cast<long>(exported.obstacles.size()));
  CHECK(exported.route.enabled);
}
