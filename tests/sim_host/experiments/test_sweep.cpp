// The sweep: every family generates valid scenes (and none a mover through the fixed shoulder);
// threads, shards and merging give the same results as one unsharded single-threaded run; exported
// scenes reproduce their runs.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "ivpf/parameters.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "sim/experiments/sweep.hpp"
#include "sim/experiments/sweep_run.hpp"
#include "sim/report/result_json.hpp"
#include "sim/scenario_writer.hpp"
#include "sim/sitl/scene_checks.hpp"
#include "sim/sitl/simulation.hpp"
#include "result_text.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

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

std::string temp_dir(const char* name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / (std::string("ivpf_sweep_test_") + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

// A small sweep: one scene per family, short runs, the field layer, IVPF only.
sim::experiments::SweepConfig small_sweep(int threads) {
  sim::experiments::SweepConfig c;
  c.seed = 5;
  c.n = sim::experiments::kSweepFamilies;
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
  for (int i = 0; i < sim::experiments::kSweepFamilies; ++i) {
    passed(sim::parse_scenario(sim::scenario_yaml(sim::experiments::make_sweep_scene(1, i).scenario), "t.yaml", s), err);
  }
  (void)std::filesystem::temp_directory_path();
  return true;
}();

// Checks scene `index` of `seed`: valid, no obstacle within the start clearance of the arm, the
// target in reach and outside every obstacle, obstacle speeds as the family says. Returns the
// number of redraws it took.
int check_family_scene(unsigned seed, int index) {
  const double reach = sim::sitl::arm_reach_m(kinematics::j2n6s200());
  const sim::experiments::SweepScene scene = sim::experiments::make_sweep_scene(seed, index);
  const sim::Scenario& s = scene.scenario;
  const std::string where = s.name + " seed " + std::to_string(seed);
  CHECK_TEXT(scene.valid, (where + ": " + scene.invalid_reason).c_str());
  LONGS_EQUAL(index % sim::experiments::kSweepFamilies, static_cast<int>(scene.family));
  CHECK_TEXT(sim::sitl::start_overlaps(s, sim::experiments::kSweepStartClearance).empty(), where.c_str());
  CHECK_TEXT(sim::sitl::target_distance_from_shoulder(s) <= reach, where.c_str());
  CHECK_TEXT(sim::sitl::obstacles_containing_target(s).empty(), where.c_str());
  // Every scene has an obstacle, but the table scenes, whose table is the mounting plane.
  CHECK_TEXT(!s.obstacles.empty() || scene.family == sim::experiments::SweepFamily::kTableTarget, where.c_str());
  CHECK_TEXT(kinematics::within_limits(kinematics::j2n6s200(), s.start_q), where.c_str());
  for (const sim::ScenarioObstacle& o : s.obstacles) {
    const double v = sim::obstacle_velocity_at(o, 0.0).norm();
    // Every obstacle stays within 2.5 m of the base (the firmware's workspace is 3 m).
    CHECK_TEXT(sim::obstacle_position_at(o, 1e3).norm() < 2.5, where.c_str());
    if (!sim::experiments::sweep_family_moving(scene.family)) {
      CHECK_TEXT(v == 0.0 && o.waypoints.empty(), where.c_str());
    } else if (scene.family == sim::experiments::SweepFamily::kFastObstacle) {
      CHECK_TEXT(v >= 0.6 && v <= 1.2, where.c_str());
    } else {
      CHECK_TEXT(v >= 0.05 && v < 0.3, where.c_str());
    }
  }
  if (scene.family == sim::experiments::SweepFamily::kTableTarget) {
    // The table is the cell's mounting plane, not an obstacle.
    CHECK_TEXT(s.cell.mounting_plane && s.cell.plane_z == 0.0, where.c_str());
    for (const sim::ScenarioObstacle& o : s.obstacles) CHECK_TEXT(o.name != "table", where.c_str());
    CHECK_TEXT(s.target.position.z() >= 0.04 && s.target.position.z() <= 0.12, where.c_str());
  }
  if (scene.family == sim::experiments::SweepFamily::kRandomStart) {
    CHECK_TEXT(s.start_q != parse(kHomeScene).start_q, where.c_str());
  }
  return scene.attempts - 1;
}

}  // namespace

// The generator: deterministic for a seed, families as specified, and the distribution's ranks.
TEST_GROUP(Sweep){};

TEST(Sweep, GeneratorIsDeterministicForASeed) {
  for (int i = 0; i < 12; ++i) {
    const sim::Scenario a = sim::experiments::make_sweep_scenario(42, i);
    const sim::Scenario b = sim::experiments::make_sweep_scenario(42, i);
    STRCMP_EQUAL(a.name.c_str(), b.name.c_str());
    CHECK(a.target.position == b.target.position);
    LONGS_EQUAL(static_cast<long>(a.obstacles.size()), static_cast<long>(b.obstacles.size()));
    for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
      CHECK(a.obstacles[k].position == b.obstacles[k].position);
      CHECK(a.obstacles[k].velocity == b.obstacles[k].velocity);
      LONGS_EQUAL(static_cast<long>(a.obstacles[k].waypoints.size()), static_cast<long>(b.obstacles[k].waypoints.size()));
      DOUBLES_EQUAL(a.obstacles[k].radius, b.obstacles[k].radius, 0.0);
    }
  }
  // Another seed gives other scenarios.
  CHECK(sim::experiments::make_sweep_scenario(42, 0).target.position !=
        sim::experiments::make_sweep_scenario(43, 0).target.position);
}

