// firmware::app's configuration file reader: the file with every section, the --target flag,
// errors naming the file, the line and the key, the parameter sections' round trip; and
// cycle::validate on what it read.
#include <cmath>
#include <limits>
#include <string>

#include "firmware/config/config_file.hpp"
#include "firmware/config/parameter_yaml.hpp"
#include "firmware/cycle/config.hpp"
#include "result_text.hpp"

#include <CppUTest/TestHarness.h>

namespace {
// yaml-cpp allocates some statics lazily (first parse, first error paths); exercise them once
// before CppUTest's per-test leak detector starts counting.
const bool g_warm = [] {
  for (const char* y : {"rate_hz: 250\nwatchdog:\n  bogus: 1\n", "rate_hz: fast\n", "ivpf: {kk: 1}\n",
                        "target: {position: [1, 2]}\n", "a: [\n", "startup_fault_reset: always\n", "ivpf: {k: 0.5, tangential: false, orientation: full}\n",
                        "target: {position: [0.4, 0.1, 0.3], orientation: [1, 0, 0, 0], tolerance: 0.02}\n"}) {
    firmware::cycle::Config c;
    std::string err;
    (void)passed(firmware::config::parse_config(y, "w.yaml", c), err);
  }
  return true;
}();
}  // namespace

TEST_GROUP(FirmwareConfig){};

TEST(FirmwareConfig, TargetFlag) {
  ivpf::Target t;
  std::string err;
  CHECK(assign(firmware::config::parse_target("0.45,0,0.4"), t, err));
  DOUBLES_EQUAL(0.45, t.position.x(), 0);
  CHECK_FALSE(t.has_orientation);
  CHECK(assign(firmware::config::parse_target("0.45,0,0.4,0.7071067811865476,0,0.7071067811865476,0"), t, err));
  CHECK(t.has_orientation);
  CHECK_FALSE(assign(firmware::config::parse_target("0.45,0"), t, err));
  STRCMP_CONTAINS("expected 3 or 7 numbers", err.c_str());
  CHECK_FALSE(assign(firmware::config::parse_target("0.45,x,0.4"), t, err));
  STRCMP_CONTAINS("'x' is not a number", err.c_str());
  CHECK_FALSE(assign(firmware::config::parse_target("0.45,0,0.4,1,1,0,0"), t, err));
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
  firmware::cycle::Config c;
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::config::parse_config(yaml, "t.yaml", c), err), err.c_str());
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
  CHECK_TRUE_TEXT(passed(firmware::cycle::validate(c), err), err.c_str());
}

TEST(FirmwareConfig, ErrorsNameFileLineAndKey) {
  firmware::cycle::Config c;
  std::string err;
  CHECK_FALSE(passed(firmware::config::parse_config("rate_hz: 250\nwatchdog:\n  bogus: 1\n", "f.yaml", c), err));
  STRCMP_EQUAL("f.yaml:3: watchdog.bogus: unknown key", err.c_str());
  CHECK_FALSE(passed(firmware::config::parse_config("rate_hz: fast\n", "f.yaml", c), err));
  STRCMP_EQUAL("f.yaml:1: rate_hz: expected a finite number, got 'fast'", err.c_str());
  CHECK_FALSE(passed(firmware::config::parse_config("ivpf: {kk: 1}\n", "f.yaml", c), err));
  STRCMP_CONTAINS("ivpf.kk: unknown controller parameter", err.c_str());
  CHECK_FALSE(passed(firmware::config::parse_config("target: {position: [1, 2]}\n", "f.yaml", c), err));
  STRCMP_CONTAINS("target.position: expected a list of 3 numbers", err.c_str());
  CHECK_FALSE(passed(firmware::config::parse_config("a: [\n", "f.yaml", c), err));
}

