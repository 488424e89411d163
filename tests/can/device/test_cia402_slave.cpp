// can::device::Cia402Slave on its own, over a test axis and serving the shipped EDS: NMT, SDO, the
// CiA 402 state machine, PDO configuration after CiA 301's rules, the factor group, injected faults.
#include <cmath>
#include <string>
#include <vector>

#include "can/master/master.hpp"
#include "device_rig.hpp"

#include <CppUTest/TestHarness.h>

using can::co::Frame;
namespace co = can::co;
using hal::DriveState;

namespace {
using Rec = cantest::FrameLog;

co::Sdo sdo_reply(cantest::TestDrive& d, Rec& rec, co::Sdo req) {
  rec.frames.clear();
  d.on_frame(co::encode_sdo_request(d.node(), req), 0, rec);
  std::uint8_t node = 0;
  co::Sdo s{};
  CHECK_TRUE(co::decode_sdo_response(rec.frames.at(0), node, s) == co::Status::kOk);
  return s;
}

cantest::TestDrive make_drive(double q0 = 1.0, bool continuous = true) {
  cantest::AxisLimits l;
  l.continuous = continuous;
  l.lower = 0.5;
  l.upper = 1.5;
  l.max_speed = 0.6;
  l.max_accel = 2.0;
  return cantest::TestDrive{1, l, q0};
}

// The master's whole configuration (can::master::make_config_plan) over SDO: every download accepted,
// every upload answered.
void configure_like_master(cantest::TestDrive& d, Rec& rec) {
  can::master::DriveConfig c;
  c.node = d.node();
  const can::master::ConfigPlan plan = can::master::make_config_plan(c);
  for (int i = 0; i < plan.count; ++i) {
    const can::master::ConfigStep& st = plan.steps[static_cast<std::size_t>(i)];
    const co::Sdo r = sdo_reply(d, rec, {st.kind, st.index, st.subindex, st.value, st.size});
    const co::SdoKind want = st.kind == co::SdoKind::kUploadRequest ? co::SdoKind::kUploadResponse
                                                                     : co::SdoKind::kDownloadResponse;
    CHECK_TEXT(r.kind == want, ("step " + std::to_string(i) + " refused: " + co::abort_text(r.value)).c_str());
  }
}

void operational(cantest::TestDrive& d, Rec& rec) {
  d.power_on(0, rec);
  configure_like_master(d, rec);
  d.on_frame(co::encode_nmt(co::NmtCommand::kStart, 1), 0, rec);
}

// RPDO with controlword then SYNC: one transition.
void step(cantest::TestDrive& d, Rec& rec, std::uint16_t cw, std::int32_t target = 0, std::uint64_t t = 0) {
  d.on_frame(can::co::encode_rpdo1(1, {cw, target}), t, rec);
  d.on_frame(co::encode_sync(), t, rec);
}
}  // namespace

TEST_GROUP(Cia402Slave){
  Rec rec;
};

