// The bus budget of docs/can.md, computed from the frames the code actually builds.
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "can/bus_load.hpp"
#include "can/canopen.hpp"
#include "can/mapping.hpp"

#include <CppUTest/TestHarness.h>

using namespace can;

namespace {
struct Bits {
  double nominal = 0;
  double worst = 0;
  void add(const Frame& f, double per_second) {
    nominal += load::frame_bits(f.len) * per_second;
    worst += load::frame_bits_worst(f.len) * per_second;
  }
};

// One control cycle of six drives: RPDO1 x6, SYNC, TPDO1 x6.
void add_cycle(Bits& b, double hz) {
  for (std::uint8_t n = 1; n <= 6; ++n) {
    b.add(map::encode_rpdo1(n, {0x0F, 0}), hz);
    b.add(map::encode_tpdo1(n, {0x0237, 0, 0}), hz);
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
    const int n = map::encode_obstacle(i, 0, box, f);
    for (int k = 0; k < n; ++k) b.add(f[k], hz);
  }
  b.add(map::encode_obstacle_end(0, static_cast<std::uint8_t>(count), 0), hz);
}
}  // namespace

TEST_GROUP(BusBudget){};

TEST(BusBudget, SixDrivesAt500HzFitIn80PercentWorstCase) {
  Bits b;
  add_cycle(b, 500.0);
  add_heartbeats(b);
  char msg[160];
  std::snprintf(msg, sizeof msg, "6 drives @ 500 Hz + heartbeats: %.2f %% nominal, %.2f %% worst-case stuffing",
                load::percent(b.nominal), load::percent(b.worst));
  UT_PRINT(msg);
  DOUBLES_EQUAL(64.59, load::percent(b.nominal), 0.01);
  DOUBLES_EQUAL(78.27, load::percent(b.worst), 0.01);
  CHECK(load::percent(b.worst) < 80.0);
}

TEST(BusBudget, DefaultBudgetBelow60Percent) {
  Bits b;
  add_cycle(b, 250.0);
  add_heartbeats(b);
  add_obstacles(b, 8, 30.0);
  char msg[160];
  std::snprintf(msg, sizeof msg, "6 drives @ 250 Hz + 8 boxes @ 30 Hz + heartbeats: %.2f %% nominal, %.2f %% worst",
                load::percent(b.nominal), load::percent(b.worst));
  UT_PRINT(msg);
  DOUBLES_EQUAL(43.46, load::percent(b.nominal), 0.01);
  DOUBLES_EQUAL(52.70, load::percent(b.worst), 0.01);
  CHECK(load::percent(b.worst) < 60.0);
}

TEST(BusBudget, At500HzTheSensorNeedsItsOwnInterface) {
  Bits b;
  add_cycle(b, 500.0);
  add_heartbeats(b);
  add_obstacles(b, 8, 30.0);
  CHECK(load::percent(b.worst) > 80.0);  // docs/can.md: put the sensor on can1 at 500 Hz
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
                               map::encode_obstacle_end(0, 0, 0)};
  for (std::uint8_t n = 1; n <= 6; ++n) {
    frames.push_back(map::encode_rpdo1(n, {}));
    frames.push_back(map::encode_tpdo1(n, {}));
    frames.push_back(co::encode_emcy({n, 0, 0, {}}));
    frames.push_back(co::encode_heartbeat(n, co::NmtState::kOperational));
    frames.push_back(co::encode_sdo_request(n, {co::SdoKind::kUploadRequest, 0x6061, 0, 0, 0}));
    frames.push_back(co::encode_sdo_response(n, {co::SdoKind::kDownloadResponse, 0x6060, 0, 0, 0}));
  }
  hal::Obstacle box;
  box.shape = hal::ObstacleShape::kBox;
  for (int s = 0; s < hal::kMaxObstacles; ++s) {
    Frame f[4];
    const int n = map::encode_obstacle(s, 0, box, f);
    for (int k = 0; k < n; ++k) frames.push_back(f[k]);
  }
  for (const Frame& f : frames) {
    const auto it = m.find(f.id);
    char msg[64];
    std::snprintf(msg, sizeof msg, "frame 0x%03X (DLC %d) not in can/ivpf.dbc", static_cast<unsigned>(f.id), f.len);
    CHECK_TEXT(it != m.end() && it->second == f.len, msg);
  }
}