TEST(FirmwareConfig, StartupFaultResetByNameDefaultCommunication) {
  firmware::cycle::Config c;
  CHECK_TRUE(c.startup_fault_reset == hal::StartupFaultReset::kCommunication);
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::config::parse_config("startup_fault_reset: all\n", "f.yaml", c), err), err.c_str());
  CHECK_TRUE(c.startup_fault_reset == hal::StartupFaultReset::kAll);
  CHECK_TRUE_TEXT(passed(firmware::config::parse_config("startup_fault_reset: none\n", "f.yaml", c), err), err.c_str());
  CHECK_TRUE(c.startup_fault_reset == hal::StartupFaultReset::kNone);
  CHECK_FALSE(passed(firmware::config::parse_config("rate_hz: 250\nstartup_fault_reset: always\n", "f.yaml", c), err));
  STRCMP_EQUAL("f.yaml:2: startup_fault_reset: expected communication, all or none", err.c_str());
}

TEST(FirmwareConfig, GivenACommandSocketSection_ThenItsPathAndGroupAreRead) {
  firmware::cycle::Config c;
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::config::parse_config("command_socket: {path: /tmp/x.sock, group: wheel}\n", "f.yaml", c), err),
                  err.c_str());
  CHECK_EQUAL(std::string("/tmp/x.sock"), c.command_socket.path);
  CHECK_EQUAL(std::string("wheel"), c.command_socket.group);
  CHECK_FALSE(passed(firmware::config::parse_config("command_socket: {mode: 777}\n", "f.yaml", c), err));
  STRCMP_CONTAINS("f.yaml:1: command_socket.mode: unknown key", err.c_str());
}

TEST(FirmwareConfig, Validation) {
  firmware::cycle::Config c;
  std::string err;
  // No target: the arm holds and waits for goals on the command socket (on by default).
  CHECK_TRUE_TEXT(passed(firmware::cycle::validate(c), err), err.c_str());
  c.command_socket.path.clear();
  CHECK_FALSE(passed(firmware::cycle::validate(c), err));
  STRCMP_CONTAINS("no target", err.c_str());
  c.has_target = true;
  c.target.position = ivpf::Vec3(0.4, 0, 0.4);
  CHECK_TRUE_TEXT(passed(firmware::cycle::validate(c), err), err.c_str());
  c.rate_hz = 5000;
  const hal::Result<> rate = firmware::cycle::validate(c);
  CHECK_FALSE(rate.ok());
  STRCMP_EQUAL("rate_hz", rate.error().field.c_str());  // the field, apart from the reason
  STRCMP_EQUAL("must be in [10, 1000]", rate.error().reason.c_str());
  STRCMP_EQUAL("rate_hz: must be in [10, 1000]", rate.message().c_str());
  c.rate_hz = 250;
  c.params.k = -1;
  CHECK_FALSE(passed(firmware::cycle::validate(c), err));
}

// The error carries where and why apart; message() is the line ivpf-fw prints.
TEST(FirmwareConfig, ErrorsCarryFileLineFieldAndReason) {
  firmware::cycle::Config c;
  const hal::Result<> r = firmware::config::parse_config("rate_hz: 250\nwatchdog:\n  bogus: 1\n", "f.yaml", c);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL("f.yaml", r.error().file.c_str());
  CHECK_EQUAL(3, r.error().line);
  STRCMP_EQUAL("watchdog.bogus", r.error().field.c_str());
  STRCMP_EQUAL("unknown key", r.error().reason.c_str());
  const hal::Result<ivpf::Target> t = firmware::config::parse_target("1,2");
  CHECK_FALSE(t.ok());
  STRCMP_EQUAL("--target", t.error().file.c_str());
  CHECK_EQUAL(0, t.error().line);
  const hal::Result<> missing = firmware::config::load_config("/nonexistent/ivpf-fw.yaml", c);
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
  const std::string y = "ivpf:\n" + firmware::config::ivpf_parameters_yaml(p, "  ");
  firmware::cycle::Config c;
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::config::parse_config(y, "p.yaml", c), err), err.c_str());
  DOUBLES_EQUAL(p.k, c.params.k, 0);
  DOUBLES_EQUAL(p.d_threshold, c.params.d_threshold, 0);
  CHECK(c.params.orientation == ivpf::OrientationMode::kFullOrientation);
  CHECK_FALSE(c.params.tangential);
}

