// firmware parts: configuration (file, target flag, validation), the obstacle tracker
// (extrapolation, stale tracks), the separation monitor's formula, the telemetry ring.
#include <cmath>
#include <limits>
#include <string>

#include "firmware/config.hpp"
#include "firmware/obstacle_tracker.hpp"
#include "firmware/safety_envelope.hpp"
#include "firmware/telemetry.hpp"
#include "result_text.hpp"

#include <CppUTest/TestHarness.h>

namespace {
// yaml-cpp allocates some statics lazily (first parse, first error paths); exercise them once
// before CppUTest's per-test leak detector starts counting.
const bool g_warm = [] {
  for (const char* y : {"rate_hz: 250\nwatchdog:\n  bogus: 1\n", "rate_hz: fast\n", "ivpf: {kk: 1}\n",
                        "target: {position: [1, 2]}\n", "a: [\n", "ivpf: {k: 0.5, tangential: false, orientation: full}\n",
                        "target: {position: [0.4, 0.1, 0.3], orientation: [1, 0, 0, 0], tolerance: 0.02}\n"}) {
    firmware::Config c;
    std::string err;
    (void)passed(firmware::parse_config(y, "w.yaml", c), err);
  }
  return true;
}();
}  // namespace

TEST_GROUP(FirmwareConfig){};

TEST(FirmwareConfig, TargetFlag) {
  ivpf::Target t;
  std::string err;
  CHECK(assign(firmware::parse_target("0.45,0,0.4"), t, err));
  DOUBLES_EQUAL(0.45, t.position.x(), 0);
  CHECK_FALSE(t.has_orientation);
  CHECK(assign(firmware::parse_target("0.45,0,0.4,0.7071067811865476,0,0.7071067811865476,0"), t, err));
  CHECK(t.has_orientation);
  CHECK_FALSE(assign(firmware::parse_target("0.45,0"), t, err));
  STRCMP_CONTAINS("expected 3 or 7 numbers", err.c_str());
  CHECK_FALSE(assign(firmware::parse_target("0.45,x,0.4"), t, err));
  STRCMP_CONTAINS("'x' is not a number", err.c_str());
  CHECK_FALSE(assign(firmware::parse_target("0.45,0,0.4,1,1,0,0"), t, err));
  STRCMP_CONTAINS("unit", err.c_str());
}

TEST(FirmwareConfig, FileWithEverySection) {
  const char* yaml =
      "can: vcan1\n"
      "rate_hz: 500\n"
      "hand: coarse\n"
      "target: {position: [0.4, 0.1, 0.3], orientation: [1, 0, 0, 0], tolerance: 0.02}\n"
      "ivpf: {parameter_set: table1, k: 0.02, orientation: full, tangential: false}\n"
      "watchdog: {feedback_missing_cycles: 5, sensor_timeout_s: 0.5}\n"
      "envelope: {reaction_time_s: 0.05, z_d: 0.01}\n"
      "telemetry: {csv: /tmp/x.csv, every: 2}\n";
  firmware::Config c;
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::parse_config(yaml, "t.yaml", c), err), err.c_str());
  STRCMP_EQUAL("vcan1", c.can.c_str());
  DOUBLES_EQUAL(500, c.rate_hz, 0);
  CHECK(c.hand == kinematics::HandModel::kCoarse);
  CHECK(c.has_target && c.target.has_orientation);
  DOUBLES_EQUAL(0.02, c.tolerance, 0);
  DOUBLES_EQUAL(0.02, c.params.k, 0);
  DOUBLES_EQUAL(ivpf::table1().zeta, c.params.zeta, 0);
  CHECK(c.params.orientation == ivpf::OrientationMode::kFullOrientation);
  CHECK_FALSE(c.params.tangential);
  CHECK_EQUAL(5, c.watchdog.feedback_missing_cycles);
  DOUBLES_EQUAL(0.01, c.envelope.z_d, 0);
  STRCMP_EQUAL("/tmp/x.csv", c.telemetry.csv_path.c_str());
  CHECK_TRUE_TEXT(passed(firmware::validate(c), err), err.c_str());
}

