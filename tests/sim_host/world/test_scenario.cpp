// Scenario files: the loader's errors name the file, the line and the field; named parameter
// sets, waypoint motion and the writer's override lines.
#include <cmath>
#include <numbers>
#include <string>

#include "sim/scenario_writer.hpp"
#include "result_text.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

#ifndef IVPF_SCENARIO_DIR
#error "IVPF_SCENARIO_DIR must point at scenarios/"
#endif

namespace {

const char* const kMinimal = R"(name: t
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
target:
  position: [0.45, 0.0, 0.4]
obstacles:
  - name: A
    type: sphere
    position: [0.45, 0.1, 0.4]
    radius: 0.08
)";

// yaml-cpp allocates some statics the first time it parses (flow mappings, the first error's
// message stream): take them once before CppUTest's per-test leak detector starts counting.
const bool g_warm = [] {
  sim::Scenario s;
  std::string err;
  passed(sim::parse_scenario(kMinimal, "x.yaml", s), err);
  passed(sim::parse_scenario("name: [unclosed", "x.yaml", s), err);
  passed(sim::parse_scenario(std::string(kMinimal) + "metrics: {obstacle_a: Z}\n", "x.yaml", s), err);
  return true;
}();

std::string parse_error(const std::string& text) {
  sim::Scenario s;
  std::string err;
  CHECK_FALSE_TEXT(passed(sim::parse_scenario(text, "x.yaml", s), err), "a broken file was accepted");
  return err;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  CHECK(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

sim::Scenario load(const char* name) {
  sim::Scenario s;
  std::string err;
  const std::string path = std::string(IVPF_SCENARIO_DIR) + "/" + name + ".yaml";
  CHECK_TEXT(passed(sim::load_scenario(path, s), err), err.c_str());
  return s;
}

}  // namespace

TEST_GROUP(ScenarioFile){};

TEST(ScenarioFile, MinimalFileLoadsWithDefaults) {
  CHECK(g_warm);
  sim::Scenario s;
  std::string err;
  CHECK_TEXT(passed(sim::parse_scenario(kMinimal, "x.yaml", s), err), err.c_str());
  STRCMP_EQUAL("t", s.name.c_str());
  CHECK_EQUAL(1U, s.obstacles.size());
  DOUBLES_EQUAL(0.08, s.obstacles[0].radius, 0.0);
  DOUBLES_EQUAL(250.0, s.control_rate, 0.0);
  CHECK(s.vpf_params.vpf);
  CHECK_FALSE(s.params.vpf);
}

TEST(ScenarioFile, ErrorsNameFileLineAndField) {
  STRCMP_CONTAINS("x.yaml:10: obstacles[0].radius: must be > 0",
                  parse_error(replace(kMinimal, "radius: 0.08", "radius: -1")).c_str());
  STRCMP_CONTAINS("obstacles[0].type: expected sphere, capsule or box",
                  parse_error(replace(kMinimal, "type: sphere", "type: cone")).c_str());
  STRCMP_CONTAINS("x.yaml:5: target.position: expected a list of 3 numbers",
                  parse_error(replace(kMinimal, "[0.45, 0.0, 0.4]", "[0.45, 0.0]")).c_str());
  STRCMP_CONTAINS("unknown key",
                  parse_error(replace(kMinimal, "target:", "targett: 1\ntarget:")).c_str());
  STRCMP_CONTAINS("expected a finite number",
                  parse_error(replace(kMinimal, "radius: 0.08", "radius: .nan")).c_str());
  STRCMP_CONTAINS("YAML syntax error", parse_error("name: [unclosed").c_str());
  STRCMP_CONTAINS("start configuration outside the joint limits",
                  parse_error(replace(kMinimal, "167.5", "10")).c_str());
  STRCMP_CONTAINS("planner.overrides.zetta: unknown controller parameter",
                  parse_error(std::string(kMinimal) + "planner:\n  overrides:\n    zetta: 1\n").c_str());
  STRCMP_CONTAINS("x.yaml:13: planner.overrides.theta_rob_tar_origin: expected arm_point or obstacle_point",
                  parse_error(std::string(kMinimal) +
                              "planner:\n  overrides:\n    theta_rob_tar_origin: arm\n").c_str());
  STRCMP_CONTAINS("rho_02 must be >= rho_01",
                  parse_error(std::string(kMinimal) + "planner:\n  overrides:\n    rho_02: 0.01\n").c_str());
  STRCMP_CONTAINS("metrics.obstacle_a: no obstacle named 'Z'",
                  parse_error(std::string(kMinimal) + "metrics:\n  obstacle_a: Z\n").c_str());
  STRCMP_CONTAINS("integer multiple",
                  parse_error(std::string(kMinimal) + "simulation:\n  plant_rate: 333\n").c_str());
}

TEST(ScenarioFile, ThetaRobTarOriginIsReadFromTheOverridesAndWrittenBack) {
  sim::Scenario s;
  std::string err;
  const std::string text =
      std::string(kMinimal) + "planner:\n  overrides:\n    theta_rob_tar_origin: obstacle_point\n";
  CHECK_TEXT(passed(sim::parse_scenario(text, "x.yaml", s), err), err.c_str());
  CHECK(s.params.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kObstaclePoint);
  // The writer emits it as the same override line (re-reading the whole written file here would
  // report yaml-cpp's first-use allocations as leaks; SweepRun.ExportedScenesReproduceTheirRuns
  // re-reads written files).
  STRCMP_CONTAINS("    theta_rob_tar_origin: obstacle_point\n", sim::scenario_yaml(s).c_str());
  sim::Scenario back;
  CHECK(passed(sim::parse_scenario(kMinimal, "x.yaml", back), err));
  CHECK(back.params.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kArmPoint);  // the default
}

TEST(ScenarioFile, ANamedSetReplacesTheGainsAndKeepsTheScenariosChoices) {
  sim::Scenario s = load("paper_hardware");  // max_joint_speed_deg: 15
  s.params.orientation = ivpf::OrientationMode::kFullOrientation;
  s.params.theta_rob_tar_origin = ivpf::TargetAngleOrigin::kObstaclePoint;
  s.params.rho_01 = 0.2;  // a gain: replaced
  const double vpf_k = s.vpf_params.k;
  CHECK(sim::use_parameter_set(s, "paper"));
  STRCMP_EQUAL("paper", s.parameter_set.c_str());
  DOUBLES_EQUAL(ivpf::paper().a, s.params.a, 0.0);
  DOUBLES_EQUAL(ivpf::paper().rho_01, s.params.rho_01, 0.0);
  DOUBLES_EQUAL(15.0 * std::numbers::pi / 180.0, s.params.max_joint_speed, 1e-12);
  CHECK(s.params.orientation == ivpf::OrientationMode::kFullOrientation);
  CHECK(s.params.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kObstaclePoint);
  DOUBLES_EQUAL(vpf_k, s.vpf_params.k, 0.0);  // the VPF baseline is not touched
  CHECK_FALSE(sim::use_parameter_set(s, "vpf"));
  CHECK_FALSE(sim::use_parameter_set(s, "tuned2"));
  STRCMP_EQUAL("paper", s.parameter_set.c_str());
}

TEST(ScenarioFile, MissingFileIsAClearError) {
  sim::Scenario s;
  std::string err;
  CHECK_FALSE(passed(sim::load_scenario("/nonexistent/x.yaml", s), err));
  STRCMP_CONTAINS("cannot open", err.c_str());
}

TEST(ScenarioFile, WaypointMotionIsPiecewiseLinear) {
  sim::Scenario s;
  std::string err;
  const std::string text = replace(kMinimal, "    radius: 0.08\n",
                                   "    radius: 0.08\n    waypoints:\n      - {t: 0, position: [0, 0, 0]}\n"
                                   "      - {t: 2, position: [0.2, 0, 0]}\n");
  CHECK_TEXT(passed(sim::parse_scenario(text, "x.yaml", s), err), err.c_str());
  DOUBLES_EQUAL(0.05, sim::obstacle_position_at(s.obstacles[0], 0.5).x(), 1e-15);
  DOUBLES_EQUAL(0.1, sim::obstacle_velocity_at(s.obstacles[0], 1.0).x(), 1e-15);
  DOUBLES_EQUAL(0.2, sim::obstacle_position_at(s.obstacles[0], 9.0).x(), 1e-15);  // held
  DOUBLES_EQUAL(0.0, sim::obstacle_velocity_at(s.obstacles[0], 9.0).norm(), 0.0);
}
