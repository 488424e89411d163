// The bus configuration file and the EDS check: the shipped default equals the built-in
// configuration, the shipped EDS holds every object the master writes and agrees with the emulator,
// and each kind of mistake is an error naming the file, the section and the key.
#include <cstdio>
#include <fstream>
#include <vector>
#include <string>
#include <unistd.h>

#include "can/bus_file.hpp"
#include "can/eds.hpp"
#include "result_text.hpp"
#include "sim/drive_emulator.hpp"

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

TEST_GROUP(BusFile){
  TempDir tmp;
};

TEST(BusFile, GivenTheShippedDefaultThenItEqualsTheBuiltInConfiguration) {
  can::BusFile bus;
  std::string err;
  CHECK_TEXT(passed(can::load_bus_file(kDefault, bus), err), err.c_str());
  const can::BusConfig want = can::default_bus_config();
  CHECK_EQUAL(want.cycle_us, bus.bus.cycle_us);
  CHECK_EQUAL(want.master_node, bus.bus.master_node);
  CHECK_EQUAL(want.master_heartbeat_ms, bus.bus.master_heartbeat_ms);
  CHECK_EQUAL(1000000U, bus.bitrate);
  DOUBLES_EQUAL(30.0, bus.sensor.rate_hz, 0.0);
  CHECK_EQUAL(16, bus.sensor.obstacles);
  for (int j = 0; j < 6; ++j) {
    const can::DriveConfig& a = want.drives[static_cast<std::size_t>(j)];
    const can::DriveConfig& b = bus.bus.drives[static_cast<std::size_t>(j)];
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
  can::BusFile bus;
  std::string err;
  const std::string p = tmp.write("bus.yml", bus_yaml("  error_behaviour: 2\n",
                                                       "{node_id: 11, vendor_id: 0x49565046, quick_stop_option: 6}"));
  CHECK_TEXT(passed(can::load_bus_file(p, bus), err), err.c_str());
  CHECK_EQUAL(11, bus.bus.drives[0].node);
  CHECK_EQUAL(0x49565046U, bus.bus.drives[0].vendor_id);
  CHECK_EQUAL(6, bus.bus.drives[0].quick_stop_option);
  CHECK_EQUAL(2, bus.bus.drives[3].error_behaviour);
  CHECK_EQUAL(2, bus.bus.drives[3].quick_stop_option);
}

TEST(BusFile, GivenUnitsOfADriveThenTheyReachItsConfiguration) {
  can::BusFile bus;
  std::string err;
  // joint 1 converts with its drive's factor group and expects 2^20 increments per motor turn;
  // the others get the factor group of the defaults written.
  const std::string p = tmp.write("bus.yml", bus_yaml("  gear_motor_revolutions: 160\n  si_unit_velocity: 0xFB100300\n",
                                                      "{node_id: 1, units: read, encoder_increments: 1048576}"));
  CHECK_TEXT(passed(can::load_bus_file(p, bus), err), err.c_str());
  const can::DriveConfig& j1 = bus.bus.drives[0];
  CHECK_TRUE(j1.units == can::UnitsPolicy::kRead);
  CHECK_EQUAL(1048576U, j1.factor.encoder_increments);
  CHECK_EQUAL(160U, j1.factor.gear_motor_revolutions);
  CHECK_EQUAL((1U << 0) | (1U << 2) | (1U << 4), j1.factor_expected);  // the keys given, defaults' included
  const can::DriveConfig& j2 = bus.bus.drives[1];
  CHECK_TRUE(j2.units == can::UnitsPolicy::kConfigure);
  CHECK_EQUAL(65536U, j2.factor.encoder_increments);
  CHECK_EQUAL(0xFB100300U, j2.factor.si_unit_velocity);
  // read mode: the plan uploads the factor group, comparing only the expected objects
  const can::ConfigPlan plan = can::make_config_plan(j1);
  int uploads = 0, compared = 0;
  for (int i = 0; i < plan.count; ++i) {
    const can::ConfigStep& st = plan.steps[static_cast<std::size_t>(i)];
    if (st.capture == 0) continue;
    CHECK_TRUE(st.kind == co::SdoKind::kUploadRequest);
    ++uploads;
    compared += st.check == can::StepCheck::kEqual ? 1 : 0;
  }
  CHECK_EQUAL(5, uploads);
  CHECK_EQUAL(3, compared);
  // Mistakes name the key.
  CHECK_FALSE(passed(can::load_bus_file(tmp.write("b2.yml", bus_yaml("  units: guess\n")), bus), err));
  CHECK_TEXT(err.find("defaults.units: 'guess': configure") != std::string::npos, err.c_str());
  CHECK_FALSE(passed(can::load_bus_file(tmp.write("b3.yml", bus_yaml("", "{node_id: 1, gear_shaft_revolutions: 0}")), bus), err));
  CHECK_TEXT(err.find("nodes.joint_1.gear_shaft_revolutions: out of range 1..4294967295: 0") != std::string::npos,
             err.c_str());
  CHECK_FALSE(passed(can::load_bus_file(tmp.write("b4.yml", bus_yaml("", "{node_id: 1, si_unit_velocity: 0x00B44700}")), bus), err));
  CHECK_TEXT(err.find("nodes.joint_1.si_unit_velocity: (0x60A9) 0x2100 coarser than 1e-3 rad/s per increment") !=
                 std::string::npos,
             err.c_str());
  CHECK_FALSE(passed(can::load_bus_file(tmp.write("b5.yml", bus_yaml("", "{node_id: 1, encoder_increments: 4096, "
                                                                  "gear_motor_revolutions: 1}")), bus), err));
  CHECK_TEXT(err.find("nodes.joint_1.encoder_increments/encoder_motor_revolutions: (0x608F) position coarser") !=
                 std::string::npos,
             err.c_str());
}

TEST(BusFile, GivenJointLimitsThenTheyAreReadPerDriveAndMistakesNameTheKey) {
  can::BusFile bus;
  std::string err;
  const std::string p = tmp.write("bus.yml", bus_yaml("  max_speed: 0.5\n",
                                                      "{node_id: 1, max_speed: 0.2, position_lower: 0.5, position_upper: 5.5}"));
  CHECK_TEXT(passed(can::load_bus_file(p, bus), err), err.c_str());
  CHECK_TRUE(bus.limits[0].has_max_speed);
  DOUBLES_EQUAL(0.2, bus.limits[0].max_speed, 0.0);
  CHECK_TRUE(bus.limits[0].has_position);
  DOUBLES_EQUAL(0.5, bus.limits[0].lower, 0.0);
  DOUBLES_EQUAL(5.5, bus.limits[0].upper, 0.0);
  DOUBLES_EQUAL(0.5, bus.limits[3].max_speed, 0.0);  // from the defaults
  CHECK_FALSE(bus.limits[3].has_position);
  can::BusFile plain;
  CHECK_TRUE(passed(can::load_bus_file(tmp.write("plain.yml", bus_yaml()), plain), err));
  CHECK_FALSE(plain.limits[0].has_max_speed);  // without keys: the built-in table
  struct Row { std::string defaults, node1; const char* want; };
  const Row rows[] = {
      {"", "{node_id: 1, max_speed: fast}", "nodes.joint_1.max_speed: not a number"},
      {"", "{node_id: 1, max_speed: 0}", "nodes.joint_1.max_speed: 0 rad/s outside 0.001..10 rad/s"},
      {"", "{node_id: 1, max_speed: .nan}", "nodes.joint_1.max_speed: nan rad/s outside"},
      {"", "{node_id: 1, position_lower: 1.0}", "nodes.joint_1.position_upper: missing (position_lower given"},
      {"", "{node_id: 1, position_upper: 1.0}", "nodes.joint_1.position_lower: missing (position_upper given"},
      {"", "{node_id: 1, position_lower: 2.0, position_upper: 1.0}",
       "nodes.joint_1.position_upper: 1 rad is not above position_lower 2 rad"},
      {"", "{node_id: 1, position_lower: -7, position_upper: 1.0}", "nodes.joint_1.position_lower: -7 rad outside"},
      {"  position_lower: 0.1\n", "{node_id: 1}", "defaults.position_lower: a position limit is per joint"},
  };
  for (const Row& r : rows) {
    const std::string f = tmp.write("bad.yml", bus_yaml(r.defaults, r.node1));
    CHECK_FALSE(passed(can::load_bus_file(f, bus), err));
    CHECK_TEXT(err.rfind(f + ": " + r.want, 0) == 0, (std::string{"want '"} + r.want + "' in '" + err + "'").c_str());
  }
}

TEST(BusFile, GivenNoBitrateThenItIsOneMegabitAndAStandardRateIsReadInBitsOrKilobits) {
  can::BusFile bus;
  std::string err;
  CHECK_TEXT(passed(can::load_bus_file(tmp.write("bus.yml", bus_yaml()), bus), err), err.c_str());
  CHECK_EQUAL(1000000U, bus.bitrate);  // today's behaviour
  const std::string rest = bus_yaml().substr(bus_yaml().find("defaults"));
  CHECK_TEXT(passed(can::load_bus_file(tmp.write("bus.yml", "master: {sync_period: 4000, bitrate: 125000}\n" + rest), bus), err),
             err.c_str());
  CHECK_EQUAL(125000U, bus.bitrate);
  CHECK_TEXT(passed(can::load_bus_file(tmp.write("bus.yml", "master: {sync_period: 4000, bitrate: 800000}\n" + rest), bus), err),
             err.c_str());
  CHECK_EQUAL(800000U, bus.bitrate);
  // ros2_canopen's spelling, kbit/s
  CHECK_TEXT(passed(can::load_bus_file(tmp.write("bus.yml", "master: {sync_period: 4000, baudrate: 500}\n" + rest), bus), err),
             err.c_str());
  CHECK_EQUAL(500000U, bus.bitrate);
  CHECK_TEXT(passed(can::load_bus_file(tmp.write("bus.yml", "master: {sync_period: 4000, baudrate: 250, bitrate: 250000, "
                                                     "sensor_rate: 0, sensor_obstacles: 4}\n" + rest),
                                bus), err),
             err.c_str());
  CHECK_EQUAL(250000U, bus.bitrate);
  DOUBLES_EQUAL(0.0, bus.sensor.rate_hz, 0.0);
  CHECK_EQUAL(4, bus.sensor.obstacles);
}

namespace {
void run_bitrate_mistakes(const TempDir& tmp) {
  can::BusFile bus;
  std::string err;
  const std::string rest = bus_yaml().substr(bus_yaml().find("defaults"));
  struct Row { const char* master; const char* want; };
  const Row rows[] = {
      {"bitrate: 100000", "master.bitrate: 100000 bit/s: not a CiA 301 bit rate"},
      {"bitrate: 1000", "master.bitrate: 1000 bit/s: not a CiA 301 bit rate"},
      {"bitrate: 2000000", "master.bitrate: out of range 1..1000000: 2000000"},
      {"bitrate: fast", "master.bitrate: not an integer"},
      {"baudrate: 100", "master.baudrate: 100 kbit/s: not a CiA 301 bit rate"},
      {"bitrate: 500000, baudrate: 1000", "master.baudrate: 1000000 bit/s disagrees with master.bitrate (500000 bit/s)"},
      {"sensor_obstacles: 17", "master.sensor_obstacles: out of range 1..16: 17"},
      {"sensor_rate: -1", "master.sensor_rate: -1 Hz outside 0..1000 Hz"},
  };
  for (const Row& r : rows) {
    const std::string p = tmp.write("bus.yml", std::string{"master: {sync_period: 4000, "} + r.master + "}\n" + rest);
    CHECK_FALSE(passed(can::load_bus_file(p, bus), err));
    CHECK_TEXT(err.rfind(p + ": " + r.want, 0) == 0, (std::string{"want '"} + r.want + "' in '" + err + "'").c_str());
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
  eds.replace(eds.find("[60C2sub2]"), 10, "[60C2subX]");
  const std::string eds_path = tmp.write("drive.eds", eds);
  std::string yaml = bus_yaml();
  yaml.replace(yaml.find(kEds), kEds.size(), eds_path);
  const std::string bus_path = tmp.write("bus.yml", yaml);
  can::BusFile bus;
  const hal::Result<> r = can::load_bus_file(bus_path, bus);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL((bus_path + ": nodes.joint_1: " + eds_path).c_str(), r.error().file.c_str());
  STRCMP_EQUAL("[60C2sub2] or [60C2]", r.error().field.c_str());
  STRCMP_EQUAL("no such section: the master writes 0x60C2:02", r.error().reason.c_str());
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
  can::BusFile bus;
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
    CHECK_FALSE(passed(can::load_bus_file(p, bus), err));
    CHECK_TEXT(err.find(r.want) != std::string::npos, (std::string{"want '"} + r.want + "' in '" + err + "'").c_str());
    CHECK_TEXT(err.rfind(p, 0) == 0, err.c_str());  // starts with the file
  }
}
}  // namespace

TEST_GROUP(Eds){
  TempDir tmp;
};

TEST(Eds, GivenTheShippedEdsThenEveryObjectTheMasterWritesIsThereWithItsSizeAndAccess) {
  can::eds::Dictionary d;
  const hal::Result<> loaded = can::eds::load(kEds, d);
  CHECK_TEXT(loaded.ok(), loaded.message().c_str());
  CHECK(d.entries.size() > 100);
  const can::eds::Entry* e = d.find(0x1A00, 3);
  CHECK(e != nullptr);
  CHECK_EQUAL(0x0007, e->data_type);
  STRCMP_EQUAL("1A00sub3", e->section.c_str());
  CHECK_TRUE(d.find(0x6041, 0)->pdo_mapping);
  const hal::Result<> checked = can::eds::check_plan(d, can::make_config_plan(can::DriveConfig{}));
  CHECK_TEXT(checked.ok(), checked.message().c_str());
}

TEST(Eds, GivenAnEdsThatDisagreesThenTheCheckNamesSectionAndKey) {
  can::eds::Dictionary d;
  const std::string text = read_file(kEds);
  struct Row { std::string from, to; const char* field; const char* reason; };
  const Row rows[] = {
      {"[6060]\nParameterName=Modes of operation\nObjectType=0x7\nDataType=0x0002\nAccessType=rww",
       "[6060]\nParameterName=Modes of operation\nObjectType=0x7\nDataType=0x0002\nAccessType=ro",
       "[6060] AccessType", "is ro: the master writes 0x6060:00"},
      {"[1017]\nParameterName=Producer heartbeat time\nObjectType=0x7\nDataType=0x0006",
       "[1017]\nParameterName=Producer heartbeat time\nObjectType=0x7\nDataType=0x0007",
       "[1017] DataType", "is 0x0007 (4 bytes): the master writes 2 bytes to 0x1017:00"},
      {"DataType=0x0003\nAccessType=ro\nDefaultValue=0\nPDOMapping=1", "DataType=0x0003\nAccessType=ro\nDefaultValue=0\nPDOMapping=0",
       "[2100] PDOMapping", "is 0: the master maps 0x2100:00 into 0x1A00:03"},
      {"[60C2sub2]", "[60C2subX]", "[60C2sub2] or [60C2]", "no such section: the master writes 0x60C2:02"},
  };
  for (const Row& r : rows) {
    std::string t = text;
    const auto at = t.find(r.from);
    CHECK_TEXT(at != std::string::npos, r.from.c_str());
    t.replace(at, r.from.size(), r.to);
    const std::string p = tmp.write("drive.eds", t);
    const hal::Result<> loaded = can::eds::load(p, d);
    CHECK_TEXT(loaded.ok(), loaded.message().c_str());
    const hal::Result<> checked = can::eds::check_plan(d, can::make_config_plan(can::DriveConfig{}));
    CHECK_FALSE(checked.ok());
    STRCMP_EQUAL(p.c_str(), checked.error().file.c_str());
    STRCMP_EQUAL(r.field, checked.error().field.c_str());
    STRCMP_EQUAL(r.reason, checked.error().reason.c_str());
    STRCMP_EQUAL((p + ": " + r.field + ": " + r.reason).c_str(), checked.message().c_str());
  }
}

TEST(Eds, GivenABrokenEdsThenTheErrorNamesFileFieldAndReason) {
  can::eds::Dictionary d;
  const std::string bad = tmp.write("bad.eds", "[1000]\nDataType=0x0007\nAccessType=rx\n");
  hal::Result<> r = can::eds::load(bad, d);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL(bad.c_str(), r.error().file.c_str());
  STRCMP_EQUAL("[1000] AccessType", r.error().field.c_str());
  STRCMP_EQUAL("unknown: 'rx'", r.error().reason.c_str());
  const std::string untyped = tmp.write("untyped.eds", "[1000]\nAccessType=ro\n");
  r = can::eds::load(untyped, d);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL("[1000] DataType", r.error().field.c_str());
  STRCMP_EQUAL("missing", r.error().reason.c_str());
  // A line inih cannot parse: the file and the line, no field.
  const std::string broken = tmp.write("broken.eds", "[1000]\nDataType=0x0007\nthis line is no key\n");
  r = can::eds::load(broken, d);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL(broken.c_str(), r.error().file.c_str());
  CHECK_EQUAL(3, r.error().line);
  STRCMP_EQUAL("", r.error().field.c_str());
  STRCMP_EQUAL((broken + ":3: not an INI file (inih stopped at this line)").c_str(), r.message().c_str());
  r = can::eds::load(tmp.dir + "/absent.eds", d);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL("cannot open", r.error().reason.c_str());
}

TEST(Eds, GivenTheEmulatorThenEveryEdsObjectAnswersAndPdoDefaultsAreTheEdsDefaults) {
  can::eds::Dictionary d;
  CHECK_TRUE(can::eds::load(kEds, d).ok());
  sim::DriveEmulator drive{3, sim::JointPlantLimits{}, 0.0};
  struct Rec final : can::FrameSink {
    can::Frame last{};
    bool send(const can::Frame& f) noexcept override {
      last = f;
      return true;
    }
  } rec;
  drive.power_on(0, rec);
  int checked = 0;
  for (const can::eds::Entry& e : d.entries) {
    if (e.access == can::eds::Access::kWo) continue;
    drive.on_frame(co::encode_sdo_request(3, {co::SdoKind::kUploadRequest, e.index, e.subindex, 0, 0}), 0, rec);
    co::SdoFrame r;
    CHECK_TRUE(co::decode_sdo_frame(rec.last, true, r) == co::Status::kOk);
    CHECK_TEXT(r.kind == co::SdoFrameKind::kInitUploadResponse, e.section.c_str());
    const bool pdo = (e.index >= 0x1400 && e.index < 0x1C00) && e.subindex != 0;
    if (pdo && r.expedited) {
      std::string dv = e.default_value;
      std::uint32_t base = 0;
      if (dv.rfind("$NODEID+", 0) == 0) {
        dv = dv.substr(8);
        base = 3;
      }
      CHECK_EQUAL_TEXT(static_cast<std::uint32_t>(std::stoul(dv, nullptr, 0)) + base, r.value, e.section.c_str());
    }
    ++checked;
  }
  CHECK(checked > 100);
}

namespace {
struct LastFrame final : can::FrameSink {
  can::Frame last{};
  bool send(const can::Frame& f) noexcept override {
    last = f;
    return true;
  }
};

co::SdoFrame upload(sim::DriveEmulator& drive, LastFrame& rec, std::uint16_t index, std::uint8_t sub) {
  drive.on_frame(co::encode_sdo_request(drive.node(), {co::SdoKind::kUploadRequest, index, sub, 0, 0}), 0, rec);
  co::SdoFrame r;
  CHECK_TRUE(co::decode_sdo_frame(rec.last, true, r) == co::Status::kOk);
  return r;
}

// The text of an EDS without the sections whose name starts with one of `drop`.
std::string without(const std::string& eds, const std::vector<std::string>& drop) {
  std::string out;
  bool skip = false;
  for (std::size_t at = 0; at < eds.size();) {
    std::size_t end = eds.find('\n', at);
    if (end == std::string::npos) end = eds.size();
    const std::string line = eds.substr(at, end - at);
    at = end + 1;
    if (!line.empty() && line[0] == '[') {
      skip = false;
      for (const auto& d : drop) skip = skip || line.rfind("[" + d, 0) == 0;
    }
    if (!skip) out += line + "\n";
  }
  return out;
}
}  // namespace

TEST(Eds, GivenTheEmulatorBuiltFromTheEdsThenItServesEveryObjectWithItsDefaultValue) {
  can::eds::Dictionary d;
  CHECK_TRUE(can::eds::load(kEds, d).ok());
  sim::DriveEmulator drive{5, sim::JointPlantLimits{}, 0.0};
  const hal::Result<> loaded = drive.load_dictionary(d);
  CHECK_TEXT(loaded.ok(), loaded.message().c_str());
  LastFrame rec;
  drive.power_on(0, rec);
  CHECK_EQUAL(d.entries.size(), drive.dictionary().size());
  int numbers = 0, strings = 0;
  for (const can::eds::Entry& e : d.entries) {
    const co::SdoFrame r = upload(drive, rec, e.index, e.subindex);
    CHECK_TEXT(r.kind == co::SdoFrameKind::kInitUploadResponse, e.section.c_str());
    if (e.index == 0x6041) continue;  // the statusword reports the power state (Switch on disabled, remote)
    if (can::eds::type_size(e.data_type) == 0) {
      // VISIBLE_STRING: expedited up to 4 bytes, else its length (the segments are test_can_sdo's)
      const std::size_t n = r.expedited ? r.len : r.value;
      CHECK_EQUAL_TEXT(e.default_value.size(), n, e.section.c_str());
      ++strings;
      continue;
    }
    const hal::Result<std::uint32_t> want = can::eds::default_number(d, e, 5);
    CHECK_TEXT(want.ok(), want.message().c_str());
    CHECK_EQUAL_TEXT(want.value(), r.value, e.section.c_str());
    ++numbers;
  }
  CHECK_EQUAL(2, strings);  // 0x1008, 0x2000
  CHECK_EQUAL(static_cast<int>(d.entries.size()) - 1, numbers + strings);
  CHECK_EQUAL(0x00001005U, upload(drive, rec, 0x1018, 4).value);  // $NODEID+0x00001000
}

TEST(Eds, GivenAnEdsWithoutAnObjectThenTheEmulatorDoesNotServeItAndTheMasterStopsThere) {
  const std::string text = without(read_file(kEds), {"6502", "2100", "1A03"});
  const std::string path = tmp.write("lean.eds", text);
  can::eds::Dictionary d;
  CHECK_TRUE(can::eds::load(path, d).ok());
  sim::DriveEmulator drive{1, sim::JointPlantLimits{}, 0.0};
  CHECK_TRUE(drive.load_dictionary(d).ok());
  LastFrame rec;
  drive.power_on(0, rec);
  co::SdoFrame r = upload(drive, rec, 0x6502, 0);
  CHECK_TRUE(r.kind == co::SdoFrameKind::kAbort);
  CHECK_EQUAL(co::abort_code::kNoObject, r.value);
  CHECK_EQUAL(co::abort_code::kNoObject, upload(drive, rec, 0x1A03, 1).value);
  CHECK_EQUAL(co::abort_code::kNoSubindex, upload(drive, rec, 0x1018, 9).value);
  // 0x2100 cannot be mapped any more: the master's TPDO1 entry is refused with "no object".
  drive.on_frame(co::encode_sdo_request(1, {co::SdoKind::kDownloadRequest, 0x1800, 1, 0x80000181, 4}), 0, rec);
  drive.on_frame(co::encode_sdo_request(1, {co::SdoKind::kDownloadRequest, 0x1A00, 0, 0, 1}), 0, rec);
  drive.on_frame(co::encode_sdo_request(1, {co::SdoKind::kDownloadRequest, 0x1A00, 3, 0x21000010, 4}), 0, rec);
  CHECK_TRUE(co::decode_sdo_frame(rec.last, true, r) == co::Status::kOk);
  CHECK_EQUAL(co::abort_code::kNoObject, r.value);
  // The objects still there answer as before.
  CHECK_EQUAL(0x00020192U, upload(drive, rec, 0x1000, 0).value);
  // The master's start-up check names what is missing before anything is sent.
  const hal::Result<> checked = can::eds::check_plan(d, can::make_config_plan(can::DriveConfig{}));
  CHECK_FALSE(checked.ok());
  STRCMP_EQUAL("[6502sub0] or [6502]", checked.error().field.c_str());
  STRCMP_EQUAL("no such section: the master reads 0x6502:00", checked.error().reason.c_str());
}

TEST(Eds, GivenAnEdsWithOtherDefaultsThenTheEmulatorIsThatDrive) {
  std::string text = read_file(kEds);
  const auto at = text.find("[608Fsub1]");
  const auto dv = text.find("DefaultValue=4096", at);
  CHECK(dv != std::string::npos);
  text.replace(dv, 17, "DefaultValue=131072");
  can::eds::Dictionary d;
  CHECK_TRUE(can::eds::load(tmp.write("other.eds", text), d).ok());
  sim::DriveEmulator drive{2, sim::JointPlantLimits{}, 0.0};
  CHECK_TRUE(drive.load_dictionary(d).ok());
  LastFrame rec;
  drive.power_on(0, rec);
  CHECK_EQUAL(131072U, upload(drive, rec, 0x608F, 1).value);
  CHECK_EQUAL(131072U, drive.factor_group().encoder_increments);
  // A DefaultValue that is no number is an error naming the file, the section and the key.
  const std::string bad = tmp.write("bad_default.eds", "[1017]\nDataType=0x0006\nAccessType=rw\nDefaultValue=often\n");
  CHECK_TRUE(can::eds::load(bad, d).ok());
  const hal::Result<> refused = drive.load_dictionary(d);
  CHECK_FALSE(refused.ok());
  STRCMP_EQUAL(bad.c_str(), refused.error().file.c_str());
  STRCMP_EQUAL("[1017] DefaultValue", refused.error().field.c_str());
  STRCMP_EQUAL("'often': not a number of 2 bytes", refused.error().reason.c_str());
  const std::string big = tmp.write("big_default.eds", "[1017]\nDataType=0x0006\nAccessType=rw\nDefaultValue=70000\n");
  CHECK_TRUE(can::eds::load(big, d).ok());
  CHECK_FALSE(drive.load_dictionary(d).ok());
}