TEST(FirmwareConfig, ErrorsNameFileLineAndKey) {
  firmware::Config c;
  std::string err;
  CHECK_FALSE(passed(firmware::parse_config("rate_hz: 250\nwatchdog:\n  bogus: 1\n", "f.yaml", c), err));
  STRCMP_EQUAL("f.yaml:3: watchdog.bogus: unknown key", err.c_str());
  CHECK_FALSE(passed(firmware::parse_config("rate_hz: fast\n", "f.yaml", c), err));
  STRCMP_EQUAL("f.yaml:1: rate_hz: expected a number", err.c_str());
  CHECK_FALSE(passed(firmware::parse_config("ivpf: {kk: 1}\n", "f.yaml", c), err));
  STRCMP_CONTAINS("ivpf.kk: unknown controller parameter", err.c_str());
  CHECK_FALSE(passed(firmware::parse_config("target: {position: [1, 2]}\n", "f.yaml", c), err));
  STRCMP_CONTAINS("target.position: expected a list of 3 numbers", err.c_str());
  CHECK_FALSE(passed(firmware::parse_config("a: [\n", "f.yaml", c), err));
}

TEST(FirmwareConfig, Validation) {
  firmware::Config c;
  std::string err;
  CHECK_FALSE(passed(firmware::validate(c), err));
  STRCMP_CONTAINS("no target", err.c_str());
  c.has_target = true;
  c.target.position = ivpf::Vec3(0.4, 0, 0.4);
  CHECK_TRUE_TEXT(passed(firmware::validate(c), err), err.c_str());
  c.rate_hz = 5000;
  const hal::Result<> rate = firmware::validate(c);
  CHECK_FALSE(rate.ok());
  STRCMP_EQUAL("rate_hz", rate.error().field.c_str());  // the field, apart from the reason
  STRCMP_EQUAL("must be in [10, 1000]", rate.error().reason.c_str());
  STRCMP_EQUAL("rate_hz: must be in [10, 1000]", rate.message().c_str());
  c.rate_hz = 250;
  c.params.k = -1;
  CHECK_FALSE(passed(firmware::validate(c), err));
}

// The error carries where and why apart; message() is the line ivpf-fw prints.
TEST(FirmwareConfig, ErrorsCarryFileLineFieldAndReason) {
  firmware::Config c;
  const hal::Result<> r = firmware::parse_config("rate_hz: 250\nwatchdog:\n  bogus: 1\n", "f.yaml", c);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL("f.yaml", r.error().file.c_str());
  CHECK_EQUAL(3, r.error().line);
  STRCMP_EQUAL("watchdog.bogus", r.error().field.c_str());
  STRCMP_EQUAL("unknown key", r.error().reason.c_str());
  const hal::Result<ivpf::Target> t = firmware::parse_target("1,2");
  CHECK_FALSE(t.ok());
  STRCMP_EQUAL("--target", t.error().file.c_str());
  CHECK_EQUAL(0, t.error().line);
  const hal::Result<> missing = firmware::load_config("/nonexistent/ivpf-fw.yaml", c);
  STRCMP_EQUAL("/nonexistent/ivpf-fw.yaml: cannot read", missing.message().c_str());
  // An error from a file read inside another (the bus file's limits) keeps both.
  hal::Error inner{"", "nodes.joint_2.max_speed", "too fast"};
  STRCMP_EQUAL("bus.yml: nodes.joint_2.max_speed: too fast", inner.within("bus.yml").message().c_str());
}

TEST(FirmwareConfig, ParametersRoundTrip) {
  ivpf::Parameters p = ivpf::tuned();
  p.k = 0.0123456789;
  p.orientation = ivpf::OrientationMode::kFullOrientation;
  p.tangential = false;
  const std::string y = "ivpf:\n" + firmware::ivpf_parameters_yaml(p, "  ");
  firmware::Config c;
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::parse_config(y, "p.yaml", c), err), err.c_str());
  DOUBLES_EQUAL(p.k, c.params.k, 0);
  DOUBLES_EQUAL(p.d_threshold, c.params.d_threshold, 0);
  CHECK(c.params.orientation == ivpf::OrientationMode::kFullOrientation);
  CHECK_FALSE(c.params.tangential);
}

TEST(FirmwareConfig, ThePaperParameterSet) {
  firmware::Config c;
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::parse_config("ivpf: {parameter_set: paper}\n", "p.yaml", c), err), err.c_str());
  DOUBLES_EQUAL(ivpf::paper().a, c.params.a, 0);
  DOUBLES_EQUAL(1.7, c.params.s, 0);
  DOUBLES_EQUAL(0.1, c.params.zeta, 0);
  CHECK_FALSE(passed(firmware::parse_config("ivpf: {parameter_set: papers}\n", "p.yaml", c), err));
  STRCMP_CONTAINS("expected tuned, table1, paper or vpf", err.c_str());
}

