// The drive emulator and its plant on their own, then the master against six emulated drives over an
// in-memory bus: the whole protocol without a kernel, checked against the same golden traces as the
// vcan suite.
#include <cmath>
#include <deque>
#include <limits>
#include <string>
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

// The master's whole configuration (can::make_config_plan) over SDO: every download accepted,
// every upload answered.
void configure_like_master(sim::DriveEmulator& d, Rec& rec) {
  can::DriveConfig c;
  c.node = d.node();
  const can::ConfigPlan plan = can::make_config_plan(c);
  for (int i = 0; i < plan.count; ++i) {
    const can::ConfigStep& st = plan.steps[static_cast<std::size_t>(i)];
    const co::Sdo r = sdo_reply(d, rec, {st.kind, st.index, st.subindex, st.value, st.size});
    const co::SdoKind want = st.kind == co::SdoKind::kUploadRequest ? co::SdoKind::kUploadResponse
                                                                     : co::SdoKind::kDownloadResponse;
    CHECK_TEXT(r.kind == want, ("step " + std::to_string(i) + " refused: " + co::abort_text(r.value)).c_str());
  }
}

void operational(sim::DriveEmulator& d, Rec& rec) {
  d.power_on(0, rec);
  configure_like_master(d, rec);
  d.on_frame(co::encode_nmt(co::NmtCommand::kStart, 1), 0, rec);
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

TEST(DriveEmulator, GivenNoConfigurationWhenOperationalThenVendorDefaultPdosAreSent) {
  auto d = make_drive();
  d.power_on(0, rec);
  sdo_reply(d, rec, {co::SdoKind::kDownloadRequest, 0x6060, 0, 9, 1});
  d.on_frame(co::encode_nmt(co::NmtCommand::kStart, 1), 0, rec);
  rec.frames.clear();
  step(d, rec, 0x06, 0);
  // Event-driven default TPDO1 (statusword only) and TPDO2 (statusword + modes display).
  const Frame* t1 = rec.last(0x181);
  CHECK(t1 != nullptr);
  CHECK_EQUAL(2, t1->len);
  CHECK_EQUAL(3, rec.last(0x281)->len);
  // The master's 6-byte RPDO1 against the 2-byte default: processed, EMCY 0x8220 once.
  step(d, rec, 0x07, 0);
  CHECK_EQUAL(0x8220, get_u16(*rec.last(0x081), 0));
  CHECK_TRUE(d.state() == DriveState::kSwitchedOn);
  rec.frames.clear();
  step(d, rec, 0x0F, 0);
  CHECK(rec.last(0x081) == nullptr);
  CHECK(rec.last(0x181) != nullptr);  // statusword changed: event-driven TPDO1 again
  rec.frames.clear();
  step(d, rec, 0x0F, 0);
  CHECK(rec.last(0x181) == nullptr);  // nothing changed: no event
}

TEST(DriveEmulator, GivenMasterConfigurationThenMappingTakesEffectOnlyAsWritten) {
  auto d = make_drive();
  d.power_on(0, rec);
  CHECK_EQUAL(0x181U, d.tpdo(0).cob_id);
  CHECK_EQUAL(1, d.tpdo(0).count);
  configure_like_master(d, rec);
  CHECK_EQUAL(0x181U, d.tpdo(0).cob_id);
  CHECK_EQUAL(3, d.tpdo(0).count);
  CHECK_EQUAL(1, d.tpdo(0).type);
  CHECK_EQUAL(0x21000010U, d.tpdo(0).map[2]);
  CHECK_EQUAL(2, d.rpdo(0).count);
  CHECK_EQUAL(0x80000281U, d.tpdo(1).cob_id);  // unused: disabled
  CHECK_EQUAL(0x80000501U, d.rpdo(3).cob_id);
  CHECK_EQUAL(4, d.interpolation_value());
  CHECK_EQUAL(-3, d.interpolation_index());
  CHECK_EQUAL(2, d.quick_stop_option());
  CHECK_EQUAL(1, d.abort_connection_option());
  d.on_frame(co::encode_nmt(co::NmtCommand::kStart, 1), 0, rec);
  rec.frames.clear();
  step(d, rec, 0x06, 0);
  CHECK_EQUAL(8, rec.last(0x181)->len);
  CHECK(rec.last(0x281) == nullptr);
  // Reset communication restores the vendor default: configure again after every reset.
  d.on_frame(co::encode_nmt(co::NmtCommand::kResetCommunication, 1), 0, rec);
  CHECK_EQUAL(1, d.tpdo(0).count);
  CHECK_EQUAL(0x281U, d.tpdo(1).cob_id);
}

TEST(DriveEmulator, GivenPdoWritesAgainstCia301RulesThenAbortsWithTheirCodes) {
  auto d = make_drive();
  d.power_on(0, rec);
  struct Row { co::Sdo req; std::uint32_t abort; };
  const Row rows[] = {
      {{co::SdoKind::kDownloadRequest, 0x1A00, 0, 0, 1}, co::abort_code::kUnsupportedAccess},   // PDO still valid
      {{co::SdoKind::kDownloadRequest, 0x1800, 1, 0x182, 4}, co::abort_code::kValueRange},      // COB-ID while valid
      {{co::SdoKind::kDownloadRequest, 0x1800, 1, 0x80000181, 4}, 0},                            // disable
      {{co::SdoKind::kDownloadRequest, 0x1A00, 1, 0x60640020, 4}, co::abort_code::kUnsupportedAccess},  // count != 0
      {{co::SdoKind::kDownloadRequest, 0x1A00, 0, 0, 1}, 0},
      {{co::SdoKind::kDownloadRequest, 0x1A00, 1, 0x60640010, 4}, co::abort_code::kNotMappable},  // wrong length
      {{co::SdoKind::kDownloadRequest, 0x1A00, 1, 0x12340010, 4}, co::abort_code::kNoObject},
      {{co::SdoKind::kDownloadRequest, 0x1A00, 1, 0x60640020, 4}, 0},
      {{co::SdoKind::kDownloadRequest, 0x1A00, 2, 0x606C0020, 4}, 0},
      {{co::SdoKind::kDownloadRequest, 0x1A00, 3, 0x60410010, 4}, 0},
      {{co::SdoKind::kDownloadRequest, 0x1A00, 0, 3, 1}, co::abort_code::kPdoTooLong},         // 80 bits
      {{co::SdoKind::kDownloadRequest, 0x1600, 1, 0x60410010, 4}, co::abort_code::kUnsupportedAccess},  // RPDO1 valid
      {{co::SdoKind::kDownloadRequest, 0x1400, 1, 0x80000201, 4}, 0},
      {{co::SdoKind::kDownloadRequest, 0x1600, 0, 0, 1}, 0},
      {{co::SdoKind::kDownloadRequest, 0x1600, 1, 0x60410010, 4}, co::abort_code::kNotMappable},  // read-only
      {{co::SdoKind::kDownloadRequest, 0x1400, 2, 250, 1}, co::abort_code::kValueRange},
      {{co::SdoKind::kDownloadRequest, 0x1400, 1, 0x601, 4}, co::abort_code::kValueRange},     // SDO's COB-ID
  };
  int i = 0;
  for (const Row& r : rows) {
    const co::Sdo s = sdo_reply(d, rec, r.req);
    const std::string where = "row " + std::to_string(i++);
    if (r.abort == 0) {
      CHECK_TEXT(s.kind == co::SdoKind::kDownloadResponse, where.c_str());
    } else {
      CHECK_TEXT(s.kind == co::SdoKind::kAbort, where.c_str());
      CHECK_EQUAL_TEXT(r.abort, s.value, where.c_str());
    }
  }
}

TEST(DriveEmulator, GivenIdentityObjectsThenCia402ServoWithCsv) {
  auto d = make_drive();
  d.power_on(0, rec);
  CHECK_EQUAL(0x00020192U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x1000, 0, 0, 0}).value);
  CHECK_EQUAL(sim::DriveEmulator::kVendorId, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x1018, 1, 0, 0}).value);
  CHECK_EQUAL(0x100U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x6502, 0, 0, 0}).value & 0x100U);
  CHECK_EQUAL(co::abort_code::kReadOnly, sdo_reply(d, rec, {co::SdoKind::kDownloadRequest, 0x1000, 0, 0, 4}).value);
}