TEST(FirmwareConfig, ThePaperParameterSet) {
  firmware::cycle::Config c;
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::config::parse_config("ivpf: {parameter_set: paper}\n", "p.yaml", c), err), err.c_str());
  DOUBLES_EQUAL(ivpf::paper().a, c.params.a, 0);
  DOUBLES_EQUAL(1.7, c.params.s, 0);
  DOUBLES_EQUAL(0.1, c.params.zeta, 0);
  CHECK_FALSE(passed(firmware::config::parse_config("ivpf: {parameter_set: papers}\n", "p.yaml", c), err));
  STRCMP_CONTAINS("expected tuned, table1, paper or vpf", err.c_str());
}

TEST(FirmwareConfig, ThetaRobTarOriginByItsSpellingOrIndexAndRoundTrips) {
  firmware::cycle::Config c;
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::config::parse_config("ivpf: {theta_rob_tar_origin: obstacle_point}\n", "o.yaml", c), err),
                  err.c_str());
  CHECK(c.params.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kObstaclePoint);
  const std::string y = "ivpf:\n" + firmware::config::ivpf_parameters_yaml(c.params, "  ");
  STRCMP_CONTAINS("  theta_rob_tar_origin: obstacle_point\n", y.c_str());
  firmware::cycle::Config back;
  CHECK_TRUE_TEXT(passed(firmware::config::parse_config(y, "p.yaml", back), err), err.c_str());
  CHECK(back.params.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kObstaclePoint);
  CHECK_FALSE(passed(firmware::config::parse_config("ivpf: {theta_rob_tar_origin: obstacle}\n", "o.yaml", c), err));
  STRCMP_CONTAINS("o.yaml:1", err.c_str());
  ivpf::Parameters p;
  CHECK(firmware::config::set_ivpf_parameter(p, "theta_rob_tar_origin", 1.0));
  CHECK(p.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kObstaclePoint);
  CHECK(firmware::config::set_ivpf_parameter(p, "theta_rob_tar_origin", 0.0));
  CHECK(p.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kArmPoint);
  CHECK_FALSE(firmware::config::set_ivpf_parameter(p, "theta_rob_tar_origin", 2.0));
  CHECK_FALSE(firmware::config::set_ivpf_parameter(p, "theta_rob_tar_origin", 0.5));
}

TEST(FirmwareConfig, GivenASensorSectionThenItIsReadAndTheTimingDerivedFromIt) {
  firmware::cycle::Config c;
  // The default: an ideal sensor at 30 Hz, the staleness bound 0.1 s and the timeout 0.25 s.
  firmware::cycle::SensorTiming t = firmware::cycle::sensor_timing(c);
  DOUBLES_EQUAL(0.1, t.stale_s, 1e-12);
  DOUBLES_EQUAL(0.25, t.timeout_s, 1e-12);
  CHECK_FALSE(t.margins);
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::config::parse_config(
                             "sensor: {rate_hz: 15, latency_s: 0.1, latency_jitter_s: 0.02, noise_m: 0.005,\n"
                             "         velocity_noise_m_s: 0.05, max_speed_m_s: 1.5, max_accel_m_s2: 3,\n"
                             "         max_margin_m: 0.2, lost_lists: 1, velocity: estimated}\n",
                             "f.yaml", c),
                         err),
                  err.c_str());
  DOUBLES_EQUAL(15.0, c.sensor.rate_hz, 0.0);
  DOUBLES_EQUAL(0.02, c.sensor.latency_jitter_s, 0.0);
  CHECK_EQUAL(1, c.sensor.lost_lists);
  CHECK_TRUE(c.sensor.estimate_velocity);
  t = firmware::cycle::sensor_timing(c);
  // 0.1 + 0.02 + (1 + 1) / 15 s; the timeout max(0.25, 3 / 15 + 0.04).
  DOUBLES_EQUAL(0.12 + 2.0 / 15.0, t.stale_s, 1e-12);
  DOUBLES_EQUAL(0.25, t.timeout_s, 1e-12);
  CHECK_TRUE(t.margins);
  c.sensor.rate_hz = 5.0;
  DOUBLES_EQUAL(3.0 / 5.0 + 0.04, firmware::cycle::sensor_timing(c).timeout_s, 1e-12);
  // Given watchdog values are taken as given.
  c.watchdog.obstacle_stale_s = 0.5;
  c.watchdog.sensor_timeout_s = 0.9;
  DOUBLES_EQUAL(0.5, firmware::cycle::sensor_timing(c).stale_s, 0.0);
  DOUBLES_EQUAL(0.9, firmware::cycle::sensor_timing(c).timeout_s, 0.0);
  // Mistakes name the key.
  CHECK_FALSE(passed(firmware::config::parse_config("sensor: {velocity: guessed}\n", "f.yaml", c), err));
  STRCMP_EQUAL("f.yaml:1: sensor.velocity: 'guessed': reported (the sensor's) or estimated (the tracker's)", err.c_str());
  CHECK_FALSE(passed(firmware::config::parse_config("sensor: {latency: 0.1}\n", "f.yaml", c), err));
  STRCMP_EQUAL("f.yaml:1: sensor.latency: unknown key", err.c_str());
  CHECK_FALSE(passed(firmware::config::parse_config("sensor: {rate_hz: fast}\n", "f.yaml", c), err));
  STRCMP_CONTAINS("sensor.rate_hz: expected a finite number, got 'fast'", err.c_str());
}

