// The drive emulator and its plant on their own, then the master against six emulated drives over an
// in-memory bus: the whole protocol without a kernel, checked against the same golden traces as the
// vcan suite.
#include <cmath>
#include <deque>
#include <limits>
#include <vector>

#include "can/master.hpp"
#include "sim/drive_emulator.hpp"
#include "sim/joint_plant.hpp"
#include "trace.hpp"

#include <CppUTest/TestHarness.h>

using can::Frame;
namespace co = can::co;
using hal::DriveState;

namespace {
struct Rec final : can::FrameSink {
  std::vector<Frame> frames;
  bool send(const Frame& f) noexcept override {
    frames.push_back(f);
    return true;
  }
  const Frame* last(std::uint32_t id) const {
    for (auto it = frames.rbegin(); it != frames.rend(); ++it)
      if (it->id == id) return &*it;
    return nullptr;
  }
};

co::Sdo sdo_reply(sim::DriveEmulator& d, Rec& rec, co::Sdo req) {
  rec.frames.clear();
  d.on_frame(co::encode_sdo_request(d.node(), req), 0, rec);
  std::uint8_t node = 0;
  co::Sdo s{};
  CHECK_TRUE(co::decode_sdo_response(rec.frames.at(0), node, s) == co::Status::kOk);
  return s;
}

sim::DriveEmulator make_drive(double q0 = 1.0, bool continuous = true) {
  sim::JointPlantLimits l;
  l.continuous = continuous;
  l.lower = 0.5;
  l.upper = 1.5;
  l.max_speed = 0.6;
  l.max_accel = 2.0;
  return sim::DriveEmulator{1, l, q0};
}

void operational(sim::DriveEmulator& d, Rec& rec) {
  d.power_on(0, rec);
  d.on_frame(co::encode_nmt(co::NmtCommand::kStart, 1), 0, rec);
  sdo_reply(d, rec, {co::SdoKind::kDownloadRequest, 0x6060, 0, 9, 1});
}

// RPDO with controlword then SYNC: one transition.
void step(sim::DriveEmulator& d, Rec& rec, std::uint16_t cw, std::int32_t target = 0, std::uint64_t t = 0) {
  d.on_frame(can::map::encode_rpdo1(1, {cw, target}), t, rec);
  d.on_frame(co::encode_sync(), t, rec);
}
}  // namespace

TEST_GROUP(JointPlant){};

TEST(JointPlant, FollowsWithAccelAndSpeedLimits) {
  sim::JointPlant p{{true, 0, 0, 0.6, 2.0}, 0.0};
  sim::PlantStep s = p.step(1.0, 0.1);
  CHECK_TRUE(s.speed_limited);
  DOUBLES_EQUAL(0.2, p.velocity(), 1e-12);  // 2 rad/s^2 * 0.1 s
  for (int i = 0; i < 10; ++i) p.step(1.0, 0.1);
  DOUBLES_EQUAL(0.6, p.velocity(), 1e-12);
  p.step(std::numeric_limits<double>::quiet_NaN(), 0.1);
  DOUBLES_EQUAL(0.4, p.velocity(), 1e-12);  // NaN target = 0, decelerating
}

TEST(JointPlant, StopsAtPositionLimit) {
  sim::JointPlant p{{false, 0.0, 0.1, 0.6, 100.0}, 0.05};
  sim::PlantStep s{};
  for (int i = 0; i < 10 && !s.position_limited; ++i) s = p.step(0.5, 0.05);
  CHECK_TRUE(s.position_limited);
  DOUBLES_EQUAL(0.1, p.position(), 0.0);
  DOUBLES_EQUAL(0.0, p.velocity(), 0.0);
}

TEST(JointPlant, LimitsComeFromTheKinematicsModel) {
  const auto l = sim::j2n6s200_plant_limits();
  CHECK_FALSE(l[1].continuous);
  DOUBLES_EQUAL(47.0 * M_PI / 180.0, l[1].lower, 1e-12);
  DOUBLES_EQUAL(36.0 * M_PI / 180.0, l[0].max_speed, 1e-12);
}