TEST(Cia402Slave, BootsWithBootUpAndAnswersSdo) {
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
      {{co::SdoKind::kDownloadRequest, 0x6060, 0, 1, 1}, co::abort_code::kValueRange},  // pp: not a mode it runs
      {{co::SdoKind::kDownloadRequest, 0x6060, 0, 7, 1}, co::abort_code::kValueRange},  // ip: not in its 0x6502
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

TEST(Cia402Slave, WalksOneTransitionPerSyncAndIgnoresShortcuts) {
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
  CHECK_TRUE(can::co::decode_state(get_u16(*t, 0)) == DriveState::kOperationEnabled);
}

TEST(Cia402Slave, IntegratesTargetVelocityAndQuickStops) {
  auto d = make_drive();
  operational(d, rec);
  for (int cw : {0x06, 0x07, 0x0F}) step(d, rec, static_cast<std::uint16_t>(cw));
  for (int i = 0; i < 100; ++i) step(d, rec, 0x0F, 300000);  // 0.3 rad/s for 0.4 s
  DOUBLES_EQUAL(0.3, d.axis().velocity(), 1e-9);
  CHECK(d.axis().position() > 1.09);
  step(d, rec, 0x02);
  CHECK_TRUE(d.state() == DriveState::kQuickStopActive);
  for (int i = 0; i < 60; ++i) step(d, rec, 0x02);
  CHECK_TRUE(d.state() == DriveState::kSwitchOnDisabled);
  DOUBLES_EQUAL(0.0, d.axis().velocity(), 1e-12);
}

TEST(Cia402Slave, PositionLimitGivesEmcyAndFault) {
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

TEST(Cia402Slave, LostMasterHeartbeatGivesEmcyAndFault) {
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

TEST(Cia402Slave, InjectedFaults) {
  auto d = make_drive();
  operational(d, rec);
  d.inject(can::device::DriveFault::kCorruptPdo, 0, rec);
  step(d, rec, 0x06);
  CHECK_EQUAL(5, rec.last(0x181)->len);
  d.inject(can::device::DriveFault::kFault, 0, rec);
  CHECK_EQUAL(co::emcy::kTemperature, get_u16(*rec.last(0x081), 0));
  d.inject(can::device::DriveFault::kSilent, 0, rec);
  rec.frames.clear();
  step(d, rec, 0x06);
  d.process(10000000, rec);
  CHECK_EQUAL(0U, rec.frames.size());
  d.inject(can::device::DriveFault::kNone, 0, rec);
  step(d, rec, 0x00);
  CHECK_TRUE(d.state() == DriveState::kFault);
  step(d, rec, 0x80);
  CHECK_TRUE(d.state() == DriveState::kSwitchOnDisabled);
}

TEST(Cia402Slave, MalformedFramesAreCountedNotFatal) {
  auto d = make_drive();
  operational(d, rec);
  Frame bad = can::co::encode_rpdo1(1, {0x06, 0});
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
  can::device::DriveFault f{};
  CHECK_FALSE(can::device::parse_fault("explode", f));
  CHECK_TRUE(can::device::parse_fault("freeze-position", f));
}

TEST(Cia402Slave, GivenNoConfigurationWhenOperationalThenVendorDefaultPdosAreSent) {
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

TEST(Cia402Slave, GivenMasterConfigurationThenMappingTakesEffectOnlyAsWritten) {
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

TEST(Cia402Slave, GivenPdoWritesAgainstCia301RulesThenAbortsWithTheirCodes) {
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

TEST(Cia402Slave, GivenIdentityObjectsThenCia402ServoWithCsv) {
  auto d = make_drive();
  d.power_on(0, rec);
  CHECK_EQUAL(0x00020192U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x1000, 0, 0, 0}).value);
  CHECK_EQUAL(cantest::kVendorId, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x1018, 1, 0, 0}).value);
  CHECK_EQUAL(0x100U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x6502, 0, 0, 0}).value & 0x100U);
  CHECK_EQUAL(co::abort_code::kReadOnly, sdo_reply(d, rec, {co::SdoKind::kDownloadRequest, 0x1000, 0, 0, 4}).value);
}

TEST(Cia402Slave, GivenLocalModeThenBit9ClearAndControlwordIgnored) {
  auto d = make_drive();
  operational(d, rec);
  step(d, rec, 0x06);
  CHECK_TRUE(d.state() == DriveState::kReadyToSwitchOn);
  d.inject(can::device::DriveFault::kLocal, 0, rec);
  step(d, rec, 0x07);
  CHECK_EQUAL(0, get_u16(*rec.last(0x181), 0) & 0x0200);
  CHECK_TRUE(d.state() == DriveState::kReadyToSwitchOn);  // the bus has no say
  d.inject(can::device::DriveFault::kNone, 0, rec);
  step(d, rec, 0x07);
  CHECK_EQUAL(0x0200, get_u16(*rec.last(0x181), 0) & 0x0200);
  CHECK_TRUE(d.state() == DriveState::kSwitchedOn);
}