TEST(Sweep, FamiliesMatchTheSpecification) {
  for (int i = 0; i < 33; ++i) {
    const sim::Scenario s = sim::experiments::make_sweep_scenario(7, i);
    switch (sim::experiments::sweep_family(i)) {
      case sim::experiments::SweepFamily::kApproachingSphere: {
        LONGS_EQUAL(1, static_cast<long>(s.obstacles.size()));
        const double v = sim::obstacle_velocity_at(s.obstacles[0], 0.0).norm();
        CHECK(v >= 0.05 - 1e-12 && v <= 0.3 + 1e-12);
        break;
      }
      case sim::experiments::SweepFamily::kWall:
        LONGS_EQUAL(1, static_cast<long>(s.obstacles.size()));
        CHECK(s.obstacles[0].type == hal::ObstacleShape::kBox);
        break;
      case sim::experiments::SweepFamily::kClutter:
        CHECK(s.obstacles.size() >= 1 && s.obstacles.size() <= 8);
        for (const sim::ScenarioObstacle& o : s.obstacles) {
          CHECK(o.velocity.isZero());
          CHECK(o.type == hal::ObstacleShape::kSphere);
        }
        break;
      case sim::experiments::SweepFamily::kWallBehind:
        CHECK(s.obstacles.size() >= 2 && s.obstacles.size() <= 3);
        STRCMP_EQUAL("wall", s.obstacles[0].name.c_str());
        break;
      case sim::experiments::SweepFamily::kSeveralMovers:
        CHECK(s.obstacles.size() >= 2 && s.obstacles.size() <= 4);
        for (const sim::ScenarioObstacle& o : s.obstacles) {
          CHECK(sim::obstacle_velocity_at(o, 0.0).norm() > 0.0);
        }
        break;
      case sim::experiments::SweepFamily::kTableTarget:
        CHECK(s.obstacles.size() <= 2);  // 0-2 blocks; the table is the mounting plane
        break;
      default:
        CHECK(!s.obstacles.empty());
        break;
    }
  }
}

TEST(Sweep, DistributionUsesNearestRankAndSkipsNonFinite) {
  const sim::experiments::Distribution d =
      sim::experiments::distribution({5.0, 1.0, 3.0, 2.0, 4.0, 6.0, 7.0, 8.0, 9.0, 10.0, 1.0 / 0.0});
  LONGS_EQUAL(10, d.count);
  DOUBLES_EQUAL(1.0, d.min, 0.0);
  DOUBLES_EQUAL(5.0, d.median, 0.0);
  DOUBLES_EQUAL(9.0, d.p90, 0.0);
  DOUBLES_EQUAL(10.0, d.max, 0.0);
  LONGS_EQUAL(0, sim::experiments::distribution({}).count);
}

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
    for (int f = 0; f < sim::experiments::kSweepFamilies; ++f) {
      check_family_scene(seed, static_cast<int>(seed % 7) * sim::experiments::kSweepFamilies + f);
    }
  }
}