TEST(DriveEmulator, GivenLocalModeThenBit9ClearAndControlwordIgnored) {
  auto d = make_drive();
  operational(d, rec);
  step(d, rec, 0x06);
  CHECK_TRUE(d.state() == DriveState::kReadyToSwitchOn);
  d.inject(sim::DriveFault::kLocal, 0, rec);
  step(d, rec, 0x07);
  CHECK_EQUAL(0, get_u16(*rec.last(0x181), 0) & 0x0200);
  CHECK_TRUE(d.state() == DriveState::kReadyToSwitchOn);  // the bus has no say
  d.inject(sim::DriveFault::kNone, 0, rec);
  step(d, rec, 0x07);
  CHECK_EQUAL(0x0200, get_u16(*rec.last(0x181), 0) & 0x0200);
  CHECK_TRUE(d.state() == DriveState::kSwitchedOn);
}

TEST(DriveEmulator, GivenNmtDropOnCommandThenHeartbeatAnnouncesItAndPdosStop) {
  auto d = make_drive();
  operational(d, rec);
  rec.frames.clear();
  d.inject(sim::DriveFault::kPreOperational, 0, rec);
  CHECK_TRUE(d.nmt() == co::NmtState::kPreOperational);
  CHECK_EQUAL(0x7F, rec.last(0x701)->data[0]);
  rec.frames.clear();
  step(d, rec, 0x06);
  CHECK(rec.last(0x181) == nullptr);
  d.on_frame(co::encode_nmt(co::NmtCommand::kStart, 1), 0, rec);
  d.inject(sim::DriveFault::kStopped, 0, rec);
  CHECK_EQUAL(0x04, rec.last(0x701)->data[0]);
  rec.frames.clear();
  d.on_frame(co::encode_sdo_request(1, {co::SdoKind::kUploadRequest, 0x1000, 0, 0, 0}), 0, rec);
  CHECK_EQUAL(0U, rec.frames.size());  // stopped: no SDO either
}