TEST_GROUP(DriveEmulator){
  Rec rec;
};

TEST(DriveEmulator, BootsWithBootUpAndAnswersSdo) {
  auto d = make_drive();
  d.power_on(0, rec);
  STRCMP_EQUAL("701", "701");
  CHECK_EQUAL(0x701U, rec.frames.at(0).id);
  CHECK_EQUAL(0x00, rec.frames.at(0).data[0]);
  CHECK_TRUE(sdo_reply(d, rec, {co::SdoKind::kDownloadRequest, 0x6060, 0, 9, 1}).kind == co::SdoKind::kDownloadResponse);
  co::Sdo up = sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x6061, 0, 0, 0});
  CHECK_EQUAL(9U, up.value);
  struct Row { co::Sdo req; std::uint32_t abort; };
  const Row rows[] = {
      {{co::SdoKind::kDownloadRequest, 0x6060, 0, 3, 1}, co::abort_code::kValueRange},
      {{co::SdoKind::kDownloadRequest, 0x6060, 0, 9, 2}, co::abort_code::kLengthMismatch},
      {{co::SdoKind::kDownloadRequest, 0x6061, 0, 9, 1}, co::abort_code::kReadOnly},
      {{co::SdoKind::kUploadRequest, 0x1234, 0, 0, 0}, co::abort_code::kNoObject},
      {{co::SdoKind::kUploadRequest, 0x1016, 2, 0, 0}, co::abort_code::kNoSubindex},
      {{co::SdoKind::kDownloadRequest, 0x1006, 0, 10, 4}, co::abort_code::kValueRange},
  };
  for (const Row& r : rows) {
    const co::Sdo s = sdo_reply(d, rec, r.req);
    CHECK_TRUE(s.kind == co::SdoKind::kAbort);
    CHECK_EQUAL(r.abort, s.value);
  }
}

TEST(DriveEmulator, WalksOneTransitionPerSyncAndIgnoresShortcuts) {
  auto d = make_drive();
  operational(d, rec);
  CHECK_TRUE(d.state() == DriveState::kSwitchOnDisabled);
  step(d, rec, 0x0F);  // enable straight from switch on disabled: ignored
  CHECK_TRUE(d.state() == DriveState::kSwitchOnDisabled);
  step(d, rec, 0x06);
  CHECK_TRUE(d.state() == DriveState::kReadyToSwitchOn);
  step(d, rec, 0x07);
  CHECK_TRUE(d.state() == DriveState::kSwitchedOn);
  step(d, rec, 0x0F);
  CHECK_TRUE(d.state() == DriveState::kOperationEnabled);
  const Frame* t = rec.last(0x181);
  CHECK(t != nullptr);
  CHECK_EQUAL(8, t->len);
  CHECK_TRUE(can::cia402::decode_state(get_u16(*t, 0)) == DriveState::kOperationEnabled);
}

TEST(DriveEmulator, IntegratesTargetVelocityAndQuickStops) {
  auto d = make_drive();
  operational(d, rec);
  for (int cw : {0x06, 0x07, 0x0F}) step(d, rec, static_cast<std::uint16_t>(cw));
  for (int i = 0; i < 100; ++i) step(d, rec, 0x0F, 300000);  // 0.3 rad/s for 0.4 s
  DOUBLES_EQUAL(0.3, d.plant().velocity(), 1e-9);
  CHECK(d.plant().position() > 1.09);
  step(d, rec, 0x02);
  CHECK_TRUE(d.state() == DriveState::kQuickStopActive);
  for (int i = 0; i < 60; ++i) step(d, rec, 0x02);
  CHECK_TRUE(d.state() == DriveState::kSwitchOnDisabled);
  DOUBLES_EQUAL(0.0, d.plant().velocity(), 1e-12);
}