TEST(Cia402Slave, GivenNmtDropOnCommandThenHeartbeatAnnouncesItAndPdosStop) {
  auto d = make_drive();
  operational(d, rec);
  rec.frames.clear();
  d.inject(can::device::DriveFault::kPreOperational, 0, rec);
  CHECK_TRUE(d.nmt() == co::NmtState::kPreOperational);
  CHECK_EQUAL(0x7F, rec.last(0x701)->data[0]);
  rec.frames.clear();
  step(d, rec, 0x06);
  CHECK(rec.last(0x181) == nullptr);
  d.on_frame(co::encode_nmt(co::NmtCommand::kStart, 1), 0, rec);
  d.inject(can::device::DriveFault::kStopped, 0, rec);
  CHECK_EQUAL(0x04, rec.last(0x701)->data[0]);
  rec.frames.clear();
  d.on_frame(co::encode_sdo_request(1, {co::SdoKind::kUploadRequest, 0x1000, 0, 0, 0}), 0, rec);
  CHECK_EQUAL(0U, rec.frames.size());  // stopped: no SDO either
}

TEST(Cia402Slave, GivenLostMasterThenErrorBehaviourDecidesTheNmtState) {
  auto d = make_drive();
  operational(d, rec);
  for (int cw : {0x06, 0x07, 0x0F}) step(d, rec, static_cast<std::uint16_t>(cw));
  d.on_frame(co::encode_heartbeat(0x7F, co::NmtState::kOperational), 1000, rec);
  d.process(200000, rec);
  CHECK_TRUE(d.nmt() == co::NmtState::kPreOperational);  // 0x1029:1 = 0 as the master wrote
  CHECK_EQUAL(0x7F, rec.last(0x701)->data[0]);
}

TEST(Cia402Slave, GivenFaultResetThenEmcyErrorResetIsSent) {
  auto d = make_drive();
  operational(d, rec);
  d.inject(can::device::DriveFault::kFault, 0, rec);
  step(d, rec, 0x00);
  CHECK_TRUE(d.state() == DriveState::kFault);
  step(d, rec, 0x80);
  CHECK_EQUAL(0x0000, get_u16(*rec.last(0x081), 0));
  CHECK_EQUAL(0x00, rec.last(0x081)->data[2]);
}

TEST(Cia402Slave, GivenItsFactorGroupThenPositionVelocityAndTargetsAreInItsUnits) {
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
  DOUBLES_EQUAL(2.0 * M_PI / 60.0, d.axis().velocity(), 1e-9);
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


// A fault while moving: the reaction ramps the axis down on the drive's own time when no SYNC
// comes (a master gone), and ends in Fault; the EMCY's error register is CiA 301's (temperature:
// generic + bit 3), and 0x1001 reads the same.
TEST(Cia402Slave, GivenAFaultWithoutSyncThenTheReactionCompletesAndTheErrorRegisterHasTheClass) {
  auto d = make_drive();
  operational(d, rec);
  for (int cw : {0x06, 0x07, 0x0F}) step(d, rec, static_cast<std::uint16_t>(cw), 0, 1000);
  for (int i = 0; i < 100; ++i) step(d, rec, 0x0F, 300000, 1000);  // 0.3 rad/s
  DOUBLES_EQUAL(0.3, d.axis().velocity(), 1e-9);
  d.inject(can::device::DriveFault::kFault, 2000, rec);
  const Frame* e = rec.last(0x081);
  CHECK(e != nullptr);
  CHECK_EQUAL(co::emcy::kTemperature, get_u16(*e, 0));
  CHECK_EQUAL(0x09, e->data[2]);
  CHECK_TRUE(d.state() == DriveState::kFaultReactionActive);
  // No SYNC from here: 10 ms steps of the drive's own time; 0.3 rad/s at 2 rad/s^2 stops in 0.15 s.
  std::uint64_t t = 2000;
  for (int i = 0; i < 100 && d.state() != DriveState::kFault; ++i) d.process(t += 10000, rec);
  CHECK_TRUE(d.state() == DriveState::kFault);
  DOUBLES_EQUAL(0.0, d.axis().velocity(), 1e-12);
  CHECK(t <= 2000 + 300000);
  CHECK_EQUAL(0x09U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x1001, 0, 0, 0}).value);
  // The shipped EDS's 0x1005 and 0x1014 (CiA 301): SYNC at 0x080, EMCY at 0x80 + node.
  CHECK_EQUAL(0x80U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x1005, 0, 0, 0}).value);
  CHECK_EQUAL(0x81U, sdo_reply(d, rec, {co::SdoKind::kUploadRequest, 0x1014, 0, 0, 0}).value);
}
