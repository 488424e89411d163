// The bus budget of docs/can.md, computed from the frames the code actually builds.
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "can/master/bus_load.hpp"
#include "can/protocol/candump.hpp"
#include "can/protocol/canopen.hpp"
#include "can/protocol/mapping.hpp"

#include <CppUTest/TestHarness.h>

namespace co = can::co;
namespace master = can::master;
using namespace can::co;

namespace {
struct Bits {
  double nominal = 0;
  double worst = 0;
  void add(const Frame& f, double per_second) {
    nominal += master::frame_bits(f.len) * per_second;
    worst += master::frame_bits_worst(f.len) * per_second;
  }
};

// One control cycle of six drives: RPDO1 x6, SYNC, TPDO1 x6.
void add_cycle(Bits& b, double hz) {
  for (std::uint8_t n = 1; n <= 6; ++n) {
    b.add(co::encode_rpdo1(n, {0x0F, 0}), hz);
    b.add(co::encode_tpdo1(n, {0x0237, 0, 0}), hz);
  }
  b.add(co::encode_sync(), hz);
}
// Heartbeats: the master's every 50 ms, each drive's every 100 ms.
void add_heartbeats(Bits& b) {
  b.add(co::encode_heartbeat(0x7F, co::NmtState::kOperational), 20.0);
  for (std::uint8_t n = 1; n <= 6; ++n) b.add(co::encode_heartbeat(n, co::NmtState::kOperational), 10.0);
}
// `count` boxes (the largest obstacle: 4 frames) and the list end, at `hz`.
void add_obstacles(Bits& b, int count, double hz) {
  hal::Obstacle box;
  box.shape = hal::ObstacleShape::kBox;
  box.size_m = {0.1, 0.1, 0.1};
  for (int i = 0; i < count; ++i) {
    Frame f[4];
    const int n = co::encode_obstacle(i, 0, box, f);
    for (int k = 0; k < n; ++k) b.add(f[k], hz);
  }
  b.add(co::encode_obstacle_end(0, static_cast<std::uint8_t>(count), 0), hz);
}
}  // namespace

TEST_GROUP(BusBudget){};

TEST(BusBudget, SixDrivesAt500HzFitIn80PercentWorstCase) {
  Bits b;
  add_cycle(b, 500.0);
  add_heartbeats(b);
  char msg[160];
  std::snprintf(msg, sizeof msg, "6 drives @ 500 Hz + heartbeats: %.2f %% nominal, %.2f %% worst-case stuffing",
                master::percent(b.nominal), master::percent(b.worst));
  UT_PRINT(msg);
  DOUBLES_EQUAL(64.59, master::percent(b.nominal), 0.01);
  DOUBLES_EQUAL(78.27, master::percent(b.worst), 0.01);
  CHECK(master::percent(b.worst) < 80.0);
}

TEST(BusBudget, DefaultBudgetBelow60Percent) {
  Bits b;
  add_cycle(b, 250.0);
  add_heartbeats(b);
  add_obstacles(b, 8, 30.0);
  char msg[160];
  std::snprintf(msg, sizeof msg, "6 drives @ 250 Hz + 8 boxes @ 30 Hz + heartbeats: %.2f %% nominal, %.2f %% worst",
                master::percent(b.nominal), master::percent(b.worst));
  UT_PRINT(msg);
  DOUBLES_EQUAL(43.50, master::percent(b.nominal), 0.01);  // the list end of sensor protocol v2: 8 bytes
  DOUBLES_EQUAL(52.76, master::percent(b.worst), 0.01);
  CHECK(master::percent(b.worst) < 60.0);
}

TEST(BusBudget, At500HzTheSensorNeedsItsOwnInterface) {
  Bits b;
  add_cycle(b, 500.0);
  add_heartbeats(b);
  add_obstacles(b, 8, 30.0);
  CHECK(master::percent(b.worst) > 80.0);  // docs/can.md: put the sensor on can1 at 500 Hz
}

