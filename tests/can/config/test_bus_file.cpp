// The bus configuration file: the shipped default equals the built-in configuration, and each kind
// of mistake is an error naming the file, the section and the key.
#include <cstdio>
#include <fstream>
#include <vector>
#include <string>
#include <unistd.h>

#include "can/config/bus_file.hpp"
#include "can/config/eds.hpp"
#include "result_text.hpp"

#include <CppUTest/TestHarness.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace co = can::co;

namespace {
const std::string kEds = std::string{IVPF_CAN_DIR} + "/eds/ivpf_cia402_drive.eds";
const std::string kDefault = std::string{IVPF_CAN_DIR} + "/bus/default.yml";

// A file in a fresh temporary folder; removed with the fixture.
struct TempDir {
  std::string dir;
  TempDir() {
    char t[] = "/tmp/ivpf-bus-XXXXXX";
    dir = mkdtemp(t);
  }
  ~TempDir() { std::system(("rm -rf " + dir).c_str()); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = dir + "/" + name;
    std::ofstream(p) << text;
    return p;
  }
};

std::string bus_yaml(const std::string& extra_defaults = "", const std::string& node1 = "{node_id: 1}") {
  return "master: {node_id: 127, sync_period: 4000}\n"
         "defaults:\n  dcf: " + kEds + "\n" + extra_defaults +
         "nodes:\n  joint_1: " + node1 + "\n  joint_2: {node_id: 2}\n  joint_3: {node_id: 3}\n"
         "  joint_4: {node_id: 4}\n  joint_5: {node_id: 5}\n  joint_6: {node_id: 6}\n";
}

void run_mistakes(const TempDir& tmp);

std::string read_file(const std::string& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
}  // namespace

// Whether `err` is "<file>[:<line>]: <want>...": the error names the file (and the key's line
// where the typed reader gives it).
static bool at_line_of(const std::string& err, const std::string& file, const std::string& want) {
  if (err.rfind(file, 0) != 0) return false;
  std::size_t k = file.size();
  if (k < err.size() && err[k] == ':' && k + 1 < err.size() && err[k + 1] >= '0' && err[k + 1] <= '9') {
    ++k;
    while (k < err.size() && err[k] >= '0' && err[k] <= '9') ++k;
  }
  return err.compare(k, 2 + want.size(), ": " + want) == 0;
}

TEST_GROUP(BusFile){
  TempDir tmp;
};

TEST(BusFile, GivenTheShippedDefaultThenItEqualsTheBuiltInConfiguration) {
  can::config::BusFile bus;
  std::string err;
  CHECK_TEXT(passed(can::config::load_bus_file(kDefault, bus), err), err.c_str());
  const can::master::BusConfig want = can::master::default_bus_config();
  CHECK_EQUAL(want.cycle_us, bus.bus.cycle_us);
  CHECK_EQUAL(want.master_node, bus.bus.master_node);
  CHECK_EQUAL(want.master_heartbeat_ms, bus.bus.master_heartbeat_ms);
  CHECK_EQUAL(1000000U, bus.bitrate);
  DOUBLES_EQUAL(30.0, bus.sensor.rate_hz, 0.0);
  CHECK_EQUAL(16, bus.sensor.obstacles);
  for (int j = 0; j < 6; ++j) {
    const can::master::DriveConfig& a = want.drives[static_cast<std::size_t>(j)];
    const can::master::DriveConfig& b = bus.bus.drives[static_cast<std::size_t>(j)];
    CHECK_EQUAL(a.node, b.node);
    CHECK_EQUAL(a.producer_heartbeat_ms, b.producer_heartbeat_ms);
    CHECK_EQUAL(a.consumer_heartbeat_ms, b.consumer_heartbeat_ms);
    CHECK_EQUAL(a.heartbeat_timeout_us, b.heartbeat_timeout_us);
    CHECK_EQUAL(a.sdo_timeout_us, b.sdo_timeout_us);
    CHECK_EQUAL(a.quick_stop_option, b.quick_stop_option);
    CHECK_EQUAL(a.abort_connection_option, b.abort_connection_option);
    CHECK_EQUAL(a.error_behaviour, b.error_behaviour);
    CHECK_EQUAL(a.master_node, b.master_node);
    CHECK_EQUAL(a.cycle_us, b.cycle_us);
    CHECK_TRUE(a.units == b.units);
    CHECK_EQUAL(a.factor.encoder_increments, b.factor.encoder_increments);
    CHECK_EQUAL(a.factor.encoder_revolutions, b.factor.encoder_revolutions);
    CHECK_EQUAL(a.factor.gear_motor_revolutions, b.factor.gear_motor_revolutions);
    CHECK_EQUAL(a.factor.gear_shaft_revolutions, b.factor.gear_shaft_revolutions);
    CHECK_EQUAL(a.factor.si_unit_velocity, b.factor.si_unit_velocity);
  }
  CHECK(bus.eds[5].find("ivpf_cia402_drive.eds") != std::string::npos);
}

TEST(BusFile, GivenOverridesThenTheyReachTheDrive) {
  can::config::BusFile bus;
  std::string err;
  const std::string p = tmp.write("bus.yml", bus_yaml("  error_behaviour: 2\n",
                                                       "{node_id: 11, vendor_id: 0x49565046, quick_stop_option: 6}"));
  CHECK_TEXT(passed(can::config::load_bus_file(p, bus), err), err.c_str());
  CHECK_EQUAL(11, bus.bus.drives[0].node);
  CHECK_EQUAL(0x49565046U, bus.bus.drives[0].vendor_id);
  CHECK_EQUAL(6, bus.bus.drives[0].quick_stop_option);
  CHECK_EQUAL(2, bus.bus.drives[3].error_behaviour);
  CHECK_EQUAL(2, bus.bus.drives[3].quick_stop_option);
}

TEST(BusFile, GivenAFollowingErrorThenItReachesTheDriveAndOutOfRangeNamesTheKey) {
  can::config::BusFile bus;
  std::string err;
  const std::string p = tmp.write("bus.yml", bus_yaml("  following_error: 0.3\n", "{node_id: 1, following_error: 0.1}"));
  CHECK_TEXT(passed(can::config::load_bus_file(p, bus), err), err.c_str());
  DOUBLES_EQUAL(0.1, bus.bus.drives[0].following_error_rad, 1e-12);
  DOUBLES_EQUAL(0.3, bus.bus.drives[1].following_error_rad, 1e-12);
  const std::string q = tmp.write("bad.yml", bus_yaml("  following_error: 2\n", "{node_id: 1}"));
  CHECK_FALSE(passed(can::config::load_bus_file(q, bus), err));
  STRCMP_CONTAINS("defaults.following_error", err.c_str());
}

TEST(BusFile, GivenAnAccelerationThenItReachesTheDriveAndOutOfRangeNamesTheKey) {
  can::config::BusFile bus;
  std::string err;
  const std::string p = tmp.write("bus.yml", bus_yaml("  acceleration: 2.5\n", "{node_id: 1, acceleration: 8}"));
  CHECK_TEXT(passed(can::config::load_bus_file(p, bus), err), err.c_str());
  DOUBLES_EQUAL(8.0, bus.bus.drives[0].setpoint_accel_rad_s2, 1e-12);
  DOUBLES_EQUAL(2.5, bus.bus.drives[1].setpoint_accel_rad_s2, 1e-12);
  // Not given: 0 in the bus configuration (the firmware puts safety.joint_accel there).
  const std::string n = tmp.write("none.yml", bus_yaml("", "{node_id: 1}"));
  CHECK_TEXT(passed(can::config::load_bus_file(n, bus), err), err.c_str());
  DOUBLES_EQUAL(0.0, bus.bus.drives[0].setpoint_accel_rad_s2, 0.0);
  for (const char* bad : {"  acceleration: 0\n", "  acceleration: -2\n", "  acceleration: .nan\n", "  acceleration: fast\n"}) {
    const std::string q = tmp.write("bad.yml", bus_yaml(bad, "{node_id: 1}"));
    CHECK_FALSE(passed(can::config::load_bus_file(q, bus), err));
    STRCMP_CONTAINS("defaults.acceleration", err.c_str());
  }
}

TEST(BusFile, GivenUnitsOfADriveThenTheyReachItsConfiguration) {
  can::config::BusFile bus;
  std::string err;
  // joint 1 converts with its drive's factor group and expects 2^20 increments per motor turn;
  // the others get the factor group of the defaults written.
  const std::string p = tmp.write("bus.yml", bus_yaml("  gear_motor_revolutions: 160\n  si_unit_velocity: 0xFB100300\n",
                                                      "{node_id: 1, units: read, encoder_increments: 1048576}"));
  CHECK_TEXT(passed(can::config::load_bus_file(p, bus), err), err.c_str());
  const can::master::DriveConfig& j1 = bus.bus.drives[0];
  CHECK_TRUE(j1.units == can::master::UnitsPolicy::kRead);
  CHECK_EQUAL(1048576U, j1.factor.encoder_increments);
  CHECK_EQUAL(160U, j1.factor.gear_motor_revolutions);
  CHECK_EQUAL((1U << 0) | (1U << 2) | (1U << 4), j1.factor_expected);  // the keys given, defaults' included
  const can::master::DriveConfig& j2 = bus.bus.drives[1];
  CHECK_TRUE(j2.units == can::master::UnitsPolicy::kConfigure);
  CHECK_EQUAL(65536U, j2.factor.encoder_increments);
  CHECK_EQUAL(0xFB100300U, j2.factor.si_unit_velocity);
  // read mode: the plan uploads the factor group, comparing only the expected objects
  const can::master::ConfigPlan plan = can::master::make_config_plan(j1);
  int uploads = 0, compared = 0;
  for (int i = 0; i < plan.count; ++i) {
    const can::master::ConfigStep& st = plan.steps[static_cast<std::size_t>(i)];
    if (st.capture == 0) continue;
    CHECK_TRUE(st.kind == co::SdoKind::kUploadRequest);
    ++uploads;
    compared += st.check == can::master::StepCheck::kEqual ? 1 : 0;
  }
  CHECK_EQUAL(5, uploads);
  CHECK_EQUAL(3, compared);
  // Mistakes name the key.
  CHECK_FALSE(passed(can::config::load_bus_file(tmp.write("b2.yml", bus_yaml("  units: guess\n")), bus), err));
  CHECK_TEXT(err.find("defaults.units: 'guess': configure") != std::string::npos, err.c_str());
  CHECK_FALSE(passed(can::config::load_bus_file(tmp.write("b3.yml", bus_yaml("", "{node_id: 1, gear_shaft_revolutions: 0}")), bus), err));
  CHECK_TEXT(err.find("nodes.joint_1.gear_shaft_revolutions: out of range 1..4294967295: 0") != std::string::npos,
             err.c_str());
  CHECK_FALSE(passed(can::config::load_bus_file(tmp.write("b4.yml", bus_yaml("", "{node_id: 1, si_unit_velocity: 0x00B44700}")), bus), err));
  CHECK_TEXT(err.find("nodes.joint_1.si_unit_velocity: (0x60A9) 0x606C coarser than 1e-3 rad/s per increment") !=
                 std::string::npos,
             err.c_str());
  // The same unit with the 16-bit feedback: 0x2100's own limit.
  CHECK_FALSE(passed(can::config::load_bus_file(tmp.write("b4b.yml", bus_yaml("", "{node_id: 1, velocity_feedback: 0x2100, "
                                                                   "si_unit_velocity: 0x00B44700}")), bus), err));
  CHECK_TEXT(err.find("nodes.joint_1.si_unit_velocity: (0x60A9) 0x2100 coarser than 1e-3 rad/s per increment") !=
                 std::string::npos,
             err.c_str());
  CHECK_FALSE(passed(can::config::load_bus_file(tmp.write("b5.yml", bus_yaml("", "{node_id: 1, encoder_increments: 4096, "
                                                                  "gear_motor_revolutions: 1}")), bus), err));
  CHECK_TEXT(err.find("nodes.joint_1.encoder_increments/encoder_motor_revolutions: (0x608F) position coarser") !=
                 std::string::npos,
             err.c_str());
}

TEST(BusFile, GivenJointLimitsThenTheyAreReadPerDriveAndMistakesNameTheKey) {
  can::config::BusFile bus;
  std::string err;
  const std::string p = tmp.write("bus.yml", bus_yaml("  max_speed: 0.5\n",
                                                      "{node_id: 1, max_speed: 0.2, position_lower: 0.5, position_upper: 5.5}"));
  CHECK_TEXT(passed(can::config::load_bus_file(p, bus), err), err.c_str());
  CHECK_TRUE(bus.limits[0].has_max_speed);
  DOUBLES_EQUAL(0.2, bus.limits[0].max_speed, 0.0);
  CHECK_TRUE(bus.limits[0].has_position);
  DOUBLES_EQUAL(0.5, bus.limits[0].lower, 0.0);
  DOUBLES_EQUAL(5.5, bus.limits[0].upper, 0.0);
  DOUBLES_EQUAL(0.5, bus.limits[3].max_speed, 0.0);  // from the defaults
  CHECK_FALSE(bus.limits[3].has_position);
  can::config::BusFile plain;
  CHECK_TRUE(passed(can::config::load_bus_file(tmp.write("plain.yml", bus_yaml()), plain), err));
  CHECK_FALSE(plain.limits[0].has_max_speed);  // without keys: the built-in table
  struct Row { std::string defaults, node1; const char* want; };
  const Row rows[] = {
      {"", "{node_id: 1, max_speed: fast}", "nodes.joint_1.max_speed: expected a finite number, got 'fast'"},
      {"", "{node_id: 1, max_speed: 0}", "nodes.joint_1.max_speed: 0 rad/s outside 0.001..10 rad/s"},
      {"", "{node_id: 1, max_speed: .nan}", "nodes.joint_1.max_speed: expected a finite number, got '.nan'"},
      {"", "{node_id: 1, position_lower: 1.0}", "nodes.joint_1.position_upper: missing (position_lower given"},
      {"", "{node_id: 1, position_upper: 1.0}", "nodes.joint_1.position_lower: missing (position_upper given"},
      {"", "{node_id: 1, position_lower: 2.0, position_upper: 1.0}",
       "nodes.joint_1.position_upper: 1 rad is not above position_lower 2 rad"},
      {"", "{node_id: 1, position_lower: -7, position_upper: 1.0}", "nodes.joint_1.position_lower: -7 rad outside"},
      {"  position_lower: 0.1\n", "{node_id: 1}", "defaults.position_lower: a position limit is per joint"},
  };
  for (const Row& r : rows) {
    const std::string f = tmp.write("bad.yml", bus_yaml(r.defaults, r.node1));
    CHECK_FALSE(passed(can::config::load_bus_file(f, bus), err));
    CHECK_TEXT(at_line_of(err, f, r.want), (std::string{"want '"} + r.want + "' in '" + err + "'").c_str());
  }
}

TEST(BusFile, GivenNoBitrateThenItIsOneMegabitAndAStandardRateIsReadInBitsOrKilobits) {
  can::config::BusFile bus;
  std::string err;
  CHECK_TEXT(passed(can::config::load_bus_file(tmp.write("bus.yml", bus_yaml()), bus), err), err.c_str());
  CHECK_EQUAL(1000000U, bus.bitrate);  // today's behaviour
  const std::string rest = bus_yaml().substr(bus_yaml().find("defaults"));
  CHECK_TEXT(passed(can::config::load_bus_file(tmp.write("bus.yml", "master: {sync_period: 4000, bitrate: 125000}\n" + rest), bus), err),
             err.c_str());
  CHECK_EQUAL(125000U, bus.bitrate);
  // 800 kbit/s is CiA 301's, but the shipped EDS does not declare it ([DeviceInfo] BaudRate_800).
  const std::string p800 = tmp.write("bus.yml", "master: {sync_period: 4000, bitrate: 800000}\n" + rest);
  CHECK_FALSE(passed(can::config::load_bus_file(p800, bus), err));
  STRCMP_CONTAINS("nodes.joint_1: ", err.c_str());
  STRCMP_CONTAINS("ivpf_cia402_drive.eds: [DeviceInfo] BaudRate_800: not 1: the drive does not declare the bus's 800000 bit/s",
                  err.c_str());
  // ros2_canopen's spelling, kbit/s
  CHECK_TEXT(passed(can::config::load_bus_file(tmp.write("bus.yml", "master: {sync_period: 4000, baudrate: 500}\n" + rest), bus), err),
             err.c_str());
  CHECK_EQUAL(500000U, bus.bitrate);
  CHECK_TEXT(passed(can::config::load_bus_file(tmp.write("bus.yml", "master: {sync_period: 4000, baudrate: 250, bitrate: 250000, "
                                                     "sensor_rate: 0, sensor_obstacles: 4}\n" + rest),
                                bus), err),
             err.c_str());
  CHECK_EQUAL(250000U, bus.bitrate);
  DOUBLES_EQUAL(0.0, bus.sensor.rate_hz, 0.0);
  CHECK_EQUAL(4, bus.sensor.obstacles);
}

namespace {
void run_bitrate_mistakes(const TempDir& tmp) {
  can::config::BusFile bus;
  std::string err;
  const std::string rest = bus_yaml().substr(bus_yaml().find("defaults"));
  struct Row { const char* master; const char* want; };
  const Row rows[] = {
      {"bitrate: 100000", "master.bitrate: 100000 bit/s: not a CiA 301 bit rate"},
      {"bitrate: 1000", "master.bitrate: 1000 bit/s: not a CiA 301 bit rate"},
      {"bitrate: 2000000", "master.bitrate: out of range 1..1000000: 2000000"},
      {"bitrate: fast", "master.bitrate: expected an integer"},
      {"baudrate: 100", "master.baudrate: 100 kbit/s: not a CiA 301 bit rate"},
      {"bitrate: 500000, baudrate: 1000", "master.baudrate: 1000000 bit/s disagrees with master.bitrate (500000 bit/s)"},
      {"sensor_obstacles: 17", "master.sensor_obstacles: out of range 1..16: 17"},
      {"sensor_rate: -1", "master.sensor_rate: -1 Hz outside 0..1000 Hz"},
  };
  for (const Row& r : rows) {
    const std::string p = tmp.write("bus.yml", std::string{"master: {sync_period: 4000, "} + r.master + "}\n" + rest);
    CHECK_FALSE(passed(can::config::load_bus_file(p, bus), err));
    CHECK_TEXT(at_line_of(err, p, r.want), (std::string{"want '"} + r.want + "' in '" + err + "'").c_str());
  }
}

}  // namespace

TEST(BusFile, GivenABitrateThatIsNotCia301ThenTheErrorNamesFileAndKey) {
  MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads();  // yaml-cpp, as in the mistakes below
  run_bitrate_mistakes(tmp);
  MemoryLeakWarningPlugin::restoreNewDeleteOverloads();
}

namespace {
void run_eds_mismatch(const TempDir& tmp) {
  std::string eds = read_file(kEds);
  eds.replace(eds.find("[6064]"), 6, "[6X64]");  // a required object: the position feedback
  const std::string eds_path = tmp.write("drive.eds", eds);
  std::string yaml = bus_yaml();
  yaml.replace(yaml.find(kEds), kEds.size(), eds_path);
  const std::string bus_path = tmp.write("bus.yml", yaml);
  can::config::BusFile bus;
  const hal::Result<> r = can::config::load_bus_file(bus_path, bus);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL((bus_path + ": nodes.joint_1: " + eds_path).c_str(), r.error().file.c_str());
  STRCMP_EQUAL("[6064]", r.error().field.c_str());
  STRCMP_EQUAL("no such section: the master maps 0x6064:00 into 0x1A00:02 (the position feedback)", r.error().reason.c_str());
}
}  // namespace

TEST(BusFile, GivenAnEdsThatDisagreesThenTheErrorNamesBusFileJointAndEdsSection) {
  MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads();  // yaml-cpp, as in the mistakes below
  run_eds_mismatch(tmp);
  MemoryLeakWarningPlugin::restoreNewDeleteOverloads();
}

TEST(BusFile, GivenMistakesThenErrorsNameFileAndKey) {
  // yaml-cpp keeps node memory across these failed loads that CppUTest's per-test leak count sees
  // (not found in bus_file.cpp itself): this test runs without the new/delete overloads.
  MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads();
  run_mistakes(tmp);
  MemoryLeakWarningPlugin::restoreNewDeleteOverloads();
}

namespace {
void run_mistakes(const TempDir& tmp) {
  can::config::BusFile bus;
  std::string err;
  struct Row { std::string yaml; const char* want; };
  const Row rows[] = {
      {bus_yaml("  heartbeat_produser: 100\n"), "defaults.heartbeat_produser: unknown key"},
      {bus_yaml("", "{node_id: 2}"), "nodes.joint_2.node_id: used twice: 2"},
      {bus_yaml("", "{node_id: 127}"), "nodes.joint_1.node_id: is the master's"},
      {bus_yaml("", "{node_id: 300}"), "nodes.joint_1.node_id: out of range 1..127: 300"},
      {bus_yaml("", "{dcf: x.eds}"), "nodes.joint_1.node_id: missing"},
      {"master: {sync_period: 3333}\n" + bus_yaml().substr(bus_yaml().find("defaults")), "master.sync_period"},
      {"nodes:\n  joint_1: {node_id: 1}\n", "nodes.joint_1.dcf: missing"},
  };
  for (const Row& r : rows) {
    const std::string p = tmp.write("bus.yml", r.yaml);
    CHECK_FALSE(passed(can::config::load_bus_file(p, bus), err));
    CHECK_TEXT(err.find(r.want) != std::string::npos, (std::string{"want '"} + r.want + "' in '" + err + "'").c_str());
    CHECK_TEXT(err.rfind(p, 0) == 0, err.c_str());  // starts with the file
  }
}
}  // namespace