TEST(SweepFamilies, SceneIsTheSameWhateverTheRunAround) {
  CHECK(g_warm);
  const sim::experiments::SweepScene a = sim::experiments::make_sweep_scene(9, 40);
  const sim::experiments::SweepScene b = sim::experiments::make_sweep_scene(9, 40);
  STRCMP_EQUAL(sim::scenario_yaml(a.scenario).c_str(), sim::scenario_yaml(b.scenario).c_str());
  CHECK(sim::scenario_yaml(a.scenario) != sim::scenario_yaml(sim::experiments::make_sweep_scene(10, 40).scenario));
  CHECK(a.family == sim::experiments::SweepFamily::kSeveralMovers);  // 40 % 11 == 7
  CHECK(sim::experiments::sweep_family(40) == sim::experiments::SweepFamily::kSeveralMovers);
}

// No sweep scene keeps a mover through the shoulder column (the one body no joint moves).
TEST(SweepFamilies, NoSceneKeepsAMoverThroughTheFixedShoulder) {
  std::string why;
  for (int index = 0; index < 60; ++index) {
    const sim::experiments::SweepScene scene = sim::experiments::make_sweep_scene(11, index);
    if (!scene.valid) continue;
    why.clear();
    CHECK_FALSE_TEXT(sim::sitl::mover_hits_fixed_body(scene.scenario, 0.0, 0.005, why), why.c_str());
  }
}

TEST_GROUP(SweepRun) {
  void setup() override { MemoryLeakWarningPlugin::turnOnThreadSafeNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::turnOnDefaultNotThreadSafeNewDeleteOverloads(); }
};

// Given the same sweep on 1 and on 3 threads, the records (as JSON) are byte-identical, with the
// field alone and with the firmware's full cycle.
TEST(SweepRun, ThreadsGiveTheResultsOfOneThread) {
  for (sim::Layers layers : {sim::Layers::kField, sim::Layers::kFull}) {
    sim::experiments::SweepConfig c1 = small_sweep(1);
    sim::experiments::SweepConfig c3 = small_sweep(3);
    c1.layers = c3.layers = layers;
    const std::vector<sim::experiments::SweepRecord> one = sim::experiments::run_sweep(c1, nullptr);
    const std::vector<sim::experiments::SweepRecord> three = sim::experiments::run_sweep(c3, nullptr);
    LONGS_EQUAL(sim::experiments::kSweepFamilies, static_cast<long>(one.size()));
    for (std::size_t i = 0; i < one.size(); ++i) {
      LONGS_EQUAL(static_cast<long>(i), one[i].index);
      CHECK(one[i].result.metrics.path_length_m > 0.0);  // the runs did move the arm
    }
    STRCMP_EQUAL(sim::experiments::sweep_to_json(c1, one).dump().c_str(), sim::experiments::sweep_to_json(c3, three).dump().c_str());
  }
}