TEST(DriveEmulator, PositionLimitGivesEmcyAndFault) {
  auto d = make_drive(1.49, false);
  operational(d, rec);
  for (int cw : {0x06, 0x07, 0x0F}) step(d, rec, static_cast<std::uint16_t>(cw));
  for (int i = 0; i < 100; ++i) step(d, rec, 0x0F, 500000);
  const Frame* e = rec.last(0x081);
  CHECK(e != nullptr);
  CHECK_EQUAL(co::emcy::kPositionLimit, get_u16(*e, 0));
  CHECK_TRUE(d.state() == DriveState::kFault);
  step(d, rec, 0x80);  // fault reset edge
  CHECK_TRUE(d.state() == DriveState::kSwitchOnDisabled);
}

TEST(DriveEmulator, LostMasterHeartbeatGivesEmcyAndFault) {
  auto d = make_drive();
  operational(d, rec);
  sdo_reply(d, rec, {co::SdoKind::kDownloadRequest, 0x1016, 1, (0x7FU << 16) | 150U, 4});
  for (int cw : {0x06, 0x07, 0x0F}) step(d, rec, static_cast<std::uint16_t>(cw));
  d.on_frame(co::encode_heartbeat(0x7F, co::NmtState::kOperational), 1000, rec);
  d.process(100000, rec);
  CHECK_TRUE(d.state() == DriveState::kOperationEnabled);
  d.process(200000, rec);
  const Frame* e = rec.last(0x081);
  CHECK(e != nullptr);
  CHECK_EQUAL(co::emcy::kHeartbeat, get_u16(*e, 0));
  CHECK(d.state() == DriveState::kFaultReactionActive || d.state() == DriveState::kFault);
}

TEST(DriveEmulator, InjectedFaults) {
  auto d = make_drive();
  operational(d, rec);
  d.inject(sim::DriveFault::kCorruptPdo, 0, rec);
  step(d, rec, 0x06);
  CHECK_EQUAL(5, rec.last(0x181)->len);
  d.inject(sim::DriveFault::kFault, 0, rec);
  CHECK_EQUAL(co::emcy::kTemperature, get_u16(*rec.last(0x081), 0));
  d.inject(sim::DriveFault::kSilent, 0, rec);
  rec.frames.clear();
  step(d, rec, 0x06);
  d.process(10000000, rec);
  CHECK_EQUAL(0U, rec.frames.size());
  d.inject(sim::DriveFault::kNone, 0, rec);
  step(d, rec, 0x00);
  CHECK_TRUE(d.state() == DriveState::kFault);
  step(d, rec, 0x80);
  CHECK_TRUE(d.state() == DriveState::kSwitchOnDisabled);
}

TEST(DriveEmulator, MalformedFramesAreCountedNotFatal) {
  auto d = make_drive();
  operational(d, rec);
  Frame bad = can::map::encode_rpdo1(1, {0x06, 0});
  bad.len = 3;
  d.on_frame(bad, 0, rec);
  CHECK_EQUAL(co::emcy::kPdoLength, get_u16(*rec.last(0x081), 0));
  Frame nmt = co::encode_nmt(co::NmtCommand::kStart, 1);
  nmt.data[0] = 0x55;
  d.on_frame(nmt, 0, rec);
  Frame sdo = co::encode_sdo_request(1, {co::SdoKind::kUploadRequest, 0x6061, 0, 0, 0});
  sdo.data[0] = 0xE0;
  d.on_frame(sdo, 0, rec);
  CHECK_EQUAL(3U, d.bad_frames());
  sim::DriveFault f{};
  CHECK_FALSE(sim::parse_fault("explode", f));
  CHECK_TRUE(sim::parse_fault("freeze-position", f));
}

// ---- master + six emulated drives over an in-memory bus ----------------------------------------