// ---- can/ivpf.dbc describes every frame the code builds ----------------------------------------

namespace {
std::map<std::uint32_t, int> dbc_messages() {
  std::map<std::uint32_t, int> m;
  std::ifstream in(IVPF_DBC_PATH);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("BO_ ", 0) != 0) continue;
    std::istringstream ss(line.substr(4));
    std::uint32_t id = 0;
    std::string name;
    int dlc = -1;
    ss >> id >> name >> dlc;
    m[id] = dlc;
  }
  return m;
}
}  // namespace

TEST_GROUP(Dbc){};

TEST(Dbc, EveryFrameOfTheBusIsDescribedWithItsLength) {
  const auto m = dbc_messages();
  CHECK(m.size() > 100U);
  std::vector<Frame> frames = {co::encode_nmt(co::NmtCommand::kStart, 1), co::encode_sync(),
                               co::encode_heartbeat(0x7F, co::NmtState::kOperational),
                               co::encode_obstacle_end(0, 0, 0)};
  for (std::uint8_t n = 1; n <= 6; ++n) {
    frames.push_back(co::encode_rpdo1(n, {}));
    frames.push_back(co::encode_tpdo1(n, {}));
    frames.push_back(co::encode_emcy({n, 0, 0, {}}));
    frames.push_back(co::encode_heartbeat(n, co::NmtState::kOperational));
    frames.push_back(co::encode_sdo_request(n, {co::SdoKind::kUploadRequest, 0x6061, 0, 0, 0}));
    frames.push_back(co::encode_sdo_response(n, {co::SdoKind::kDownloadResponse, 0x6060, 0, 0, 0}));
  }
  hal::Obstacle box;
  box.shape = hal::ObstacleShape::kBox;
  for (int s = 0; s < hal::kMaxObstacles; ++s) {
    Frame f[4];
    const int n = co::encode_obstacle(s, 0, box, f);
    for (int k = 0; k < n; ++k) frames.push_back(f[k]);
  }
  for (const Frame& f : frames) {
    const auto it = m.find(f.id);
    char msg[64];
    std::snprintf(msg, sizeof msg, "frame 0x%03X (DLC %d) not in can/ivpf.dbc", static_cast<unsigned>(f.id), f.len);
    CHECK_TEXT(it != m.end() && it->second == f.len, msg);
  }
}

// ---- the worst single cycle: every heartbeat in the same cycle ------------------------------------

namespace {
// Bits on the wire in one cycle: the control frames, every node's heartbeat, and `boxes` obstacles.
Bits one_cycle(int boxes) {
  Bits b;
  add_cycle(b, 1.0);
  b.add(co::encode_heartbeat(0x7F, co::NmtState::kOperational), 1.0);
  for (std::uint8_t n = 1; n <= 6; ++n) b.add(co::encode_heartbeat(n, co::NmtState::kOperational), 1.0);
  if (boxes > 0) add_obstacles(b, boxes, 1.0);
  return b;
}
}  // namespace

TEST(BusBudget, GivenAllSevenHeartbeatsInOneCycleThen500HzOverrunsItsCycleAt1Mbit) {
  const Bits b = one_cycle(0);
  char msg[200];
  std::snprintf(msg, sizeof msg, "worst 2 ms cycle (6 RPDO1 + SYNC + 6 TPDO1 + 7 heartbeats): %.0f us nominal, %.0f us worst",
                b.nominal, b.worst);
  UT_PRINT(msg);
  DOUBLES_EQUAL(1668.0, b.nominal, 0.5);  // 1 bit = 1 us at 1 Mbit/s
  DOUBLES_EQUAL(2010.0, b.worst, 0.5);
  CHECK(b.worst > 2000.0);  // docs/can.md: at 500 Hz stagger the heartbeats or lengthen them
}