TEST(FirmwareConfig, ThetaRobTarOriginByItsSpellingOrIndexAndRoundTrips) {
  firmware::Config c;
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::parse_config("ivpf: {theta_rob_tar_origin: obstacle_point}\n", "o.yaml", c), err),
                  err.c_str());
  CHECK(c.params.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kObstaclePoint);
  const std::string y = "ivpf:\n" + firmware::ivpf_parameters_yaml(c.params, "  ");
  STRCMP_CONTAINS("  theta_rob_tar_origin: obstacle_point\n", y.c_str());
  firmware::Config back;
  CHECK_TRUE_TEXT(passed(firmware::parse_config(y, "p.yaml", back), err), err.c_str());
  CHECK(back.params.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kObstaclePoint);
  CHECK_FALSE(passed(firmware::parse_config("ivpf: {theta_rob_tar_origin: obstacle}\n", "o.yaml", c), err));
  STRCMP_CONTAINS("o.yaml:1", err.c_str());
  ivpf::Parameters p;
  CHECK(firmware::set_ivpf_parameter(p, "theta_rob_tar_origin", 1.0));
  CHECK(p.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kObstaclePoint);
  CHECK(firmware::set_ivpf_parameter(p, "theta_rob_tar_origin", 0.0));
  CHECK(p.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kArmPoint);
  CHECK_FALSE(firmware::set_ivpf_parameter(p, "theta_rob_tar_origin", 2.0));
  CHECK_FALSE(firmware::set_ivpf_parameter(p, "theta_rob_tar_origin", 0.5));
}

TEST_GROUP(FirmwareTracker){};

TEST(FirmwareTracker, ExtrapolatesWithVelocityThenHoldsStaleTracks) {
  firmware::WatchdogConfig w;
  firmware::ObstacleTracker tr;
  hal::ObstacleList l;
  l.count = 1;
  l.stamp_us = 1000000;
  l.items[0].id = 7;
  l.items[0].position_m = {0.5, 0.0, 0.4};
  l.items[0].velocity_m_s = {0.0, 0.2, 0.0};
  l.items[0].size_m = {0.05, 0, 0};
  l.items[0].stamp_us = 1000000;
  CHECK(tr.update(l, w) == firmware::ObstacleCheck::kOk);
  ivpf::StepInput in;
  CHECK_EQUAL(0, tr.build(1050000, 100000, in));  // 50 ms later: extrapolated 1 cm
  CHECK_EQUAL(1, in.num_obstacles);
  const auto& s = std::get<ivpf::geometry::Sphere>(in.obstacles[0].shape);
  DOUBLES_EQUAL(0.01, s.center.y(), 1e-12);
  CHECK_EQUAL(7, in.obstacles[0].id);
  CHECK_EQUAL(1, tr.build(1150000, 100000, in));  // 150 ms: stale, held at its last pose
  const auto& s2 = std::get<ivpf::geometry::Sphere>(in.obstacles[0].shape);
  DOUBLES_EQUAL(0.0, s2.center.y(), 1e-12);
  CHECK(in.obstacles[0].velocity.isZero());
  // A track missing from a newer list is kept; a new id takes a new slot.
  l.stamp_us = 1200000;
  l.items[0].id = 8;
  l.items[0].stamp_us = 1200000;
  CHECK(tr.update(l, w) == firmware::ObstacleCheck::kOk);
  CHECK_EQUAL(2, tr.tracks());
  // An implausible list is refused and not taken.
  l.stamp_us = 1300000;
  l.items[0].position_m[0] = std::numeric_limits<double>::infinity();
  CHECK(tr.update(l, w) == firmware::ObstacleCheck::kNonFinite);
  CHECK_EQUAL(1200000U, tr.last_list_us());
}

TEST(FirmwareTracker, Shapes) {
  hal::Obstacle o;
  o.shape = hal::ObstacleShape::kCapsule;
  o.size_m = {0.05, 0.2, 0};
  const auto c = std::get<ivpf::geometry::Capsule>(firmware::to_shape(o, ivpf::Vec3(0, 0, 1)));
  DOUBLES_EQUAL(0.8, c.a.z(), 1e-12);
  DOUBLES_EQUAL(1.2, c.b.z(), 1e-12);
  o.shape = hal::ObstacleShape::kBox;
  o.size_m = {0.1, 0.2, 0.3};
  const auto b = std::get<ivpf::geometry::Box>(firmware::to_shape(o, ivpf::Vec3(0, 0, 1)));
  DOUBLES_EQUAL(0.3, b.half_extents.z(), 1e-12);
}