TEST(FirmwareConfig, GivenAnInconsistentSensorDeclarationThenTheStartIsRefusedNamingTheKeys) {
  const auto refused = [](const firmware::cycle::Config& c) {
    const hal::Result<> r = firmware::cycle::validate(c);
    CHECK_FALSE(r.ok());
    return r.ok() ? std::string{} : r.message();
  };
  firmware::cycle::Config c;
  c.sensor.rate_hz = 15.0;
  c.sensor.latency_s = 0.07;
  std::string err;
  CHECK_TRUE_TEXT(passed(firmware::cycle::validate(c), err), err.c_str());  // derived: consistent
  // The old fixed bound against 15 Hz at 70 ms: every track stale between lists.
  c.watchdog.obstacle_stale_s = 0.1;
  STRCMP_EQUAL("watchdog.obstacle_stale_s: 0.100 s is below the newest list's age at its oldest, sensor.latency_s + "
               "sensor.latency_jitter_s + 1/sensor.rate_hz = 0.137 s: every track would be stale between lists "
               "(raise it, or leave it out to derive it)",
               refused(c).c_str());
  c.watchdog.obstacle_stale_s = 0.0;
  c.watchdog.sensor_timeout_s = 0.05;
  STRCMP_CONTAINS("watchdog.sensor_timeout_s: 0.050 s is not above the sensor's longest gap between two lists, "
                  "1/sensor.rate_hz + 2 x sensor.latency_jitter_s = 0.067 s",
                  refused(c).c_str());
  c.watchdog.sensor_timeout_s = 0.0;
  c.watchdog.startup_timeout_s = 0.1;
  STRCMP_CONTAINS("watchdog.startup_timeout_s: 0.100 s is not above the first list's arrival", refused(c).c_str());
  c.watchdog.startup_timeout_s = 5.0;
  c.sensor.latency_jitter_s = 0.08;
  STRCMP_CONTAINS("sensor.latency_jitter_s: must be in [0, sensor.latency_s]", refused(c).c_str());
  c.sensor.latency_jitter_s = 0.0;
  c.sensor.max_speed_m_s = 9.0;
  STRCMP_CONTAINS("sensor.max_speed_m_s: must be > 0 and <= watchdog.max_obstacle_speed", refused(c).c_str());
  c.sensor.max_speed_m_s = 2.0;
  c.sensor.rate_hz = 0.5;
  STRCMP_EQUAL("sensor.rate_hz: must be in [1, 1000]", refused(c).c_str());
}