TEST(BusBudget, GivenAllHeartbeatsAndAFullSensorBurstInOneCycleThenTheBurstSpillsButControlFramesFit) {
  const Bits all = one_cycle(8);
  const Bits control = one_cycle(0);
  char msg[200];
  std::snprintf(msg, sizeof msg, "worst 4 ms cycle (+ 8 boxes of the sensor in one burst): %.0f us nominal, %.0f us worst",
                all.nominal, all.worst);
  UT_PRINT(msg);
  DOUBLES_EQUAL(5331.0, all.nominal, 0.5);
  DOUBLES_EQUAL(6465.0, all.worst, 0.5);
  // The sensor's COB-IDs (0x680-0x6C0) lose arbitration to every control frame (0x080-0x206) and
  // win it against the heartbeats (0x701-0x77F): the control frames go first and fit the 4 ms even
  // in the worst case; the burst and the heartbeats behind it slip into the next cycle.
  CHECK(control.worst < 4000.0);
  CHECK(all.worst > 4000.0);
}

TEST(BusBudget, GivenTheVendorDefaultMappingThenTheSkippedConfigurationIsVisibleOnTheBus) {
  // A master that skips the PDO configuration: per drive and SYNC the default event-driven TPDO1
  // (statusword, 2 bytes) and TPDO2 (statusword + mode display, 3 bytes) when they change, and the
  // master's 6-byte RPDO1 that the default 2-byte RPDO1 reports as too long (EMCY 0x8220, once).
  Frame t1, t2;
  t1.len = 2;
  t2.len = 3;
  Bits b;
  for (int n = 0; n < 6; ++n) {
    b.add(t1, 1.0);
    b.add(t2, 1.0);
  }
  char msg[160];
  std::snprintf(msg, sizeof msg, "default mapping, every drive changing at once: %.0f us nominal, %.0f us worst", b.nominal,
                b.worst);
  UT_PRINT(msg);
  DOUBLES_EQUAL(6.0 * (63 + 71), b.nominal, 0.5);
  DOUBLES_EQUAL(6.0 * (75 + 85), b.worst, 0.5);
}

// ---- the DBC decodes the golden frames to the codecs' values --------------------------------------