TEST_GROUP(FirmwareEnvelope){};

TEST(FirmwareEnvelope, ProtectiveDistanceFormula) {
  firmware::EnvelopeConfig e;
  e.reaction_time_s = 0.1;
  e.stop_decel = 2.0;
  e.intrusion = 0.01;
  e.z_d = 0.02;
  e.z_r = 0.005;
  // v_r = 0.4, v_h = 0.5: T_s = 0.2; S_h = 0.5*0.3 = 0.15; S_r = 0.04; S_s = 0.04; + 0.035
  DOUBLES_EQUAL(0.265, firmware::protective_distance(e, 0.4, 0.5), 1e-12);
  // The allowed speed is the inverse: S_p(v_allow) = d.
  const double v = firmware::allowed_approach_speed(e, 0.265, 0.5);
  DOUBLES_EQUAL(0.4, v, 1e-12);
  // Closer than the stationary part (v_h T_r + C + Z): no approach at all.
  DOUBLES_EQUAL(0.0, firmware::allowed_approach_speed(e, 0.08, 0.5), 0);
  // v_h_min is a floor of the obstacle's speed.
  e.v_h_min = 1.6;
  DOUBLES_EQUAL(1.6 * 0.1 + 0.035, firmware::protective_distance(e, 0.0, 0.0), 1e-12);
}

TEST_GROUP(FirmwareTelemetry){};

TEST(FirmwareTelemetry, RingDropsWhenFullAndKeepsOrder) {
  auto* ring = new firmware::SpscRing<int, 4>;
  for (int i = 0; i < 6; ++i) ring->push(i);
  CHECK_EQUAL(2U, ring->dropped());
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    CHECK(ring->pop(v));
    CHECK_EQUAL(i, v);
  }
  CHECK_FALSE(ring->pop(v));
  delete ring;
}

TEST_GROUP(JointLimitOverrides){};

TEST(JointLimitOverrides, GivenTighterLimitsThenTheyReplaceTheTablesAndLooserOnesAreRefusedByKey) {
  const kinematics::Model table = kinematics::j2n6s200();
  kinematics::Model robot = table;
  std::array<hal::DriveLimits, kinematics::kDof> o{};
  o[1].has_max_speed = true;
  o[1].max_speed = 0.3;
  o[0].has_position = true;  // joint 1 is continuous: it may be given a range
  o[0].lower = 1.0;
  o[0].upper = 5.0;
  std::string err;
  CHECK_TEXT(passed(firmware::apply_joint_limits(o, robot), err), err.c_str());
  DOUBLES_EQUAL(0.3, robot.limits[1].max_speed, 0.0);
  CHECK_FALSE(robot.limits[0].continuous);
  DOUBLES_EQUAL(1.0, robot.limits[0].lower, 0.0);
  DOUBLES_EQUAL(5.0, robot.limits[0].upper, 0.0);
  DOUBLES_EQUAL(table.limits[2].lower, robot.limits[2].lower, 0.0);  // the others as the table has them
  // Loosening is refused, naming the key, and nothing changes.
  kinematics::Model again = table;
  std::array<hal::DriveLimits, kinematics::kDof> bad{};
  bad[3].has_max_speed = true;
  bad[3].max_speed = table.limits[3].max_speed + 0.1;
  CHECK_FALSE(passed(firmware::apply_joint_limits(bad, again), err));
  CHECK_TEXT(err.rfind("nodes.joint_4.max_speed: ", 0) == 0, err.c_str());
  CHECK_TEXT(err.find("may only be tightened") != std::string::npos, err.c_str());
  DOUBLES_EQUAL(table.limits[3].max_speed, again.limits[3].max_speed, 0.0);
  bad = {};
  bad[2].has_position = true;  // joint 3: 19..341 deg in the table
  bad[2].lower = 0.1;
  bad[2].upper = 3.0;
  CHECK_FALSE(passed(firmware::apply_joint_limits(bad, again), err));
  CHECK_TEXT(err.rfind("nodes.joint_3.position_lower: 0.1 rad is below the table's", 0) == 0, err.c_str());
  bad[2].lower = 1.0;
  bad[2].upper = 6.2;
  CHECK_FALSE(passed(firmware::apply_joint_limits(bad, again), err));
  CHECK_TEXT(err.rfind("nodes.joint_3.position_upper: 6.2 rad is above the table's", 0) == 0, err.c_str());
  DOUBLES_EQUAL(table.limits[2].upper, again.limits[2].upper, 0.0);
}