TEST(DriveEmulator, GivenLostMasterThenErrorBehaviourDecidesTheNmtState) {
  auto d = make_drive();
  operational(d, rec);
  for (int cw : {0x06, 0x07, 0x0F}) step(d, rec, static_cast<std::uint16_t>(cw));
  d.on_frame(co::encode_heartbeat(0x7F, co::NmtState::kOperational), 1000, rec);
  d.process(200000, rec);
  CHECK_TRUE(d.nmt() == co::NmtState::kPreOperational);  // 0x1029:1 = 0 as the master wrote
  CHECK_EQUAL(0x7F, rec.last(0x701)->data[0]);
}

TEST(DriveEmulator, GivenFaultResetThenEmcyErrorResetIsSent) {
  auto d = make_drive();
  operational(d, rec);
  d.inject(sim::DriveFault::kFault, 0, rec);
  step(d, rec, 0x00);
  CHECK_TRUE(d.state() == DriveState::kFault);
  step(d, rec, 0x80);
  CHECK_EQUAL(0x0000, get_u16(*rec.last(0x081), 0));
  CHECK_EQUAL(0x00, rec.last(0x081)->data[2]);
}

TEST(DriveEmulator, GivenItsFactorGroupThenPositionVelocityAndTargetsAreInItsUnits) {
  auto d = make_drive(1.0);
  d.power_on(0, rec);
  // Vendor defaults until written: 4096 increments per turn, no gear, rpm.
  CHECK_EQUAL(4096U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x608F, 1, 0, 0}).value);
  CHECK_EQUAL(0x00B44700U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x60A9, 0, 0, 0}).value);
  CHECK_EQUAL(652U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x6064, 0, 0, 0}).value);  // 1 rad x 4096 / 2 pi
  configure_like_master(d, rec);  // 65536 x 100 increments per joint turn, 10^-6 rad/s
  CHECK_EQUAL(1043038U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x6064, 0, 0, 0}).value);
  // Another velocity unit: 10^-3 rpm. A target of 1000 is 1 rpm at the joint.
  CHECK_TRUE(sdo_reply(d, rec, {co::SdoKind::kDownloadRequest, 0x60A9, 0, 0xFDB44700U, 4}).kind ==
             co::SdoKind::kDownloadResponse);
  d.on_frame(co::encode_nmt(co::NmtCommand::kStart, 1), 0, rec);
  for (int cw : {0x06, 0x07, 0x0F}) step(d, rec, static_cast<std::uint16_t>(cw));
  for (int i = 0; i < 50; ++i) step(d, rec, 0x0F, 1000);
  DOUBLES_EQUAL(2.0 * M_PI / 60.0, d.plant().velocity(), 1e-9);
  // 0x606C in 10^-3 rpm, 0x2100 in 10^-1 rpm
  CHECK_EQUAL(1000U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x606C, 0, 0, 0}).value);
  CHECK_EQUAL(10U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x2100, 0, 0, 0}).value);
  // Zero ratios and unknown unit codes are refused with 0x06090030.
  CHECK_EQUAL(co::abort_code::kValueRange, sdo_reply(d, rec, {co::SdoKind::kDownloadRequest, 0x6091, 2, 0, 4}).value);
  CHECK_EQUAL(co::abort_code::kValueRange,
              sdo_reply(d, rec, {co::SdoKind::kDownloadRequest, 0x60A9, 0, 0xFD114700U, 4}).value);
  // Power-on restores the defaults.
  d.power_on(0, rec);
  CHECK_EQUAL(4096U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x608F, 1, 0, 0}).value);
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

  explicit MemoryLoop(const can::BusConfig& c = can::default_bus_config(), const can::FactorGroup* drives = nullptr)
      : master{c} {
    for (int j = 0; drives != nullptr && j < 6; ++j) bank.drive(j).set_factor_defaults(*drives);
    bank.power_on(t, to_master);
    to_master.q.clear();
  }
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
  bool skip_configuration = false;  // PDO configuration never reaches the drives; a stand-in says "done"
  bool skip_units = false;          // the same for the factor group: a master that assumes its units
  void cycle() {
    master.cycle(t, to_bank);
    if (skip_configuration || skip_units) {
      std::deque<Frame> keep;
      for (const Frame& f : to_bank.q) {
        std::uint8_t node = 0;
        co::Sdo s{};
        const bool skipped = co::decode_sdo_request(f, node, s) == co::Status::kOk &&
                             ((skip_configuration && s.index >= 0x1400 && s.index <= 0x1BFF) ||
                              (skip_units && (s.index == 0x608F || s.index == 0x6091 || s.index == 0x60A9)));
        if (!skipped) {
          keep.push_back(f);
          continue;
        }
        to_master.q.push_back(co::encode_sdo_response(node, {co::SdoKind::kDownloadResponse, s.index, s.subindex, 0, 0}));
      }
      to_bank.q = keep;
    }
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
  // 1 reset + 40 SDO transfers + NMT start + 3 controlwords + the TPDO that reports the state.
  CHECK_EQUAL(46, cycles);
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
  for (int i = 0; i < 100 && !loop.master.all_in(DriveState::kOperationEnabled); ++i) loop.cycle();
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

TEST(MasterWithEmulatedDrives, GivenMasterThatSkipsPdoConfigurationThenDrivesNeverReachOperationEnabled) {
  loop.skip_configuration = true;
  loop.master.start(loop.t);
  loop.master.request(hal::DriveRequest::kEnable);
  for (int i = 0; i < 400; ++i) loop.cycle();
  // The vendor default TPDO1 holds the statusword only (2 bytes, sent on change): the master
  // rejects every one, never learns a state, and its 6-byte RPDO1 overruns the default RPDO1.
  CHECK_FALSE(loop.master.all_in(DriveState::kOperationEnabled));
  for (int j = 0; j < 6; ++j) {
    const can::Cia402Drive& d = loop.master.drive(j);
    CHECK_TRUE(d.phase() == can::DrivePhase::kRunning);
    CHECK_TRUE(d.state() == DriveState::kUnknown);
    CHECK(d.counters().bad_frames >= 1);
    CHECK_EQUAL(0x8220, d.last_emcy());  // PDO length exceeded
  }
  hal::JointBusFeedback fb;
  CHECK_FALSE(loop.master.read(fb));
}

TEST(MasterWithEmulatedDrives, GivenDriveDropsToPreOperationalThenLostWithCauseAndRecoveryReBringsItUp) {
  loop.master.start(loop.t);
  loop.master.request(hal::DriveRequest::kEnable);
  for (int i = 0; i < 100 && !loop.master.all_in(DriveState::kOperationEnabled); ++i) loop.cycle();
  loop.bank.inject(4, sim::DriveFault::kPreOperational, loop.t, loop.to_master);
  int cycles = 0;
  while (loop.master.drive(3).state() != DriveState::kLost && cycles < 50) {
    loop.cycle();
    ++cycles;
  }
  CHECK_EQUAL(1, cycles);  // the heartbeat announcing the change arrives within the cycle
  CHECK_TRUE(loop.master.drive(3).link_fault() == can::LinkFault::kPreOperational);
  for (int i = 0; i < 20; ++i) loop.cycle();
  CHECK_TRUE(loop.master.drive(3).state() == DriveState::kLost);  // latched until recovery
  loop.master.request(hal::DriveRequest::kFaultReset);
  loop.master.request(hal::DriveRequest::kEnable);
  cycles = 0;
  while (!loop.master.all_in(DriveState::kOperationEnabled) && cycles < 100) {
    loop.cycle();
    ++cycles;
  }
  CHECK_TRUE(loop.master.all_in(DriveState::kOperationEnabled));
  CHECK_EQUAL(2U, loop.master.drive(3).counters().bring_ups);
  CHECK_EQUAL(1U, loop.master.drive(0).counters().bring_ups);  // the others kept running
  CHECK_EQUAL(42, cycles);  // reset, 40 SDO transfers, NMT start (the drive kept its power state)
}

TEST(MasterWithEmulatedDrives, GivenDriveStoppedOrLocalThenLostWithItsCause) {
  loop.master.start(loop.t);
  loop.master.request(hal::DriveRequest::kEnable);
  for (int i = 0; i < 100 && !loop.master.all_in(DriveState::kOperationEnabled); ++i) loop.cycle();
  loop.bank.inject(2, sim::DriveFault::kStopped, loop.t, loop.to_master);
  loop.bank.inject(5, sim::DriveFault::kLocal, loop.t, loop.to_master);
  loop.cycle();
  CHECK_TRUE(loop.master.drive(1).link_fault() == can::LinkFault::kStopped);
  CHECK_TRUE(loop.master.drive(4).link_fault() == can::LinkFault::kNotRemote);
  CHECK_TRUE(loop.master.drive(4).state() == DriveState::kLost);
  hal::JointBusFeedback fb;
  loop.master.read(fb);
  CHECK_FALSE(fb.joints[4].fresh);
  loop.bank.inject(5, sim::DriveFault::kNone, loop.t, loop.to_master);
  loop.cycle();
  CHECK_TRUE(loop.master.drive(4).link_fault() == can::LinkFault::kNone);  // bit 9 back: no re-bring-up
  CHECK_TRUE(loop.master.drive(4).state() == DriveState::kOperationEnabled);
}

TEST(MasterWithEmulatedDrives, GivenDriveFaultAndResetThenEmcyHistoryHoldsTheCodeAndTheReset) {
  loop.master.start(loop.t);
  loop.master.request(hal::DriveRequest::kEnable);
  for (int i = 0; i < 100 && !loop.master.all_in(DriveState::kOperationEnabled); ++i) loop.cycle();
  loop.bank.inject(1, sim::DriveFault::kFault, loop.t, loop.to_master);
  int cycles = 0;
  while (loop.master.drive(0).state() != DriveState::kFault && cycles < 100) {
    loop.cycle();
    ++cycles;
  }
  CHECK_TRUE(loop.master.drive(0).state() == DriveState::kFault);
  CHECK(cycles <= 2);
  loop.master.request(hal::DriveRequest::kFaultReset, 0);
  for (int i = 0; i < 10; ++i) loop.cycle();
  const can::Cia402Drive& d = loop.master.drive(0);
  CHECK_TRUE(d.state() == DriveState::kOperationEnabled);
  CHECK_EQUAL(2, d.emcy_count());
  CHECK_EQUAL(0x0000, d.emcy(0).code);
  CHECK_EQUAL(co::emcy::kTemperature, d.emcy(1).code);
  CHECK_EQUAL(0, d.last_emcy());
  CHECK_EQUAL(1U, d.counters().emcy);
  CHECK_EQUAL(1U, d.counters().emcy_resets);
}

// ---- golden traces of the faults (also decoded by tshark: tests/can/tshark_golden.sh) ----------

namespace {
void enable_all(MemoryLoop& loop) {
  loop.master.start(loop.t);
  loop.master.request(hal::DriveRequest::kEnable);
  for (int i = 0; i < 100 && !loop.master.all_in(DriveState::kOperationEnabled); ++i) loop.cycle();
  CHECK_TRUE(loop.master.all_in(DriveState::kOperationEnabled));
  loop.trace.lines.clear();
}
}  // namespace

TEST(MasterWithEmulatedDrives, GivenDriveFaultThenEmcyFaultResetAndEmcyResetMatchGoldenTrace) {
  enable_all(loop);
  loop.bank.inject(3, sim::DriveFault::kFault, loop.t, loop.to_master);
  int cycles = 0;
  while (loop.master.drive(2).state() != DriveState::kFault && cycles < 100) {
    loop.cycle();
    ++cycles;
  }
  loop.master.request(hal::DriveRequest::kFaultReset, 2);
  while (!loop.master.all_in(DriveState::kOperationEnabled) && cycles < 100) {
    loop.cycle();
    ++cycles;
  }
  CHECK_TRUE(loop.master.all_in(DriveState::kOperationEnabled));
  const std::string text = loop.trace.text();
  CHECK(text.find("083#1042") != std::string::npos);  // EMCY 0x4210 from node 3
  CHECK(text.find("083#0000") != std::string::npos);  // EMCY 0x0000 after the reset
  CHECK(text.find("203#8000") != std::string::npos);  // controlword 0x0080: fault reset
  const std::string diff = cantest::check_golden("drive_fault.log", text);
  CHECK_TEXT(diff.empty(), diff.c_str());
}

TEST(MasterWithEmulatedDrives, GivenSilentDriveThenLostAfterTheHeartbeatTimeoutMatchesGoldenTrace) {
  enable_all(loop);
  loop.bank.inject(2, sim::DriveFault::kSilent, loop.t, loop.to_master);
  int cycles = 0;
  while (loop.master.drive(1).state() != DriveState::kLost && cycles < 200) {
    loop.cycle();
    ++cycles;
  }
  CHECK_TRUE(loop.master.drive(1).link_fault() == can::LinkFault::kHeartbeatTimeout);
  // The last heartbeat came up to 100 ms before the silence; the timeout is 300 ms.
  CHECK(cycles >= 50);
  CHECK(cycles <= 76);
  const std::string diff = cantest::check_golden("lost_heartbeat.log", loop.trace.text());
  CHECK_TEXT(diff.empty(), diff.c_str());
}

TEST(MasterWithEmulatedDrives, GivenBusOffRestartThenFullBringUpAgainMatchesGoldenTrace) {
  enable_all(loop);
  loop.master.on_bus_event(can::BusEvent::kBusOff, loop.t);
  loop.master.on_bus_event(can::BusEvent::kRestarted, loop.t);
  int cycles = 0;
  while (!loop.master.all_in(DriveState::kOperationEnabled) && cycles < 100) {
    loop.cycle();
    ++cycles;
  }
  CHECK_TRUE(loop.master.all_in(DriveState::kOperationEnabled));
  CHECK_EQUAL(46, cycles);  // reset communication, 40 SDO transfers, NMT start, the enable ladder
  const std::string text = loop.trace.text();
  CHECK(text.find("000#8201") != std::string::npos);
  CHECK(text.find("601#2F001A0003000000") != std::string::npos);  // 0x1A00:0 = 3 again
  const std::string diff = cantest::check_golden("bus_off_recovery.log", text);
  CHECK_TEXT(diff.empty(), diff.c_str());
}

TEST(MasterWithEmulatedDrives, GivenSilentMasterThenDrivesFaultAndGoPreOperationalAndRecoveryReBringsAllUp) {
  enable_all(loop);
  // The master stops cycling for 400 ms but keeps listening.
  for (int i = 0; i < 100; ++i) {
    loop.deliver();
    loop.t += 4000;
  }
  for (int j = 0; j < 6; ++j) {
    CHECK_EQUAL(co::emcy::kHeartbeat, loop.master.drive(j).last_emcy());
    CHECK_TRUE(loop.master.drive(j).link_fault() == can::LinkFault::kPreOperational);
    CHECK_TRUE(loop.bank.drive(j).state() == DriveState::kFault);
  }
  loop.master.request(hal::DriveRequest::kFaultReset);
  int cycles = 0;
  while (!loop.master.all_in(DriveState::kOperationEnabled) && cycles < 150) {
    loop.cycle();
    ++cycles;
  }
  CHECK_TRUE(loop.master.all_in(DriveState::kOperationEnabled));
  CHECK_EQUAL(47, cycles);  // reset, 40 SDO transfers, NMT start, fault reset, the ladder
}

namespace {
// Six drives of another make: 2^17 increments per motor turn, 160:1, velocity in 10^-4 degree/s.
const can::FactorGroup kOtherDrive{131072, 1, 160, 1, can::si::velocity(-4, can::si::kDegree, can::si::kSecond)};

can::BusConfig units_config(can::UnitsPolicy p) {
  can::BusConfig c = can::default_bus_config();
  for (auto& d : c.drives) d.units = p;
  return c;
}

// Enables all six, moves them at 0.2 rad/s for 100 cycles; the master's SI feedback against the plants.
void moves_in_si(MemoryLoop& loop) {
  loop.master.start(loop.t);
  loop.master.request(hal::DriveRequest::kEnable);
  for (int i = 0; i < 100 && !loop.master.all_in(DriveState::kOperationEnabled); ++i) loop.cycle();
  CHECK_TRUE(loop.master.all_in(DriveState::kOperationEnabled));
  hal::JointCommand cmd;
  cmd.velocity_rad_s = {0.2, -0.2, 0.2, -0.2, 0.2, -0.2};
  for (int i = 0; i < 100; ++i) {
    loop.master.write(cmd);
    loop.cycle();
  }
  hal::JointBusFeedback fb;
  loop.master.read(fb);
  for (int j = 0; j < 6; ++j) {
    const auto& a = fb.joints[static_cast<std::size_t>(j)];
    CHECK_TRUE(a.fresh);
    DOUBLES_EQUAL(cmd.velocity_rad_s[static_cast<std::size_t>(j)], loop.bank.drive(j).plant().velocity(), 1e-6);  // target in its unit
    DOUBLES_EQUAL(loop.bank.drive(j).plant().velocity(), a.velocity_rad_s, 2e-4);  // 0x2100: 1.7e-4 rad/s
    DOUBLES_EQUAL(loop.bank.drive(j).plant().position(), a.position_rad, 1e-6);
  }
}
}  // namespace

TEST(MasterWithEmulatedDrives, GivenDrivesWithAnotherFactorGroupWhenUnitsReadThenFeedbackAndTargetsAreRightInSi) {
  MemoryLoop other{units_config(can::UnitsPolicy::kRead), &kOtherDrive};
  moves_in_si(other);
  DOUBLES_EQUAL(2.0 * M_PI / (131072.0 * 160.0), other.master.drive(0).units().position_rad, 1e-20);
  CHECK_EQUAL(131072U, other.bank.drive(0).factor_group().encoder_increments);  // nothing written
}

TEST(MasterWithEmulatedDrives, GivenDrivesWithAnotherFactorGroupWhenUnitsConfiguredThenTheDrivesTakeTheMasters) {
  MemoryLoop other{units_config(can::UnitsPolicy::kConfigure), &kOtherDrive};
  moves_in_si(other);
  CHECK_EQUAL(65536U, other.bank.drive(0).factor_group().encoder_increments);
  CHECK_EQUAL(0xFA100300U, other.bank.drive(5).factor_group().si_unit_velocity);
}

TEST(MasterWithEmulatedDrives, GivenAMasterThatAssumesItsUnitsThenTheFeedbackIsWrong) {
  MemoryLoop other{units_config(can::UnitsPolicy::kConfigure), &kOtherDrive};
  other.skip_units = true;
  other.master.start(other.t);
  other.master.request(hal::DriveRequest::kEnable);
  for (int i = 0; i < 100 && !other.master.all_in(DriveState::kOperationEnabled); ++i) other.cycle();
  hal::JointBusFeedback fb;
  other.master.read(fb);
  // 2^17 x 160 increments per turn read as 2^16 x 100: positions 3.2 times too large.
  const double q = other.bank.drive(0).plant().position();
  DOUBLES_EQUAL(q * (131072.0 * 160.0) / (65536.0 * 100.0), fb.joints[0].position_rad, 1e-5);
  CHECK(std::fabs(fb.joints[0].position_rad - q) > 0.5);
}

TEST(MasterWithEmulatedDrives, GivenVendorDefaultUnitsWhenUnitsReadThenEveryDriveFailsWithTheFactorGroupNamed) {
  MemoryLoop vendor{units_config(can::UnitsPolicy::kRead)};
  vendor.master.start(vendor.t);
  for (int i = 0; i < 100 && !vendor.master.any_failed(); ++i) vendor.cycle();
  for (int j = 0; j < 6; ++j) {
    const can::BringUpError& e = vendor.master.drive(j).bring_up_error();
    CHECK_TRUE(e.kind == can::BringUpError::Kind::kUnitsMismatch);
    char b[200];
    can::format(e, b, sizeof b);
    // 4096 increments per turn without a gear: 1.5 mrad per increment.
    const std::string want = "node " + std::to_string(j + 1) +
                             ": factor group mismatch in 0x608F:01: position coarser than 1e-4 rad per increment";
    STRCMP_EQUAL(want.c_str(), b);
  }
}