namespace {
struct DbcSignal {
  std::string name;
  int mux = -1;  // -1 plain, -2 the multiplexor, else the multiplexor value that selects it
  int start = 0, length = 0;
  bool is_signed = false;
  double factor = 1, offset = 0;
};
struct Dbc {
  std::map<std::uint32_t, std::vector<DbcSignal>> signals;
  std::map<std::string, std::map<long, std::string>> values;  // "id:signal" -> value -> text
};

// Enough of the DBC grammar for this file: BO_, SG_ (Intel byte order only), VAL_.
Dbc read_dbc() {
  Dbc d;
  std::ifstream in(IVPF_DBC_PATH);
  std::string line;
  std::uint32_t id = 0;
  while (std::getline(in, line)) {
    if (line.rfind("BO_ ", 0) == 0) {
      std::istringstream ss(line.substr(4));
      ss >> id;
    } else if (line.rfind(" SG_ ", 0) == 0) {
      DbcSignal s;
      std::istringstream ss(line.substr(5));
      std::string tok;
      ss >> s.name >> tok;
      if (tok == "M") {
        s.mux = -2;
        ss >> tok;
      } else if (tok.size() > 1 && tok[0] == 'm') {
        s.mux = std::stoi(tok.substr(1));
        ss >> tok;
      }
      ss >> tok;  // start|length@1+
      std::sscanf(tok.c_str(), "%d|%d@1", &s.start, &s.length);
      s.is_signed = tok.back() == '-';
      ss >> tok;  // (factor,offset)
      std::sscanf(tok.c_str(), "(%lf,%lf)", &s.factor, &s.offset);
      d.signals[id].push_back(s);
    } else if (line.rfind("VAL_ ", 0) == 0) {
      std::istringstream ss(line.substr(5));
      std::uint32_t vid = 0;
      std::string sig;
      ss >> vid >> sig;
      long v = 0;
      std::string text;
      while (ss >> v) {
        ss >> std::ws;
        std::getline(ss, text, '"');
        std::getline(ss, text, '"');
        d.values[std::to_string(vid) + ":" + sig][v] = text;
      }
    }
  }
  return d;
}

double raw(const Frame& f, const DbcSignal& s) {
  std::uint64_t v = 0;
  for (int b = 0; b < s.length; ++b) {
    const int bit = s.start + b;
    const unsigned byte = f.data[static_cast<std::size_t>(bit / 8)];
    if (((byte >> static_cast<unsigned>(bit % 8)) & 1U) != 0U) v |= std::uint64_t{1} << b;
  }
  if (s.is_signed && s.length < 64 && ((v >> (s.length - 1)) & 1U) != 0) {
    return static_cast<double>(static_cast<std::int64_t>(v | (~std::uint64_t{0} << s.length)));
  }
  return static_cast<double>(v);
}

// The frame decoded through the DBC: signal name -> physical value (multiplexed signals only when
// selected).
std::map<std::string, double> decode(const Dbc& d, const Frame& f) {
  std::map<std::string, double> out;
  const auto it = d.signals.find(f.id);
  if (it == d.signals.end()) return out;
  long mux = -1;
  for (const DbcSignal& s : it->second)
    if (s.mux == -2) mux = static_cast<long>(raw(f, s));
  for (const DbcSignal& s : it->second) {
    if (s.mux >= 0 && s.mux != mux) continue;
    out[s.name] = raw(f, s) * s.factor + s.offset;
  }
  return out;
}

std::vector<Frame> golden_frames(const char* name) {
  std::vector<Frame> v;
  std::ifstream in(std::string{IVPF_GOLDEN_DEFAULT_DIR} + "/" + name);
  std::string line;
  while (std::getline(in, line)) {
    Frame f;
    std::uint64_t t = 0;
    if (parse_candump(line.c_str(), f, t)) v.push_back(f);
  }
  return v;
}
}  // namespace