// Given three shards written to JSON and read back, merging them gives the unsharded run's JSON
// and table; a missing shard or a shard given twice is refused.
TEST(SweepRun, MergedShardsEqualTheUnshardedRun) {
  const sim::experiments::SweepConfig whole = small_sweep(2);
  const std::vector<sim::experiments::SweepRecord> all = sim::experiments::run_sweep(whole, nullptr);
  std::vector<sim::experiments::SweepConfig> configs;
  std::vector<std::vector<sim::experiments::SweepRecord>> parts;
  for (int i = 0; i < 3; ++i) {
    sim::experiments::SweepConfig c = whole;
    c.shard_index = i;
    c.shard_count = 3;
    const std::vector<sim::experiments::SweepRecord> part = sim::experiments::run_sweep(c, nullptr);
    for (const sim::experiments::SweepRecord& r : part) LONGS_EQUAL(i, r.index % 3);
    const std::string text = sim::experiments::sweep_to_json(c, part).dump();
    sim::experiments::SweepConfig back;
    std::vector<sim::experiments::SweepRecord> records;
    std::string err;
    CHECK_TEXT(passed(sim::experiments::sweep_from_json(nlohmann::json::parse(text), back, records), err), err.c_str());
    LONGS_EQUAL(3, back.shard_count);
    configs.push_back(back);
    parts.push_back(records);
  }
  sim::experiments::SweepConfig merged;
  std::vector<sim::experiments::SweepRecord> records;
  std::string err;
  // Shards in any order.
  std::swap(configs[0], configs[2]);
  std::swap(parts[0], parts[2]);
  CHECK_TEXT(passed(sim::experiments::merge_sweeps(configs, parts, merged, records), err), err.c_str());
  STRCMP_EQUAL(sim::experiments::sweep_to_json(whole, all).dump().c_str(), sim::experiments::sweep_to_json(merged, records).dump().c_str());
  STRCMP_EQUAL(sim::experiments::sweep_table(whole, all).c_str(), sim::experiments::sweep_table(merged, records).c_str());
  CHECK(contains(sim::experiments::sweep_table(merged, records), "rotated_boxes"));

  CHECK_FALSE(passed(sim::experiments::merge_sweeps({configs[0], configs[1]}, {parts[0], parts[1]}, merged, records), err));
  CHECK_TEXT(contains(err, "missing"), err.c_str());
  CHECK_FALSE(passed(sim::experiments::merge_sweeps({configs[0], configs[0], configs[1], configs[2]},
                                {parts[0], parts[0], parts[1], parts[2]}, merged, records), err));
  CHECK_TEXT(contains(err, "is in files"), err.c_str());
  sim::experiments::SweepConfig other = configs[1];
  other.seed = 6;
  CHECK_FALSE(
      passed(sim::experiments::merge_sweeps({configs[0], other, configs[2]}, {parts[0], parts[1], parts[2]}, merged, records), err));
  CHECK_TEXT(contains(err, "another sweep"), err.c_str());
}

// Given --set overrides, every scene gets them (a field speed cap changes the peak joint speed),
// the JSON keeps them through a round trip, a merge refuses shards run with other settings, and an
// unknown name or an invalid value is refused naming it.
TEST(SweepRun, SetOverridesReachEverySceneAndTheJson) {
  sim::experiments::SweepConfig c = small_sweep(1);
  c.layers = sim::Layers::kField;
  c.sets = {{"max_joint_speed_deg", 10.0}, {"route.stall_time_s", 0.7}};
  std::string err;
  CHECK_TEXT(passed(sim::experiments::validate_sweep_config(c), err), err.c_str());
  for (int i = 0; i < sim::experiments::kSweepFamilies; ++i) {
    const sim::experiments::SweepScene scene = sim::experiments::sweep_scene(c, i);
    DOUBLES_EQUAL(10.0 * 3.14159265358979323846 / 180.0, scene.scenario.params.max_joint_speed, 1e-15);
    DOUBLES_EQUAL(0.7, scene.scenario.route.stall_time_s, 0.0);
  }
  const std::vector<sim::experiments::SweepRecord> runs = sim::experiments::run_sweep(c, nullptr);
  for (const sim::experiments::SweepRecord& r : runs) {
    CHECK(r.result.metrics.path_length_m > 0.0);
    CHECK(r.result.metrics.peak_joint_speed <= 10.0 * 3.14159265358979323846 / 180.0 + 1e-9);
  }
  const std::string text = sim::experiments::sweep_to_json(c, runs).dump();
  sim::experiments::SweepConfig back;
  std::vector<sim::experiments::SweepRecord> records;
  CHECK_TEXT(passed(sim::experiments::sweep_from_json(nlohmann::json::parse(text), back, records), err), err.c_str());
  CHECK(back.sets == c.sets);
  STRCMP_EQUAL(text.c_str(), sim::experiments::sweep_to_json(back, records).dump().c_str());
  CHECK_TEXT(contains(sim::experiments::sweep_table(back, records), "route.stall_time_s=0.7"), "the table names the overrides");

  sim::experiments::SweepConfig other = back;
  other.sets.pop_back();
  sim::experiments::SweepConfig merged;
  CHECK_FALSE(passed(sim::experiments::merge_sweeps({back, other}, {records, records}, merged, records), err));
  CHECK_TEXT(contains(err, "another sweep"), err.c_str());

  c.sets = {{"no_such_gain", 1.0}};
  CHECK_FALSE(passed(sim::experiments::validate_sweep_config(c), err));
  CHECK_TEXT(contains(err, "no_such_gain"), err.c_str());
  c.sets = {{"route.stall_time_s", -1.0}};
  CHECK_FALSE(passed(sim::experiments::validate_sweep_config(c), err));
  CHECK_TEXT(contains(err, "stall_time_s"), err.c_str());
}

