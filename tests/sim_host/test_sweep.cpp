// The sweep of issue 11: every family generates valid scenes; threads, shards and merging give
// the same results as one unsharded single-threaded run; exported scenes reproduce their runs;
// bad starts are rejected and unreachable targets warned about; results survive JSON.
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "ivpf/parameters.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "sim/result_json.hpp"
#include "sim/scenario_writer.hpp"
#include "sim/scene_checks.hpp"
#include "sim/simulation.hpp"
#include "sim/sweep.hpp"
#include "sim/sweep_run.hpp"
#include "result_text.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

#ifndef IVPF_SIM_BINARY
#error "IVPF_SIM_BINARY must name the ivpf-sim executable"
#endif

namespace {

bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

const char* const kHomeScene = R"(name: t
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
target:
  position: [0.45, 0.0, 0.4]
obstacles:
  - name: A
    type: sphere
    position: [0.45, 0.2, 0.4]
    radius: 0.05
)";

sim::Scenario parse(const std::string& text) {
  sim::Scenario s;
  std::string err;
  CHECK_TEXT(passed(sim::parse_scenario(text, "t.yaml", s), err), err.c_str());
  return s;
}

// The midpoint of the upper arm (link 2) at the scene's start.
sim::Vec3 upper_arm_midpoint(const sim::Scenario& s) {
  kinematics::Data kin;
  kinematics::forward_kinematics(kinematics::j2n6s200(s.hand), s.start_q, kin);
  return 0.5 * (kin.frames[1].translation() + kin.frames[2].translation());
}

struct Run {
  int status;
  std::string out;
};