namespace {
struct MemoryLoop {
  struct Q final : can::FrameSink {
    std::deque<Frame> q;
    bool send(const Frame& f) noexcept override {
      q.push_back(f);
      return true;
    }
  };
  can::BusMaster master;
  sim::DriveBank bank;
  Q to_bank, to_master;
  cantest::Trace trace;
  std::uint64_t t = 1000000;

  MemoryLoop() { bank.power_on(t, to_master); to_master.q.clear(); }
  void deliver() {
    while (!to_bank.q.empty()) {
      const Frame f = to_bank.q.front();
      to_bank.q.pop_front();
      trace.add(f);
      bank.on_frame(f, t, to_master);
    }
    bank.process(t, to_master);
    while (!to_master.q.empty()) {
      const Frame f = to_master.q.front();
      to_master.q.pop_front();
      trace.add(f);
      master.on_frame(f, t);
    }
  }
  void cycle() {
    master.cycle(t, to_bank);
    deliver();
    t += master.config().cycle_us;
  }
};
}  // namespace

TEST_GROUP(MasterWithEmulatedDrives){
  MemoryLoop loop;
};

TEST(MasterWithEmulatedDrives, EnableSequenceMatchesGoldenTrace) {
  loop.master.start(loop.t);
  loop.master.request(hal::DriveRequest::kEnable);
  int cycles = 0;
  while (!loop.master.all_in(DriveState::kOperationEnabled) && cycles < 100) {
    loop.cycle();
    ++cycles;
  }
  CHECK_TRUE(loop.master.all_in(DriveState::kOperationEnabled));
  const std::string diff = cantest::check_golden("enable_sequence.log", loop.trace.text());
  CHECK_TEXT(diff.empty(), diff.c_str());
  // One SYNC cycle with targets.
  loop.trace.lines.clear();
  hal::JointCommand cmd;
  cmd.velocity_rad_s = {0.1, -0.1, 0.2, -0.2, 0.3, -0.3};
  loop.master.write(cmd);
  loop.cycle();
  const std::string diff2 = cantest::check_golden("sync_cycle.log", loop.trace.text());
  CHECK_TEXT(diff2.empty(), diff2.c_str());
}

TEST(MasterWithEmulatedDrives, FollowsCommandsAndReactsToFaults) {
  loop.master.start(loop.t);
  loop.master.request(hal::DriveRequest::kEnable);
  for (int i = 0; i < 30; ++i) loop.cycle();
  CHECK_TRUE(loop.master.all_in(DriveState::kOperationEnabled));
  hal::JointCommand cmd;
  cmd.velocity_rad_s = {0.2, 0.2, 0.2, 0.2, 0.2, 0.2};
  hal::JointBusFeedback fb0, fb;
  loop.master.read(fb0);
  for (int i = 0; i < 100; ++i) {
    loop.master.write(cmd);
    loop.cycle();
  }
  loop.master.read(fb);
  for (int j = 0; j < 6; ++j) {
    const auto& a = fb.joints[static_cast<std::size_t>(j)];
    CHECK_TRUE(a.fresh);
    DOUBLES_EQUAL(0.2, a.velocity_rad_s, 1e-3);
    CHECK(a.position_rad > fb0.joints[static_cast<std::size_t>(j)].position_rad + 0.05);
  }
  // drive 3 to Fault: EMCY seen, state Fault, reset brings it back.
  loop.bank.inject(3, sim::DriveFault::kFault, loop.t, loop.to_master);
  for (int i = 0; i < 100 && loop.master.drive(2).state() != DriveState::kFault; ++i) loop.cycle();
  CHECK_TRUE(loop.master.drive(2).state() == DriveState::kFault);
  CHECK_EQUAL(co::emcy::kTemperature, loop.master.drive(2).last_emcy());
  loop.master.request(hal::DriveRequest::kFaultReset, 2);
  for (int i = 0; i < 10; ++i) loop.cycle();
  CHECK_TRUE(loop.master.drive(2).state() == DriveState::kOperationEnabled);
}