TEST(Dbc, GivenTheGoldenTracesThenTheDbcDecodesPdosSdosAndStatesAsTheCodecsDo) {
  const Dbc d = read_dbc();
  int tpdos = 0, rpdos = 0, sdos = 0, states = 0;
  for (const char* file : {"enable_sequence.log", "sync_cycle.log", "drive_fault.log"}) {
    const std::vector<Frame> frames = golden_frames(file);
    CHECK(frames.size() > 10);
    for (const Frame& f : frames) {
      const auto sig = decode(d, f);
      std::uint8_t node = 0;
      const std::string n = std::to_string(f.id & 0x7FU);
      co::Tpdo1 t{};
      co::Rpdo1 r{};
      co::Sdo s{};
      if (co::decode_tpdo1(f, node, t) == co::Status::kOk) {
        DOUBLES_EQUAL(t.statusword, sig.at("Statusword_N" + n), 0.0);
        DOUBLES_EQUAL(t.position * co::kPositionUnitRad, sig.at("PositionActual_N" + n), 1e-12);
        DOUBLES_EQUAL(t.velocity * co::kVelocity16UnitRadS, sig.at("VelocityActual_N" + n), 1e-12);
        // The state bits through the value table, as the codec decodes them (bit 4 set: + 16).
        const long st = static_cast<long>(sig.at("StatusState_N" + n)) & ~16L;
        const auto& table = d.values.at(std::to_string(f.id) + ":StatusState_N" + n);
        CHECK_TEXT(table.count(st & 0x6F) == 1 || table.count(st & 0x4F) == 1, ("state " + std::to_string(st)).c_str());
        ++tpdos;
      } else if (co::decode_rpdo1(f, node, r) == co::Status::kOk) {
        DOUBLES_EQUAL(r.controlword, sig.at("Controlword_N" + n), 0.0);
        DOUBLES_EQUAL(r.target_velocity * co::kVelocityUnitRadS, sig.at("TargetVelocity_N" + n), 1e-12);
        CHECK_EQUAL(1U, d.values.at(std::to_string(f.id) + ":Controlword_N" + n).count(r.controlword));
        ++rpdos;
      } else if (co::decode_sdo_request(f, node, s) == co::Status::kOk ||
                 co::decode_sdo_response(f, node, s) == co::Status::kOk) {
        const bool rx = f.id >= co::kSdoRxBase;
        const std::string dir = rx ? "_RX_N" : "_TX_N";
        DOUBLES_EQUAL(s.index, sig.at("SdoIndex" + dir + n), 0.0);
        DOUBLES_EQUAL(s.subindex, sig.at("SdoSubindex" + dir + n), 0.0);
        const char* data = s.size == 1 ? "SdoData8" : s.size == 2 ? "SdoData16" : "SdoData32";
        if (s.kind == co::SdoKind::kDownloadRequest || s.kind == co::SdoKind::kUploadResponse) {
          DOUBLES_EQUAL(s.value, sig.at(data + dir + n), 0.0);
        }
        CHECK_EQUAL(1U, d.values.at(std::to_string(f.id) + ":SdoCommand" + dir + n).count(f.data[0]));
        ++sdos;
      } else if (f.id > co::kHeartbeatBase && f.id <= co::kHeartbeatBase + 6) {
        CHECK_EQUAL(1U, d.values.at(std::to_string(f.id) + ":NmtState_N" + n).count(f.data[0]));
        ++states;
      }
    }
  }
  char msg[160];
  std::snprintf(msg, sizeof msg, "DBC = codecs on %d TPDO1, %d RPDO1, %d SDO, %d boot-up frames", tpdos, rpdos, sdos, states);
  UT_PRINT(msg);
  CHECK(tpdos > 30);
  CHECK(rpdos > 30);
  CHECK_EQUAL(6 * 41 * 2, sdos);  // 41 transfers per drive, request and answer
  CHECK_EQUAL(6, states);
}

// ---- the start-up load check of ivpf-fw: the worst cycle of the configured bus --------------------

TEST(BusBudget, GivenTheDefaultBusAt1MbitThenTheWorstCycleFitsAndAgreesWithTheEncodedFrames) {
  const can::master::BusConfig bus = can::master::default_bus_config();
  const master::CycleLoad c = master::worst_cycle(bus, master::kDefaultBitrate, master::SensorTraffic{});
  const Bits encoded = one_cycle(0);  // the real frames: control + seven heartbeats
  DOUBLES_EQUAL(encoded.worst, c.control.worst + c.heartbeats.worst, 0.0);
  DOUBLES_EQUAL(encoded.nominal, c.control.nominal + c.heartbeats.nominal, 0.0);
  CHECK_EQUAL(7, c.heartbeat_frames);
  // 16 boxes + list end = 65 frames per 33.3 ms list: 7.8 of them in a 4 ms cycle, counted as 8.
  CHECK_EQUAL(8, c.sensor_frames);
  CHECK_EQUAL(8U * 135U, c.sensor.worst);
  CHECK_EQUAL(65U * 135U, c.sensor_burst.worst);
  CHECK_EQUAL(3090U, c.total.worst);
  DOUBLES_EQUAL(3090.0, c.worst_us, 1e-9);
  DOUBLES_EQUAL(2556.0, c.nominal_us, 1e-9);
  CHECK_TRUE(c.fits());
}