Run run_sim(const std::string& args) {
  const std::string cmd = std::string("'") + IVPF_SIM_BINARY + "' " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return {-1, ""};
  std::string out;
  char buf[512];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string temp_dir(const char* name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / (std::string("ivpf_sweep_test_") + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

// A small sweep: one scene per family, short runs, the field layer, IVPF only.
sim::SweepConfig small_sweep(int threads) {
  sim::SweepConfig c;
  c.seed = 5;
  c.n = sim::kSweepFamilies;
  c.planners = {sim::Planner::kIvpf};
  c.layers = sim::Layers::kField;
  c.duration = 1.0;
  c.threads = threads;
  return c;
}

// yaml-cpp, the scene generator and the filesystem allocate some statics lazily; exercise them
// once before CppUTest's per-test leak detector starts counting.
const bool g_warm = [] {
  sim::Scenario s;
  std::string err;
  passed(sim::parse_scenario(kHomeScene, "t.yaml", s), err);
  passed(sim::parse_scenario("name: [", "t.yaml", s), err);
  for (int i = 0; i < sim::kSweepFamilies; ++i) {
    passed(sim::parse_scenario(sim::scenario_yaml(sim::make_sweep_scene(1, i).scenario), "t.yaml", s), err);
  }
  (void)std::filesystem::temp_directory_path();
  return true;
}();

// Checks scene `index` of `seed`: valid, no obstacle within the start clearance of the arm, the
// target in reach and outside every obstacle, obstacle speeds as the family says. Returns the
// number of redraws it took.
int check_family_scene(unsigned seed, int index) {
  const double reach = sim::arm_reach_m(kinematics::j2n6s200());
  const sim::SweepScene scene = sim::make_sweep_scene(seed, index);
  const sim::Scenario& s = scene.scenario;
  const std::string where = s.name + " seed " + std::to_string(seed);
  CHECK_TEXT(scene.valid, (where + ": " + scene.invalid_reason).c_str());
  LONGS_EQUAL(index % sim::kSweepFamilies, static_cast<int>(scene.family));
  CHECK_TEXT(sim::start_overlaps(s, sim::kSweepStartClearance).empty(), where.c_str());
  CHECK_TEXT(sim::target_distance_from_shoulder(s) <= reach, where.c_str());
  CHECK_TEXT(sim::obstacles_containing_target(s).empty(), where.c_str());
  CHECK_TEXT(!s.obstacles.empty(), where.c_str());
  CHECK_TEXT(kinematics::within_limits(kinematics::j2n6s200(), s.start_q), where.c_str());
  for (const sim::ScenarioObstacle& o : s.obstacles) {
    const double v = sim::obstacle_velocity_at(o, 0.0).norm();
    // Every obstacle stays within 2.5 m of the base (the firmware's workspace is 3 m).
    CHECK_TEXT(sim::obstacle_position_at(o, 1e3).norm() < 2.5, where.c_str());
    if (!sim::sweep_family_moving(scene.family)) {
      CHECK_TEXT(v == 0.0 && o.waypoints.empty(), where.c_str());
    } else if (scene.family == sim::SweepFamily::kFastObstacle) {
      CHECK_TEXT(v >= 0.6 && v <= 1.2, where.c_str());
    } else {
      CHECK_TEXT(v >= 0.05 && v < 0.3, where.c_str());
    }
  }
  if (scene.family == sim::SweepFamily::kTableTarget) {
    STRCMP_EQUAL("table", s.obstacles[0].name.c_str());
    CHECK_TEXT(s.target.position.z() >= 0.04 && s.target.position.z() <= 0.12, where.c_str());
  }
  if (scene.family == sim::SweepFamily::kRandomStart) {
    CHECK_TEXT(s.start_q != parse(kHomeScene).start_q, where.c_str());
  }
  return scene.attempts - 1;
}

}  // namespace

TEST_GROUP(SweepFamilies){};

// 110 seeds, the families in turn (10 scenes of each family).
TEST(SweepFamilies, EveryFamilyGeneratesValidScenes) {
  int redraws = 0;
  for (unsigned seed = 1; seed <= 110; ++seed) {
    redraws += check_family_scene(seed, static_cast<int>(seed) + 7);
  }
  // The checks do reject draws (the generator is not trivially valid).
  CHECK(redraws > 0);
}

// Every family for each of 200 seeds (2200 scenes, about a minute: ctest label slow).
TEST_GROUP(SweepFamiliesSlow){};

TEST(SweepFamiliesSlow, EveryFamilyGeneratesValidScenesFor200Seeds) {
  for (unsigned seed = 1; seed <= 200; ++seed) {
    for (int f = 0; f < sim::kSweepFamilies; ++f) {
      check_family_scene(seed, static_cast<int>(seed % 7) * sim::kSweepFamilies + f);
    }
  }
}

TEST(SweepFamilies, SceneIsTheSameWhateverTheRunAround) {
  CHECK(g_warm);
  const sim::SweepScene a = sim::make_sweep_scene(9, 40);
  const sim::SweepScene b = sim::make_sweep_scene(9, 40);
  STRCMP_EQUAL(sim::scenario_yaml(a.scenario).c_str(), sim::scenario_yaml(b.scenario).c_str());
  CHECK(sim::scenario_yaml(a.scenario) != sim::scenario_yaml(sim::make_sweep_scene(10, 40).scenario));
  CHECK(a.family == sim::SweepFamily::kSeveralMovers);  // 40 % 11 == 7
  CHECK(sim::sweep_family(40) == sim::SweepFamily::kSeveralMovers);
}

TEST_GROUP(SweepRun) {
  void setup() override { MemoryLeakWarningPlugin::turnOnThreadSafeNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::turnOnDefaultNotThreadSafeNewDeleteOverloads(); }
};

// Given the same sweep on 1 and on 3 threads, the records (as JSON) are byte-identical, with the
// field alone and with the firmware's full cycle.
TEST(SweepRun, ThreadsGiveTheResultsOfOneThread) {
  for (sim::Layers layers : {sim::Layers::kField, sim::Layers::kFull}) {
    sim::SweepConfig c1 = small_sweep(1);
    sim::SweepConfig c3 = small_sweep(3);
    c1.layers = c3.layers = layers;
    const std::vector<sim::SweepRecord> one = sim::run_sweep(c1, nullptr);
    const std::vector<sim::SweepRecord> three = sim::run_sweep(c3, nullptr);
    LONGS_EQUAL(sim::kSweepFamilies, static_cast<long>(one.size()));
    for (std::size_t i = 0; i < one.size(); ++i) {
      LONGS_EQUAL(static_cast<long>(i), one[i].index);
      CHECK(one[i].result.metrics.path_length_m > 0.0);  // the runs did move the arm
    }
    STRCMP_EQUAL(sim::sweep_to_json(c1, one).dump().c_str(), sim::sweep_to_json(c3, three).dump().c_str());
  }
}

// Given three shards written to JSON and read back, merging them gives the unsharded run's JSON
// and table; a missing shard or a shard given twice is refused.
TEST(SweepRun, MergedShardsEqualTheUnshardedRun) {
  const sim::SweepConfig whole = small_sweep(2);
  const std::vector<sim::SweepRecord> all = sim::run_sweep(whole, nullptr);
  std::vector<sim::SweepConfig> configs;
  std::vector<std::vector<sim::SweepRecord>> parts;
  for (int i = 0; i < 3; ++i) {
    sim::SweepConfig c = whole;
    c.shard_index = i;
    c.shard_count = 3;
    const std::vector<sim::SweepRecord> part = sim::run_sweep(c, nullptr);
    for (const sim::SweepRecord& r : part) LONGS_EQUAL(i, r.index % 3);
    const std::string text = sim::sweep_to_json(c, part).dump();
    sim::SweepConfig back;
    std::vector<sim::SweepRecord> records;
    std::string err;
    CHECK_TEXT(passed(sim::sweep_from_json(nlohmann::json::parse(text), back, records), err), err.c_str());
    LONGS_EQUAL(3, back.shard_count);
    configs.push_back(back);
    parts.push_back(records);
  }
  sim::SweepConfig merged;
  std::vector<sim::SweepRecord> records;
  std::string err;
  // Shards in any order.
  std::swap(configs[0], configs[2]);
  std::swap(parts[0], parts[2]);
  CHECK_TEXT(passed(sim::merge_sweeps(configs, parts, merged, records), err), err.c_str());
  STRCMP_EQUAL(sim::sweep_to_json(whole, all).dump().c_str(), sim::sweep_to_json(merged, records).dump().c_str());
  STRCMP_EQUAL(sim::sweep_table(whole, all).c_str(), sim::sweep_table(merged, records).c_str());
  CHECK(contains(sim::sweep_table(merged, records), "rotated_boxes"));

  CHECK_FALSE(passed(sim::merge_sweeps({configs[0], configs[1]}, {parts[0], parts[1]}, merged, records), err));
  CHECK_TEXT(contains(err, "missing"), err.c_str());
  CHECK_FALSE(passed(sim::merge_sweeps({configs[0], configs[0], configs[1], configs[2]},
                                {parts[0], parts[0], parts[1], parts[2]}, merged, records), err));
  CHECK_TEXT(contains(err, "is in files"), err.c_str());
  sim::SweepConfig other = configs[1];
  other.seed = 6;
  CHECK_FALSE(
      passed(sim::merge_sweeps({configs[0], other, configs[2]}, {parts[0], parts[1], parts[2]}, merged, records), err));
  CHECK_TEXT(contains(err, "another sweep"), err.c_str());
}

// Given --set overrides, every scene gets them (a field speed cap changes the peak joint speed),
// the JSON keeps them through a round trip, a merge refuses shards run with other settings, and an
// unknown name or an invalid value is refused naming it.
TEST(SweepRun, SetOverridesReachEverySceneAndTheJson) {
  sim::SweepConfig c = small_sweep(1);
  c.layers = sim::Layers::kField;
  c.sets = {{"max_joint_speed_deg", 10.0}, {"route.stall_time_s", 0.7}};
  std::string err;
  CHECK_TEXT(passed(sim::validate_sweep_config(c), err), err.c_str());
  for (int i = 0; i < sim::kSweepFamilies; ++i) {
    const sim::SweepScene scene = sim::sweep_scene(c, i);
    DOUBLES_EQUAL(10.0 * 3.14159265358979323846 / 180.0, scene.scenario.params.max_joint_speed, 1e-15);
    DOUBLES_EQUAL(0.7, scene.scenario.route.stall_time_s, 0.0);
  }
  const std::vector<sim::SweepRecord> runs = sim::run_sweep(c, nullptr);
  for (const sim::SweepRecord& r : runs) {
    CHECK(r.result.metrics.path_length_m > 0.0);
    CHECK(r.result.metrics.peak_joint_speed <= 10.0 * 3.14159265358979323846 / 180.0 + 1e-9);
  }
  const std::string text = sim::sweep_to_json(c, runs).dump();
  sim::SweepConfig back;
  std::vector<sim::SweepRecord> records;
  CHECK_TEXT(passed(sim::sweep_from_json(nlohmann::json::parse(text), back, records), err), err.c_str());
  CHECK(back.sets == c.sets);
  STRCMP_EQUAL(text.c_str(), sim::sweep_to_json(back, records).dump().c_str());
  CHECK_TEXT(contains(sim::sweep_table(back, records), "route.stall_time_s=0.7"), "the table names the overrides");

  sim::SweepConfig other = back;
  other.sets.pop_back();
  sim::SweepConfig merged;
  CHECK_FALSE(passed(sim::merge_sweeps({back, other}, {records, records}, merged, records), err));
  CHECK_TEXT(contains(err, "another sweep"), err.c_str());

  c.sets = {{"no_such_gain", 1.0}};
  CHECK_FALSE(passed(sim::validate_sweep_config(c), err));
  CHECK_TEXT(contains(err, "no_such_gain"), err.c_str());
  c.sets = {{"route.stall_time_s", -1.0}};
  CHECK_FALSE(passed(sim::validate_sweep_config(c), err));
  CHECK_TEXT(contains(err, "stall_time_s"), err.c_str());
}

// Given every family's scene exported and loaded back, the runs' metrics are identical.
TEST(SweepRun, ExportedScenesReproduceTheirRuns) {
  const std::string dir = temp_dir("export");
  const sim::SweepConfig c = small_sweep(1);
  for (int i = 0; i < c.n; ++i) {
    const sim::Scenario s = sim::sweep_scene(c, i).scenario;
    const std::string path = dir + "/" + s.name + ".yaml";
    std::string err;
    CHECK_TEXT(passed(sim::write_scenario(s, path), err), err.c_str());
    sim::Scenario back;
    CHECK_TEXT(passed(sim::load_scenario(path, back), err), err.c_str());
    CHECK(back.start_q == s.start_q);
    CHECK(back.target.position == s.target.position);
    LONGS_EQUAL(static_cast<long>(s.obstacles.size()), static_cast<long>(back.obstacles.size()));
    for (std::size_t k = 0; k < s.obstacles.size(); ++k) {
      CHECK(back.obstacles[k].orientation.coeffs() == s.obstacles[k].orientation.coeffs());
      CHECK(back.obstacles[k].velocity == s.obstacles[k].velocity);
    }
    sim::RunOptions o;
    o.record = false;
    o.layers = sim::Layers::kField;
    for (sim::Planner p : {sim::Planner::kIvpf, sim::Planner::kVpf}) {
      const std::string a = sim::to_json(sim::run(s, p, o)).dump();
      std::string b = sim::to_json(sim::run(back, p, o)).dump();
      STRCMP_EQUAL(a.c_str(), b.c_str());
    }
  }
  // Parameters that differ from the named set survive too (the VPF set separately).
  sim::Scenario s = sim::sweep_scene(c, 1).scenario;
  s.params.k = 1.25e-8;
  s.params.max_joint_speed = 0.3;
  s.params.tangential = false;
  s.vpf_params.k = 3e-6;
  sim::Scenario back;
  std::string err;
  CHECK_TEXT(passed(sim::parse_scenario(sim::scenario_yaml(s), "x.yaml", back), err), err.c_str());
  DOUBLES_EQUAL(1.25e-8, back.params.k, 0.0);
  DOUBLES_EQUAL(0.3, back.params.max_joint_speed, 0.0);
  CHECK_FALSE(back.params.tangential);
  DOUBLES_EQUAL(3e-6, back.vpf_params.k, 0.0);
  DOUBLES_EQUAL(0.0, back.vpf_params.max_joint_speed, 0.0);  // the VPF set's own (0), not the shared override
  for (const char* const* n = ivpf::parameter_names(); *n != nullptr; ++n) {
    double a = 0.0;
    double b = 0.0;
    ivpf::get_parameter(s.params, *n, a);
    ivpf::get_parameter(back.params, *n, b);
    CHECK_TEXT(a == b, *n);
    ivpf::get_parameter(s.vpf_params, *n, a);
    ivpf::get_parameter(back.vpf_params, *n, b);
    CHECK_TEXT(a == b, *n);
  }
  std::filesystem::remove_all(dir);
}

TEST_GROUP(SceneChecks){};

// Given a sphere on the upper arm at t = 0, the start is rejected naming the obstacle and link 2.
TEST(SceneChecks, BadStartIsRejectedNamingObstacleAndLink) {
  sim::Scenario s = parse(kHomeScene);
  std::string err;
  CHECK_TEXT(passed(sim::check_start(s), err), err.c_str());
  s.obstacles[0].name = "crate";
  s.obstacles[0].position = upper_arm_midpoint(s);
  s.obstacles[0].radius = 0.01;
  CHECK_FALSE(passed(sim::check_start(s), err));
  CHECK_TEXT(contains(err, "obstacle 'crate'"), err.c_str());
  CHECK_TEXT(contains(err, "link 2 (upper_arm)"), err.c_str());
  const std::vector<sim::StartOverlap> o = sim::start_overlaps(s);
  LONGS_EQUAL(1, static_cast<long>(o.size()));
  CHECK(o[0].distance_m < -0.04);  // the sphere's 1 cm radius inside a 4.5 cm capsule
}

// `ivpf-sim run` on that scene exits with 2 and the same message.
TEST(SceneChecks, RunRefusesABadStartWithExitCode2) {
  const std::string dir = temp_dir("badstart");
  sim::Scenario s = parse(kHomeScene);
  const sim::Vec3 p = upper_arm_midpoint(s);
  char line[160];
  std::snprintf(line, sizeof line, "    position: [%.17g, %.17g, %.17g]\n", p.x(), p.y(), p.z());
  std::string text = kHomeScene;
  const std::string old_line = "    position: [0.45, 0.2, 0.4]\n";
  text.replace(text.find(old_line), old_line.size(), line);
  {
    std::ofstream f(dir + "/bad.yaml");
    f << text;
  }
  const Run r = run_sim("run " + dir + "/bad.yaml");
  LONGS_EQUAL(2, r.status);
  CHECK_TEXT(contains(r.out, "obstacle 'A' overlaps link 2 (upper_arm)"), r.out.c_str());
  std::filesystem::remove_all(dir);
}

// The shoulder capsule (on the joint-1 axis) is the one body no joint moves, for both hands; a
// sphere sent through it is found (naming it and the time), one passing 10 cm beside it is not,
// and the sweep never keeps such a scene.
TEST(SceneChecks, MoverThroughTheFixedShoulderIsFound) {
  for (const kinematics::HandModel hand : {kinematics::HandModel::kFine, kinematics::HandModel::kCoarse}) {
    const kinematics::Model robot = kinematics::j2n6s200(hand);
    const std::vector<int> fixed = sim::fixed_bodies(robot);
    LONGS_EQUAL(1, static_cast<long>(fixed.size()));
    STRCMP_EQUAL("shoulder", robot.bodies[static_cast<std::size_t>(fixed[0])].name);
  }
  sim::Scenario s = parse(kHomeScene);
  s.duration = 4.0;
  // From 0.6 m out along -y at 0.2 m/s: the axis (x = y = 0) at t = 3 s, at z = 0.2 m (the column
  // runs from the base's top to the shoulder point at D1 = 0.2755 m).
  s.obstacles[0].name = "ball";
  s.obstacles[0].radius = 0.03;
  s.obstacles[0].position = sim::Vec3(0.0, 0.6, 0.2);
  s.obstacles[0].waypoints = {sim::Waypoint{0.0, sim::Vec3(0.0, 0.6, 0.2)}, sim::Waypoint{6.0, sim::Vec3(0.0, -0.6, 0.2)}};
  std::string why;
  CHECK_TEXT(sim::mover_hits_fixed_body(s, 0.0, 0.005, why), "a sphere through the column");
  CHECK_TEXT(contains(why, "obstacle 'ball'") && contains(why, "shoulder (link 1)"), why.c_str());
  // First touch when |y| = 0.045 + 0.03: t = (0.6 - 0.075) / 0.2 = 2.625 s.
  CHECK_TEXT(contains(why, "t = 2.6"), why.c_str());
  for (sim::Waypoint& w : s.obstacles[0].waypoints) w.position.x() = 0.1;
  s.obstacles[0].position.x() = 0.1;
  why.clear();
  CHECK_FALSE_TEXT(sim::mover_hits_fixed_body(s, 0.0, 0.005, why), why.c_str());
  // The same sphere held still on the axis is a static obstacle (and a bad start), not a mover.
  s.obstacles[0].waypoints.clear();
  s.obstacles[0].position = sim::Vec3(0.0, 0.0, 0.2);
  CHECK_FALSE(sim::mover_hits_fixed_body(s, 0.0, 0.005, why));
  // No sweep scene keeps a mover through the column.
  for (int index = 0; index < 60; ++index) {
    const sim::SweepScene scene = sim::make_sweep_scene(11, index);
    if (!scene.valid) continue;
    why.clear();
    CHECK_FALSE_TEXT(sim::mover_hits_fixed_body(scene.scenario, 0.0, 0.005, why), why.c_str());
  }
}

// Given a target beyond the arm's reach, or inside an obstacle, `run` warns; a normal one does not.
TEST(SceneChecks, WarningsOnTargetOutOfReachAndInsideAnObstacle) {
  sim::Scenario s = parse(kHomeScene);
  CHECK(sim::target_warnings(s).empty());
  s.target.position = sim::Vec3(1.4, 0.0, 0.3);
  std::vector<std::string> w = sim::target_warnings(s);
  LONGS_EQUAL(1, static_cast<long>(w.size()));
  CHECK_TEXT(contains(w[0], "out of the arm's reach"), w[0].c_str());
  s.target.position = s.obstacles[0].position + sim::Vec3(0.0, 0.0, 0.02);
  w = sim::target_warnings(s);
  LONGS_EQUAL(1, static_cast<long>(w.size()));
  CHECK_TEXT(contains(w[0], "inside obstacle 'A'"), w[0].c_str());
  // The reach bound: the sum of the link offsets (0.958 m for the J2N6S200).
  DOUBLES_EQUAL(0.958, sim::arm_reach_m(kinematics::j2n6s200()), 0.005);

  const std::string dir = temp_dir("warn");
  std::string text = kHomeScene;
  text.replace(text.find("[0.45, 0.0, 0.4]"), 16, "[0.45, 0.2, 0.41]");
  {
    std::ofstream f(dir + "/inside.yaml");
    f << text << "simulation:\n  duration: 0.1\n";
  }
  const Run r = run_sim("run " + dir + "/inside.yaml");
  LONGS_EQUAL(0, r.status);
  CHECK_TEXT(contains(r.out, "warning: target (0.450, 0.200, 0.410) is inside obstacle 'A'"), r.out.c_str());
  std::filesystem::remove_all(dir);
}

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
  const nlohmann::json j = sim::to_json(r);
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
  CHECK_TEXT(passed(sim::from_json(nlohmann::json::parse(j.dump()), back), err), err.c_str());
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
  STRCMP_EQUAL(j.dump().c_str(), sim::to_json(back).dump().c_str());
  STRCMP_EQUAL(j.dump().c_str(), sim::metrics_json(back).c_str());

  // Not arrived, no collision: time and collision fields are null and read back as "never".
  m.arrived = false;
  m.collision = false;
  const nlohmann::json k = sim::to_json(r);
  CHECK(k["time_s"].is_null());
  CHECK(k["collision_with"].is_null());
  CHECK_TEXT(passed(sim::from_json(k, back), err), err.c_str());
  DOUBLES_EQUAL(-1.0, back.metrics.time_s, 0.0);
  DOUBLES_EQUAL(-1.0, back.metrics.collision_time_s, 0.0);
}

TEST(ResultJson, BrokenInputNamesTheField) {
  sim::RunResult r;
  nlohmann::json j = sim::to_json(r);
  j["layer_counts"]["cycles"] = "many";
  std::string err;
  CHECK_FALSE(passed(sim::from_json(j, r), err));
  STRCMP_EQUAL("layer_counts.cycles: expected an integer", err.c_str());
  j = sim::to_json(r);
  j.erase("arrived");
  CHECK_FALSE(passed(sim::from_json(j, r), err));
  STRCMP_EQUAL("arrived: missing", err.c_str());
  CHECK_FALSE(passed(sim::from_json(nlohmann::json::array(), r), err));
}