// Given every family's scene exported and loaded back, the runs' metrics are identical.
TEST(SweepRun, ExportedScenesReproduceTheirRuns) {
  const std::string dir = temp_dir("export");
  const sim::experiments::SweepConfig c = small_sweep(1);
  for (int i = 0; i < c.n; ++i) {
    const sim::Scenario s = sim::experiments::sweep_scene(c, i).scenario;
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
    sim::sitl::RunOptions o;
    o.record = false;
    o.layers = sim::Layers::kField;
    for (sim::Planner p : {sim::Planner::kIvpf, sim::Planner::kVpf}) {
      const std::string a = sim::report::to_json(sim::sitl::run(s, p, o)).dump();
      std::string b = sim::report::to_json(sim::sitl::run(back, p, o)).dump();
      STRCMP_EQUAL(a.c_str(), b.c_str());
    }
  }
  // Parameters that differ from the named set survive too (the VPF set separately).
  sim::Scenario s = sim::experiments::sweep_scene(c, 1).scenario;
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

// Given an imperfect sensor (15 Hz, 100 ms, 5 mm sigma, 5 % of the lists lost) on every scene of
// the static families (wall, clutter, wall behind, between, rotated boxes, table), with every
// layer: no static contact, and each scene draws its own sensor errors, the same on every run.
TEST(SweepRun, GivenAnImperfectSensorThenStaticScenesGiveNoStaticContact) {
  sim::experiments::SweepConfig c;
  c.seed = 11;
  c.n = 12;
  c.planners = {sim::Planner::kIvpf};
  c.layers = sim::Layers::kFull;
  c.threads = 2;
  c.families = {sim::experiments::SweepFamily::kWall,        sim::experiments::SweepFamily::kClutter,
                sim::experiments::SweepFamily::kWallBehind,  sim::experiments::SweepFamily::kBetween,
                sim::experiments::SweepFamily::kRotatedBoxes, sim::experiments::SweepFamily::kTableTarget};
  c.sets = {{"simulation.sensor_rate", 15.0},
            {"simulation.sensor_latency", 0.1},
            {"simulation.sensor_noise", 0.005},
            {"simulation.sensor_dropout", 0.05}};
  std::string err;
  CHECK_TEXT(passed(sim::experiments::validate_sweep_config(c), err), err.c_str());
  const sim::experiments::SweepScene a = sim::experiments::sweep_scene(c, 0);
  const sim::experiments::SweepScene b = sim::experiments::sweep_scene(c, 1);
  DOUBLES_EQUAL(15.0, a.scenario.sensor_rate, 0.0);
  CHECK(a.scenario.sensor_seed != b.scenario.sensor_seed);
  const std::vector<sim::experiments::SweepRecord> runs = sim::experiments::run_sweep(c, nullptr);
  int moved = 0;
  for (const sim::experiments::SweepRecord& r : runs) {
    if (!r.valid) continue;
    LONGS_EQUAL_TEXT(0, r.result.metrics.contacts_static, sim::experiments::to_string(r.family));
    LONGS_EQUAL(0, r.result.metrics.layer_counts.faults);
    moved += r.result.metrics.path_length_m > 0.05 ? 1 : 0;
  }
  CHECK(moved >= 10);
  const std::vector<sim::experiments::SweepRecord> again = sim::experiments::run_sweep(c, nullptr);
  STRCMP_EQUAL(sim::experiments::sweep_to_json(c, runs).dump().c_str(), sim::experiments::sweep_to_json(c, again).dump().c_str());
  // Out of range: refused naming the key.
  c.sets.emplace_back("simulation.sensor_dropout", 1.5);
  CHECK_FALSE(passed(sim::experiments::validate_sweep_config(c), err));
  CHECK_TEXT(contains(err, "simulation.sensor_dropout: must be in [0, 0.9]"), err.c_str());
}