TEST(BusBudget, GivenSixDrivesAt500HzAt125kbitThenTheWorstCycleIsRefused) {
  can::master::BusConfig bus = can::master::default_bus_config();
  bus.cycle_us = 2000;
  const master::CycleLoad c = master::worst_cycle(bus, 125000, master::SensorTraffic{});
  CHECK_EQUAL(4, c.sensor_frames);  // 65 x 2 ms / 33.3 ms = 3.9
  CHECK_EQUAL(2010U + 4U * 135U, c.total.worst);
  DOUBLES_EQUAL(8.0 * 2550.0, c.worst_us, 1e-9);  // 8 us per bit
  CHECK_FALSE(c.fits());
  // Without the sensor still 16,080 us, eight cycles' worth.
  const master::CycleLoad lean = master::worst_cycle(bus, 125000, master::SensorTraffic{0.0, 16});
  CHECK_EQUAL(0, lean.sensor_frames);
  DOUBLES_EQUAL(16080.0, lean.worst_us, 1e-9);
  CHECK_FALSE(lean.fits());
}

TEST(BusBudget, GivenSixDrivesAt500HzAt1MbitThenAlignedHeartbeatsOverrunAndNoDriveHeartbeatsFit) {
  can::master::BusConfig bus = can::master::default_bus_config();
  bus.cycle_us = 2000;
  const master::SensorTraffic none{0.0, 16};
  const master::CycleLoad aligned = master::worst_cycle(bus, 1000000, none);
  DOUBLES_EQUAL(2010.0, aligned.worst_us, 1e-9);  // the overrun of docs/can.md
  CHECK_FALSE(aligned.fits());
  for (auto& d : bus.drives) d.producer_heartbeat_ms = 0;  // only the master's heartbeat left
  const master::CycleLoad lean = master::worst_cycle(bus, 1000000, none);
  CHECK_EQUAL(1, lean.heartbeat_frames);
  DOUBLES_EQUAL(1555.0 + 65.0, lean.worst_us, 1e-9);
  CHECK_TRUE(lean.fits());
}

TEST(BusBudget, GivenOnlyCia301RatesThenTheyAreStandardAndOthersAreNot) {
  CHECK_EQUAL(8U, sizeof master::kStandardBitrates / sizeof master::kStandardBitrates[0]);
  CHECK_TRUE(master::is_standard_bitrate(10000));
  CHECK_TRUE(master::is_standard_bitrate(800000));
  CHECK_TRUE(master::is_standard_bitrate(1000000));
  CHECK_FALSE(master::is_standard_bitrate(100000));
  CHECK_FALSE(master::is_standard_bitrate(0));
  CHECK_FALSE(master::is_standard_bitrate(1000001));
}

// A drive with the standard feedback sends two 6-byte TPDOs per SYNC (0x6041 + 0x6064; 0x606C +
// 0x603F) instead of one 8-byte TPDO1: the worst cycle counts what each drive's plan maps.
TEST(BusBudget, GivenDrivesWithTheStandardFeedbackThenEachCountsTwoSixByteTpdos) {
  can::master::BusConfig bus = can::master::default_bus_config();
  const can::master::CycleLoad shipped = can::master::worst_cycle(bus, 1000000, {});
  CHECK_EQUAL(6U * 95U + 47U + 6U * 111U, shipped.control.nominal);  // 47 + 8n bits: 1,283
  for (auto& d : bus.drives) {
    d.velocity_feedback = can::master::VelocityFeedback::kVelocityActual;
    d.error_code_feedback = true;
  }
  const can::master::CycleLoad standard = can::master::worst_cycle(bus, 1000000, {});
  CHECK_EQUAL(6U * 95U + 47U + 12U * 95U, standard.control.nominal);  // 1,757 bits
  CHECK_EQUAL(6U * 115U + 55U + 12U * 115U, standard.control.worst);  // stuffing floor((34 + 8n - 1) / 4)
  bus.drives[2].error_code_feedback = false;  // a TPDO2 of 0x606C alone: 4 bytes
  CHECK_EQUAL(6U * 95U + 47U + 11U * 95U + 79U, can::master::worst_cycle(bus, 1000000, {}).control.nominal);
}
