// The CiA 402 master against a scripted drive: every timeout is driven by the time argument, no
// sleeping. Given/When/Then in the test names.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <string>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "can/master/master.hpp"

using can::co::Frame;
namespace co = can::co;
namespace master = can::master;
using namespace can::co;
using namespace can::master;

namespace {

struct Recorder final : FrameSink {
  std::vector<Frame> frames;
  bool refuse = false;
  bool send(const Frame& f) noexcept override {
    if (refuse) return false;
    frames.push_back(f);
    return true;
  }
  void clear() { frames.clear(); }
  int count(std::uint32_t id) const {
    int n = 0;
    for (const auto& f : frames) n += f.id == id ? 1 : 0;
    return n;
  }
  const Frame* last(std::uint32_t id) const {
    for (auto it = frames.rbegin(); it != frames.rend(); ++it)
      if (it->id == id) return &*it;
    return nullptr;
  }
};

Frame bootup(std::uint8_t n) { return co::encode_heartbeat(n, co::NmtState::kBootUp); }
Frame hb(std::uint8_t n, co::NmtState s = co::NmtState::kOperational) { return co::encode_heartbeat(n, s); }
Frame tpdo(std::uint8_t n, hal::DriveState s, std::int32_t pos = 0, std::int16_t vel = 0) {
  return co::encode_tpdo1(n, {static_cast<std::uint16_t>(can::co::encode_state(s) | 0x0200), pos, vel});
}

// What a well-behaved CiA 402 drive holds in the objects the master reads.
std::uint32_t drive_value(std::uint16_t index, std::uint8_t sub) {
  switch (index) {
    case 0x1000: return 0x00020192;  // CiA 402 servo drive
    case 0x1018: return sub == 1 ? 0x49565046U : 0x402U;
    case 0x6502: return 0x184;       // pv, csp, csv
    case 0x6061: return 9;
    // A drive with 2^20 increments per motor turn, 50:1 gear, velocity in 10^-4 degree/s.
    case 0x608F: return sub == 1 ? 1048576U : 1U;
    case 0x6091: return sub == 1 ? 50U : 1U;
    case 0x60A9: return 0xFC410300U;
    default: return 0;
  }
}

// Answers the SDO request the drive master just sent, as a well-behaved drive would; an upload of
// `wrong_index` answers `wrong_value` instead.
Frame answer(const Frame& req, std::uint16_t wrong_index = 0, std::uint32_t wrong_value = 0) {
  std::uint8_t node = 0;
  co::Sdo s{};
  CHECK_TRUE(co::decode_sdo_request(req, node, s) == co::Status::kOk);
  if (s.kind == co::SdoKind::kUploadRequest) {
    std::uint32_t v = s.index == wrong_index ? wrong_value : drive_value(s.index, s.subindex);
    if (s.index == 0x1014 && s.index != wrong_index) v = 0x80U + node;  // COB-ID EMCY: 0x80 + node
    return co::encode_sdo_response(node, {co::SdoKind::kUploadResponse, s.index, s.subindex, v, 4});
  }
  return co::encode_sdo_response(node, {co::SdoKind::kDownloadResponse, s.index, s.subindex, 0, 0});
}

co::Sdo request_of(const Frame& f) {
  std::uint8_t node = 0;
  co::Sdo s{};
  CHECK_TRUE(co::decode_sdo_request(f, node, s) == co::Status::kOk);
  return s;
}

// Answers every SDO of the configuration; returns the requests in order.
std::vector<co::Sdo> configure(Cia402Drive& d, Recorder& rec, std::uint64_t& t) {
  std::vector<co::Sdo> reqs;
  for (int i = 0; i < 100 && d.phase() == DrivePhase::kConfiguring; ++i) {
    rec.clear();
    d.process(t += 1000, rec);
    const Frame* req = rec.last(0x600U + d.config().node);
    CHECK(req != nullptr);
    reqs.push_back(request_of(*req));
    d.on_frame(answer(*req), t += 100);
  }
  return reqs;
}

// Brings one drive master (node 1) from start() to kRunning; returns the time reached.
std::uint64_t bring_up(Cia402Drive& d, Recorder& rec, std::uint64_t t = 1000) {
  d.start(t);
  d.process(t, rec);
  CHECK_EQUAL(1, rec.count(0x000));
  d.on_frame(bootup(1), t += 100);
  configure(d, rec, t);
  CHECK_TRUE(d.phase() == DrivePhase::kStarting);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0x01, rec.last(0x000)->data[0]);
  d.on_frame(hb(1), t += 100);
  CHECK_TRUE(d.phase() == DrivePhase::kRunning);
  return t;
}

// Runs the configuration up to the step writing or reading (index, sub); returns its position.
int run_to(Cia402Drive& d, Recorder& rec, std::uint64_t& t, std::uint16_t index, std::uint8_t sub) {
  for (int i = 0; i < 100 && d.phase() == DrivePhase::kConfiguring; ++i) {
    rec.clear();
    d.process(t += 1000, rec);
    const co::Sdo s = request_of(*rec.last(0x601));
    if (s.index == index && s.subindex == sub) return i;
    d.on_frame(answer(*rec.last(0x601)), t += 100);
  }
  FAIL("step not reached");
  return -1;
}

}  // namespace

TEST_GROUP(DriveMaster){
  Recorder rec;
  Cia402Drive d{DriveConfig{}};
};

TEST(DriveMaster, GivenBootUpWhenConfiguredThenIdentityModesPdosReactionsAndHeartbeatsInOrder) {
  d.start(0);
  d.process(0, rec);
  CHECK_EQUAL(0x82, rec.frames[0].data[0]);  // reset communication first
  CHECK_TRUE(d.awaiting_reply());
  d.on_frame(bootup(1), 10);
  std::uint64_t t = 10;
  const std::vector<co::Sdo> got = configure(d, rec, t);
  struct Want { bool upload; std::uint16_t index; std::uint8_t sub; std::uint32_t value; std::uint8_t size; };
  const Want want[] = {
      {true, 0x1000, 0, 0, 0}, {true, 0x1018, 1, 0, 0}, {true, 0x1018, 2, 0, 0}, {true, 0x6502, 0, 0, 0},
      {true, 0x1014, 0, 0, 0},  // the EMCY COB-ID the master listens to (checked: 0x81)
      // RPDO1: disable, count 0, 0x6040 and 0x60FF, count 2, on SYNC, enable
      {false, 0x1400, 1, 0x80000201, 4}, {false, 0x1600, 0, 0, 1}, {false, 0x1600, 1, 0x60400010, 4},
      {false, 0x1600, 2, 0x60FF0020, 4}, {false, 0x1600, 0, 2, 1}, {false, 0x1400, 2, 1, 1},
      {false, 0x1400, 1, 0x201, 4},
      // TPDO1: 0x6041, 0x6064, 0x2100, every SYNC
      {false, 0x1800, 1, 0x80000181, 4}, {false, 0x1A00, 0, 0, 1}, {false, 0x1A00, 1, 0x60410010, 4},
      {false, 0x1A00, 2, 0x60640020, 4}, {false, 0x1A00, 3, 0x21000010, 4}, {false, 0x1A00, 0, 3, 1},
      {false, 0x1800, 2, 1, 1}, {false, 0x1800, 1, 0x181, 4},
      // the unused PDOs disabled
      {false, 0x1401, 1, 0x80000301, 4}, {false, 0x1801, 1, 0x80000281, 4}, {false, 0x1402, 1, 0x80000401, 4},
      {false, 0x1802, 1, 0x80000381, 4}, {false, 0x1403, 1, 0x80000501, 4}, {false, 0x1803, 1, 0x80000481, 4},
      // mode 9 after the 0x6502 check, 4 ms as 4 x 10^-3 s, cycle period
      {false, 0x6060, 0, 9, 1}, {false, 0x60C2, 1, 4, 1}, {false, 0x60C2, 2, 0xFD, 1}, {false, 0x1006, 0, 4000, 4},
      // the factor group (units: configure): 65536 increments per motor turn, 100:1, 10^-6 rad/s
      {false, 0x608F, 1, 65536, 4}, {false, 0x608F, 2, 1, 4}, {false, 0x6091, 1, 100, 4}, {false, 0x6091, 2, 1, 4},
      {false, 0x60A9, 0, 0xFA100300, 4},
      // reactions: quick stop 2, abort connection 1 (fault), communication error 0 (pre-operational)
      {false, 0x605A, 0, 2, 2}, {false, 0x6007, 0, 1, 2}, {false, 0x1029, 1, 0, 1},
      {false, 0x1017, 0, 100, 2}, {false, 0x1016, 1, (0x7FU << 16) | 150U, 4}, {true, 0x6061, 0, 0, 0},
  };
  const int n = static_cast<int>(sizeof want / sizeof want[0]);
  CHECK_EQUAL(n, static_cast<int>(got.size()));
  CHECK_EQUAL(n, d.plan().count);
  for (int i = 0; i < n && i < static_cast<int>(got.size()); ++i) {
    const Want& w = want[i];
    const co::Sdo& s = got[static_cast<std::size_t>(i)];
    CHECK_EQUAL_TEXT(w.index, s.index, ("step " + std::to_string(i)).c_str());
    CHECK_EQUAL_TEXT(w.sub, s.subindex, ("step " + std::to_string(i)).c_str());
    CHECK_TRUE(s.kind == (w.upload ? co::SdoKind::kUploadRequest : co::SdoKind::kDownloadRequest));
    if (!w.upload) {
      CHECK_EQUAL_TEXT(w.value, s.value, ("step " + std::to_string(i)).c_str());
      CHECK_EQUAL_TEXT(w.size, s.size, ("step " + std::to_string(i)).c_str());
    }
  }
  CHECK_TRUE(d.phase() == DrivePhase::kStarting);
}

TEST(DriveMaster, GivenCyclePeriodsThenInterpolationPeriodIsMantissaAndPowerOfTen) {
  std::uint8_t v = 0;
  std::int8_t e = 0;
  CHECK_TRUE(interpolation_period(4000, v, e));
  CHECK_EQUAL(4, v);
  CHECK_EQUAL(-3, e);
  CHECK_TRUE(interpolation_period(2500, v, e));
  CHECK_EQUAL(25, v);
  CHECK_EQUAL(-4, e);
  CHECK_TRUE(interpolation_period(250, v, e));
  CHECK_EQUAL(25, v);
  CHECK_EQUAL(-5, e);
  CHECK_TRUE(interpolation_period(125, v, e));
  CHECK_EQUAL(125, v);
  CHECK_EQUAL(-6, e);
  CHECK_FALSE(interpolation_period(3333, v, e));  // 3333 us has no u8 mantissa
  DriveConfig c;
  c.cycle_us = 3333;
  Cia402Drive odd{c};
  odd.start(0);
  CHECK_TRUE(odd.phase() == DrivePhase::kFailed);
  CHECK_TRUE(odd.bring_up_error().kind == BringUpError::Kind::kBadConfig);
}

TEST(DriveMaster, GivenWrongDeviceProfileThenBringUpStopsAtTheIdentityWithANamedError) {
  d.start(0);
  d.process(0, rec);
  d.on_frame(bootup(1), 10);
  d.process(100, rec);
  d.on_frame(answer(*rec.last(0x601), 0x1000, 0x00000191), 200);  // CiA 401 I/O module
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  const BringUpError& e = d.bring_up_error();
  CHECK_TRUE(e.kind == BringUpError::Kind::kCheckFailed);
  CHECK_EQUAL(0x1000, e.index);
  CHECK_EQUAL(0x191U, e.got);
  char buf[160];
  format(e, buf, sizeof buf);
  STRCMP_EQUAL("node 1: unexpected value in 0x1000:00: read 0x00000191, want 0x00000192", buf);
}

TEST(DriveMaster, GivenConfiguredVendorWhenDriveIsAnotherThenIdentityCheckFails) {
  DriveConfig c;
  c.vendor_id = 0x000000FB;  // configured: another vendor than the drive's
  Cia402Drive other{c};
  other.start(0);
  other.process(0, rec);
  other.on_frame(bootup(1), 10);
  std::uint64_t t = 10;
  configure(other, rec, t);
  CHECK_TRUE(other.phase() == DrivePhase::kFailed);
  CHECK_EQUAL(0x1018, other.bring_up_error().index);
  CHECK_EQUAL(1, other.bring_up_error().subindex);
  CHECK_EQUAL(0xFBU, other.bring_up_error().want);
  CHECK_EQUAL(2, static_cast<int>(rec.count(0x601)) + 1);  // nothing written after the failed read
}

TEST(DriveMaster, GivenDriveWithoutCsvThenModeIsNeverWritten) {
  d.start(0);
  d.process(0, rec);
  d.on_frame(bootup(1), 10);
  std::uint64_t t = 10;
  run_to(d, rec, t, 0x6502, 0);
  d.on_frame(answer(*rec.last(0x601), 0x6502, 0x00000005), t += 100);  // pp and pv only
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  CHECK_EQUAL(0x6502, d.bring_up_error().index);
  CHECK_EQUAL(0x100U, d.bring_up_error().want);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0U, rec.frames.size());
}

TEST(DriveMaster, GivenAbortOnAMappingEntryThenErrorNamesNodeObjectAndCode) {
  d.start(0);
  d.process(0, rec);
  d.on_frame(bootup(1), 10);
  std::uint64_t t = 10;
  run_to(d, rec, t, 0x1A00, 3);
  d.on_frame(co::encode_sdo_response(1, {co::SdoKind::kAbort, 0x1A00, 3, co::abort_code::kNotMappable, 0}), t += 10);
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  char buf[200];
  format(d.bring_up_error(), buf, sizeof buf);
  STRCMP_EQUAL("node 1: SDO abort on 0x1A00:03: abort 0x06040041 (object cannot be mapped to the PDO)", buf);
}

TEST(DriveMaster, GivenNoOperationalHeartbeatAfterStartThenRetriedThenNamedFailure) {
  d.start(0);
  d.process(0, rec);
  d.on_frame(bootup(1), 10);
  std::uint64_t t = 10;
  configure(d, rec, t);
  rec.clear();
  for (int i = 0; i < 5; ++i) d.process(t += 310000, rec);  // 300 ms each, 3 retries
  CHECK_EQUAL(4, rec.count(0x000));
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  CHECK_TRUE(d.bring_up_error().kind == BringUpError::Kind::kNoOperational);
}

TEST(DriveMaster, GivenNoBootUpWhenTimeoutsPassThenResetIsRetriedThenFailed) {
  d.start(0);
  d.process(0, rec);
  d.process(400000, rec);  // before the 500 ms boot timeout: nothing new
  CHECK_EQUAL(1, rec.count(0x000));
  std::uint64_t t = 0;
  for (int i = 0; i < 3; ++i) {
    d.process(t += 600000, rec);
  }
  CHECK_EQUAL(4, rec.count(0x000));
  d.process(t += 600000, rec);
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  CHECK_TRUE(d.bring_up_error().kind == BringUpError::Kind::kNoBootUp);
}

TEST(DriveMaster, GivenSdoWithoutAnswerWhenRetriesRunOutThenAbortIsSentAndConfigFails) {
  d.start(0);
  d.process(0, rec);
  d.on_frame(bootup(1), 10);
  std::uint64_t t = 100;
  d.process(t, rec);                 // attempt 1
  d.process(t += 40000, rec);        // within 50 ms: no resend
  CHECK_EQUAL(1, rec.count(0x601));
  d.process(t += 20000, rec);        // attempt 2
  d.process(t += 60000, rec);        // attempt 3
  CHECK_EQUAL(3, rec.count(0x601));
  d.process(t += 60000, rec);        // out of retries
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  CHECK_EQUAL(co::abort_code::kTimeout, d.last_abort());
  CHECK_TRUE(d.bring_up_error().kind == BringUpError::Kind::kSdoTimeout);
  CHECK_EQUAL(0x1000, d.bring_up_error().index);
  CHECK_EQUAL(3U, d.counters().sdo_timeouts);
  const Frame* abort = rec.last(0x601);
  CHECK_EQUAL(0x80, abort->data[0]);
  CHECK_EQUAL(co::abort_code::kTimeout, get_u32(*abort, 4));
}

TEST(DriveMaster, GivenSdoAbortFromDriveThenConfigFailsWithItsCode) {
  d.start(0);
  d.process(0, rec);
  d.on_frame(bootup(1), 10);
  d.process(100, rec);
  d.on_frame(co::encode_sdo_response(1, {co::SdoKind::kAbort, 0x1000, 0, co::abort_code::kValueRange, 0}), 200);
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  CHECK_TRUE(d.bring_up_error().kind == BringUpError::Kind::kSdoAbort);
  CHECK_EQUAL(co::abort_code::kValueRange, d.bring_up_error().abort_code);
  CHECK_EQUAL(co::abort_code::kValueRange, d.last_abort());
}

TEST(DriveMaster, GivenDriveThatRefusesMode9ThenConfigFails) {
  d.start(0);
  d.process(0, rec);
  d.on_frame(bootup(1), 10);
  std::uint64_t t = 10;
  run_to(d, rec, t, 0x6061, 0);
  d.on_frame(answer(*rec.last(0x601), 0x6061, 3), t + 10);  // modes display says 3
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  CHECK_EQUAL(3U, d.bring_up_error().got);
  CHECK_EQUAL(9U, d.bring_up_error().want);
}

TEST(DriveMaster, GivenRunningWhenEnabledThenOneTransitionPerCycle) {
  std::uint64_t t = bring_up(d, rec);
  d.request(hal::DriveRequest::kEnable);
  const hal::DriveState seq[] = {hal::DriveState::kSwitchOnDisabled, hal::DriveState::kReadyToSwitchOn,
                                 hal::DriveState::kSwitchedOn, hal::DriveState::kOperationEnabled};
  const std::uint16_t want[] = {0x06, 0x07, 0x0F, 0x0F};
  for (int i = 0; i < 4; ++i) {
    d.on_frame(tpdo(1, seq[i]), t += 100);
    rec.clear();
    d.process(t += 1000, rec);
    const Frame* r = rec.last(0x201);
    CHECK(r != nullptr);
    CHECK_EQUAL(want[i], get_u16(*r, 0));
  }
  CHECK_TRUE(d.state() == hal::DriveState::kOperationEnabled);
}

TEST(DriveMaster, GivenOperationEnabledThenTargetVelocityIsSentOnlyWhileFresh) {
  std::uint64_t t = bring_up(d, rec);
  d.request(hal::DriveRequest::kEnable);
  d.set_target_velocity(0.5);
  d.on_frame(tpdo(1, hal::DriveState::kOperationEnabled, 1000000, 5000), t += 100);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(500000, get_i32(*rec.last(0x201), 2));
  const hal::JointFeedback fb = d.feedback(t);
  DOUBLES_EQUAL(1e6 * 2.0 * M_PI / 6553600.0, fb.position_rad, 1e-12);  // 65536 x 100 increments per turn
  DOUBLES_EQUAL(0.5, fb.velocity_rad_s, 1e-12);
  CHECK_TRUE(fb.fresh);
  rec.clear();
  d.process(t += 30000, rec);  // feedback 30 ms old: stale -> velocity 0
  CHECK_EQUAL(0, get_i32(*rec.last(0x201), 2));
  CHECK_FALSE(d.feedback(t).fresh);
  CHECK_EQUAL(1U, d.counters().feedback_timeouts);
}

TEST(DriveMaster, GivenNaNTargetThenZeroIsSentAndCounted) {
  std::uint64_t t = bring_up(d, rec);
  d.request(hal::DriveRequest::kEnable);
  d.set_target_velocity(std::numeric_limits<double>::quiet_NaN());
  d.on_frame(tpdo(1, hal::DriveState::kOperationEnabled), t += 100);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0, get_i32(*rec.last(0x201), 2));
  CHECK_EQUAL(1U, d.counters().rejected_commands);
}

TEST(DriveMaster, GivenQuickStopRequestThenControlwordIsQuickStop) {
  std::uint64_t t = bring_up(d, rec);
  d.request(hal::DriveRequest::kEnable);
  d.on_frame(tpdo(1, hal::DriveState::kOperationEnabled), t += 100);
  d.request(hal::DriveRequest::kQuickStop);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0x02, get_u16(*rec.last(0x201), 0));
  CHECK_EQUAL(0, get_i32(*rec.last(0x201), 2));
}

TEST(DriveMaster, GivenFaultWhenResetRequestedThenRisingEdgeOfBit7ThenReEnable) {
  std::uint64_t t = bring_up(d, rec);
  d.request(hal::DriveRequest::kEnable);
  d.on_frame(tpdo(1, hal::DriveState::kSwitchOnDisabled), t += 100);  // the start-up check: no Fault
  d.on_frame(tpdo(1, hal::DriveState::kFault), t += 100);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0x00, get_u16(*rec.last(0x201), 0));  // no automatic reset
  d.request(hal::DriveRequest::kFaultReset);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0x80, get_u16(*rec.last(0x201), 0));
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0x00, get_u16(*rec.last(0x201), 0));  // edge again if still in Fault
  d.on_frame(tpdo(1, hal::DriveState::kSwitchOnDisabled), t += 100);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0x06, get_u16(*rec.last(0x201), 0));
}

// ---- the start-up check: a drive found in Fault by the first TPDO after its bring-up ----------------

namespace {
// The SDO upload the drive master sent last (node 1), or {} with index 0.
co::Sdo last_upload(const Recorder& rec) {
  const Frame* f = rec.last(0x601);
  return f != nullptr ? request_of(*f) : co::Sdo{};
}
Frame upload_answer(std::uint16_t index, std::uint8_t sub, std::uint32_t value) {
  return co::encode_sdo_response(1, {co::SdoKind::kUploadResponse, index, sub, value, 4});
}
Frame abort_answer(std::uint16_t index, std::uint8_t sub) {
  return co::encode_sdo_response(1, {co::SdoKind::kAbort, index, sub, co::abort_code::kNoObject, 0});
}
// Brings the drive up, reports Fault in its first TPDO and answers the 0x603F upload with `code`.
std::uint64_t fault_at_start(Cia402Drive& d, Recorder& rec, std::uint16_t code) {
  std::uint64_t t = bring_up(d, rec);
  d.request(hal::DriveRequest::kEnable);
  d.on_frame(tpdo(1, hal::DriveState::kFault), t += 100);
  CHECK_TRUE(d.state() == hal::DriveState::kUnknown);  // not a Fault to the firmware while it is checked
  rec.clear();
  d.process(t += 1000, rec);
  const co::Sdo up = last_upload(rec);
  CHECK_TRUE(up.kind == co::SdoKind::kUploadRequest);
  CHECK_EQUAL(0x603F, up.index);
  CHECK_EQUAL(0x00, get_u16(*rec.last(0x201), 0));  // no reset before the cause is known
  CHECK_TRUE(d.awaiting_reply());
  d.on_frame(upload_answer(0x603F, 0, code), t += 100);
  return t;
}
}  // namespace

TEST(DriveMaster, GivenFaultAtStartWithHeartbeatLossThenErrorCodeReadThenResetThenEnabled) {
  std::uint64_t t = fault_at_start(d, rec, 0x8130);
  CHECK_TRUE(d.startup_fault().found);
  CHECK_TRUE(d.startup_fault().reset);
  CHECK_EQUAL(0x8130, d.startup_fault().code);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0x80, get_u16(*rec.last(0x201), 0));  // bit 7 rising edge
  d.on_frame(tpdo(1, hal::DriveState::kSwitchOnDisabled), t += 100);
  CHECK_TRUE(d.state() == hal::DriveState::kSwitchOnDisabled);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0x06, get_u16(*rec.last(0x201), 0));  // the enable sequence
  CHECK_TRUE(d.phase() == DrivePhase::kRunning);
}

TEST(DriveMaster, GivenFaultAtStartWithOverCurrentThenBringUpFailsNamingTheFault) {
  const std::uint64_t t = fault_at_start(d, rec, 0x2310);
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  CHECK_TRUE(d.bring_up_error().kind == BringUpError::Kind::kFaultNotReset);
  CHECK_EQUAL(0x2310U, d.bring_up_error().got);
  CHECK_FALSE(d.startup_fault().reset);
  char buf[200];
  format(d.bring_up_error(), buf, sizeof buf);
  STRCMP_EQUAL("node 1: in Fault at start-up, not reset: 0x2310 (continuous over-current), startup_fault_reset: communication", buf);
  rec.clear();
  d.process(t + 1000, rec);
  CHECK_EQUAL(0, rec.count(0x201));  // a failed drive gets no controlword, no reset
}

TEST(DriveMaster, GivenNoErrorCodeObjectThenTheEmcyHistoryDecides) {
  std::uint64_t t = bring_up(d, rec);
  d.request(hal::DriveRequest::kEnable);
  d.on_frame(tpdo(1, hal::DriveState::kFault), t += 100);
  d.process(t += 1000, rec);
  d.on_frame(abort_answer(0x603F, 0), t += 100);  // 0x603F is optional in CiA 402
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0x1003, last_upload(rec).index);
  CHECK_EQUAL(1, last_upload(rec).subindex);
  d.on_frame(upload_answer(0x1003, 1, 0x12348250U), t += 100);  // manufacturer bits above the code
  CHECK_EQUAL(0x8250, d.startup_fault().code);  // RPDO timeout: reset
  CHECK_TRUE(d.startup_fault().reset);
}

TEST(DriveMaster, GivenNoCodeAtAllThenTheFaultIsNotReset) {
  std::uint64_t t = bring_up(d, rec);
  d.on_frame(tpdo(1, hal::DriveState::kFault), t += 100);
  d.process(t += 1000, rec);
  d.on_frame(upload_answer(0x603F, 0, 0), t += 100);
  d.process(t += 1000, rec);
  d.on_frame(abort_answer(0x1003, 1), t += 100);
  CHECK_TRUE(d.bring_up_error().kind == BringUpError::Kind::kFaultNotReset);
  CHECK_EQUAL(0U, d.bring_up_error().got);
}

TEST(DriveMaster, GivenPoliciesAllAndNoneThenEveryOrNoFaultIsReset) {
  DriveConfig all;
  all.startup_fault_reset = StartupFaultReset::kAll;
  Cia402Drive a{all};
  fault_at_start(a, rec, 0x2310);
  CHECK_TRUE(a.startup_fault().reset);
  CHECK_TRUE(a.phase() == DrivePhase::kRunning);
  DriveConfig none;
  none.startup_fault_reset = StartupFaultReset::kNone;
  Cia402Drive n{none};
  fault_at_start(n, rec, 0x8130);
  CHECK_TRUE(n.bring_up_error().kind == BringUpError::Kind::kFaultNotReset);
  CHECK_EQUAL(static_cast<std::uint32_t>(StartupFaultReset::kNone), n.bring_up_error().want);
}

TEST(DriveMaster, GivenAFaultThatStaysAfterTheResetThenBringUpFailsAfterTenTpdos) {
  std::uint64_t t = fault_at_start(d, rec, 0x8130);
  for (int i = 0; i < 10; ++i) {
    d.process(t += 1000, rec);
    d.on_frame(tpdo(1, hal::DriveState::kFault), t += 100);
  }
  CHECK_TRUE(d.phase() == DrivePhase::kRunning);
  d.process(t += 1000, rec);
  d.on_frame(tpdo(1, hal::DriveState::kFault), t += 100);
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  CHECK_TRUE(d.bring_up_error().kind == BringUpError::Kind::kFaultPersists);
}

TEST(DriveMaster, GivenNoAnswerToTheErrorCodeUploadThenRetriedThenHistoryThenNotReset) {
  std::uint64_t t = bring_up(d, rec);
  d.on_frame(tpdo(1, hal::DriveState::kFault), t += 100);
  int uploads = 0;
  for (int i = 0; i < 40 && d.phase() == DrivePhase::kRunning; ++i) {
    d.on_frame(hb(1), t += 20000);
    rec.clear();
    d.process(t, rec);
    const co::Sdo s = last_upload(rec);
    uploads += s.kind == co::SdoKind::kUploadRequest ? 1 : 0;
  }
  CHECK_EQUAL(6, uploads);  // 3 tries of 0x603F, 3 of 0x1003:1
  CHECK_TRUE(d.bring_up_error().kind == BringUpError::Kind::kFaultNotReset);
}

TEST(DriveMaster, GivenAnOperatorRecoveryThenAnyFaultAtStartIsReset) {
  std::uint64_t t = bring_up(d, rec);
  d.request(hal::DriveRequest::kFaultReset);  // recover: asks for the reset before the state is known
  d.on_frame(tpdo(1, hal::DriveState::kFault), t += 100);
  CHECK_TRUE(d.startup_fault().reset);  // at once: no upload of the cause
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_TRUE(last_upload(rec).index == 0);
  CHECK_EQUAL(0x80, get_u16(*rec.last(0x201), 0));
  CHECK_TRUE(d.phase() == DrivePhase::kRunning);
}

TEST(DriveMaster, GivenErrorCodesThenConnectionLossIsTheCommunicationClassOnlyAndNamesAreCia) {
  for (const int c : {0x8100, 0x8120, 0x8130, 0x8140, 0x8250}) CHECK_TRUE(is_connection_loss(static_cast<std::uint16_t>(c)));
  for (const int c : {0x0000, 0x2310, 0x4210, 0x8110, 0x8150, 0x8210, 0x8220, 0x8611, 0xFF00})
    CHECK_FALSE(is_connection_loss(static_cast<std::uint16_t>(c)));
  STRCMP_EQUAL("heartbeat or life guard error", co::emcy_text(0x8130));
  STRCMP_EQUAL("RPDO timeout", co::emcy_text(0x8250));
  STRCMP_EQUAL("temperature", co::emcy_text(0x4299));
  STRCMP_EQUAL("manufacturer-specific", co::emcy_text(0xFF03));
  StartupFaultReset p{};
  CHECK_TRUE(hal::parse_startup_fault_reset("all", p));
  CHECK_TRUE(p == StartupFaultReset::kAll);
  CHECK_FALSE(hal::parse_startup_fault_reset("some", p));
  STRCMP_EQUAL("communication", hal::to_string(StartupFaultReset::kCommunication));
}

TEST(DriveMaster, GivenSilentDriveThenHeartbeatTimeoutMarksItLostAndRecovery) {
  std::uint64_t t = bring_up(d, rec);
  d.process(t += 250000, rec);
  CHECK_FALSE(d.lost());
  d.process(t += 100000, rec);
  CHECK_TRUE(d.lost());
  CHECK_TRUE(d.state() == hal::DriveState::kLost);
  CHECK_EQUAL(1U, d.counters().heartbeat_timeouts);
  d.on_frame(hb(1), t += 10);
  CHECK_FALSE(d.lost());
}

TEST(DriveMaster, GivenEmcyThenCodeIsRecordedAndCounted) {
  std::uint64_t t = bring_up(d, rec);
  d.on_frame(co::encode_emcy({1, co::emcy::kPositionLimit, 0x81, {}}), t + 1);
  CHECK_EQUAL(co::emcy::kPositionLimit, d.last_emcy());
  CHECK_EQUAL(co::emcy::kPositionLimit, d.feedback(t).last_emcy);
  CHECK_EQUAL(1U, d.counters().emcy);
}

TEST(DriveMaster, GivenMalformedFramesThenCountedNeverCrash) {
  std::uint64_t t = bring_up(d, rec);
  Frame short_tpdo = tpdo(1, hal::DriveState::kOperationEnabled);
  short_tpdo.len = 3;
  Frame bad_hb = hb(1);
  bad_hb.data[0] = 0x42;
  Frame bad_emcy = co::encode_emcy({1, 0x1000, 0, {}});
  bad_emcy.len = 2;
  CHECK_TRUE(d.on_frame(short_tpdo, t));
  CHECK_TRUE(d.on_frame(bad_hb, t));
  CHECK_TRUE(d.on_frame(bad_emcy, t));
  CHECK_EQUAL(3U, d.counters().bad_frames);
  CHECK_FALSE(d.on_frame(tpdo(2, hal::DriveState::kFault), t));  // another node's
  d.on_frame(co::encode_sdo_response(1, {co::SdoKind::kDownloadResponse, 0x6060, 0, 0, 0}), t);
  CHECK_EQUAL(1U, d.counters().unexpected_sdo);
  CHECK_TRUE(d.state() == hal::DriveState::kUnknown);  // no valid TPDO yet
}

TEST(DriveMaster, GivenUnexpectedBootUpThenDriveIsReconfigured) {
  std::uint64_t t = bring_up(d, rec);
  d.on_frame(bootup(1), t += 10);
  CHECK_TRUE(d.phase() == DrivePhase::kConfiguring);
  CHECK_EQUAL(1U, d.counters().unexpected_bootups);
}

TEST(DriveMaster, GivenRefusingSinkThenSendFailuresAreCountedAndRetried) {
  d.start(0);
  rec.refuse = true;
  d.process(0, rec);
  CHECK_EQUAL(1U, d.counters().send_failures);
  rec.refuse = false;
  d.process(10, rec);
  CHECK_EQUAL(1, rec.count(0x000));
}

TEST_GROUP(BusMaster){
  Recorder rec;
  BusMaster bus;
};

TEST(BusMaster, GivenSixDrivesRunningThenCycleIsRpdosThenSyncAndNoHeap) {
  std::uint64_t t = 1000;
  bus.start(t);
  bus.cycle(t, rec);
  CHECK_EQUAL(6, rec.count(0x000));
  CHECK_EQUAL(1, rec.count(0x77F));  // master heartbeat
  for (std::uint8_t n = 1; n <= 6; ++n) bus.on_frame(bootup(n), t + 1);
  for (int i = 0; i < bus.drive(0).plan().count; ++i) {
    rec.clear();
    bus.cycle(t += 4000, rec);
    for (const Frame& f : rec.frames)
      if (f.id > 0x600 && f.id <= 0x606) bus.on_frame(answer(f), t + 1);
  }
  rec.clear();
  bus.cycle(t += 4000, rec);
  CHECK_EQUAL(6, rec.count(0x000));  // NMT start
  for (std::uint8_t n = 1; n <= 6; ++n) bus.on_frame(hb(n), t + 1);
  bus.request(hal::DriveRequest::kEnable);
  for (std::uint8_t n = 1; n <= 6; ++n) bus.on_frame(tpdo(n, hal::DriveState::kOperationEnabled), t + 2);
  CHECK_TRUE(bus.all_in(hal::DriveState::kOperationEnabled));
  rec.frames.reserve(64);
  rec.clear();
  hal::JointCommand cmd;
  cmd.velocity_rad_s = {0.1, 0.2, 0.3, -0.1, -0.2, -0.3};
  hal::JointBusFeedback fb;
  {
    ivpf::test::AllocScope scope;
    bus.write(cmd);
    bus.cycle(t += 4000, rec);
    CHECK_TRUE(bus.read(fb));
    CHECK_EQUAL(0U, scope.stats().allocations);
  }
  CHECK_EQUAL(7, static_cast<int>(rec.frames.size()));
  CHECK_EQUAL(0x080U, rec.frames[6].id);
  CHECK_EQUAL(0x201U, rec.frames[0].id);
  CHECK_EQUAL(-300000, get_i32(rec.frames[5], 2));
  CHECK_TRUE(bus.awaiting_reply());  // TPDOs due after SYNC
  for (std::uint8_t n = 1; n <= 6; ++n) bus.on_frame(tpdo(n, hal::DriveState::kOperationEnabled), t + 500);
  CHECK_FALSE(bus.awaiting_reply());
}

TEST(BusMaster, GivenUnknownFramesAndBadRequestsThenCounted) {
  bus.on_frame(co::encode_rpdo1(9, {0, 0}), 1);  // not one of our drives' RPDO1
  bus.request(hal::DriveRequest::kEnable, 7);
  CHECK_EQUAL(1U, bus.unknown_frames());
  CHECK_EQUAL(2U, bus.error_count());
  hal::ObstacleList l;
  CHECK_FALSE(bus.read(l));
}

// ---- master behaviour: bit 9, NMT state, EMCY history, bus events, a second master ---------------

TEST(DriveMaster, GivenStatuswordWithoutRemoteBitThenLostAtThatTpdoAndBackWhenSet) {
  std::uint64_t t = bring_up(d, rec);
  d.request(hal::DriveRequest::kEnable);
  d.on_frame(tpdo(1, hal::DriveState::kOperationEnabled), t += 100);
  CHECK_TRUE(d.state() == hal::DriveState::kOperationEnabled);
  Frame local = co::encode_tpdo1(1, {co::encode_state(hal::DriveState::kOperationEnabled), 0, 0});
  d.on_frame(local, t += 100);  // the same state, bit 9 clear
  CHECK_TRUE(d.state() == hal::DriveState::kLost);
  CHECK_TRUE(d.link_fault() == LinkFault::kNotRemote);
  CHECK_FALSE(d.feedback(t).fresh);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0, get_i32(*rec.last(0x201), 2));  // no target to a drive that is not listening
  d.on_frame(tpdo(1, hal::DriveState::kOperationEnabled), t += 100);
  CHECK_TRUE(d.state() == hal::DriveState::kOperationEnabled);
  CHECK_EQUAL(1U, d.counters().link_faults);
}

TEST(DriveMaster, GivenHeartbeatPreOperationalWhileRunningThenLostUntilFaultResetReBringsUp) {
  std::uint64_t t = bring_up(d, rec);
  d.on_frame(tpdo(1, hal::DriveState::kOperationEnabled), t += 100);
  d.on_frame(hb(1, co::NmtState::kPreOperational), t += 100);
  CHECK_TRUE(d.state() == hal::DriveState::kLost);
  CHECK_TRUE(d.link_fault() == LinkFault::kPreOperational);
  CHECK_TRUE(d.nmt_state() == co::NmtState::kPreOperational);
  d.on_frame(tpdo(1, hal::DriveState::kOperationEnabled), t += 100);
  CHECK_TRUE(d.state() == hal::DriveState::kLost);  // latched: a PDO does not undo it
  d.on_frame(hb(1, co::NmtState::kStopped), t += 100);
  CHECK_TRUE(d.link_fault() == LinkFault::kStopped);
  d.request(hal::DriveRequest::kFaultReset);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_TRUE(d.phase() == DrivePhase::kResetting);
  CHECK_EQUAL(0x82, rec.last(0x000)->data[0]);  // reset communication again
  CHECK_TRUE(d.link_fault() == LinkFault::kNone);
  CHECK_EQUAL(2U, d.counters().bring_ups);
}

TEST(DriveMaster, GivenEmcysThenHistoryKeepsCodesCountsRepeatsAndTreatsZeroAsReset) {
  std::uint64_t t = bring_up(d, rec);
  d.on_frame(co::encode_emcy({1, co::emcy::kTemperature, 0x09, {}}), t += 10);
  d.on_frame(co::encode_emcy({1, co::emcy::kTemperature, 0x09, {}}), t += 10);
  d.on_frame(co::encode_emcy({1, co::emcy::kTemperature, 0x09, {}}), t += 10);
  CHECK_EQUAL(1, d.emcy_count());
  CHECK_EQUAL(2, d.emcy(0).repeats);
  CHECK_EQUAL(3U, d.counters().emcy);  // every occurrence counts as an error
  d.on_frame(co::encode_emcy({1, co::emcy::kNoError, 0x00, {}}), t += 10);
  CHECK_EQUAL(0, d.last_emcy());
  CHECK_EQUAL(3U, d.counters().emcy);  // the reset is not an error
  CHECK_EQUAL(1U, d.counters().emcy_resets);
  d.on_frame(co::encode_emcy({1, co::emcy::kDcLinkOverVoltage, 0x05, {}}), t += 10);
  CHECK_EQUAL(3, d.emcy_count());
  CHECK_EQUAL(co::emcy::kDcLinkOverVoltage, d.emcy(0).code);
  CHECK_EQUAL(co::emcy::kNoError, d.emcy(1).code);
  CHECK_EQUAL(co::emcy::kTemperature, d.emcy(2).code);
  for (int i = 0; i < 20; ++i) {
    d.on_frame(co::encode_emcy({1, static_cast<std::uint16_t>(0x5000 + i), 0x01, {}}), t += 10);
  }
  CHECK_EQUAL(kEmcyHistory, d.emcy_count());
  CHECK_EQUAL(0x5013, d.emcy(0).code);
  CHECK_EQUAL(0x5013 - (kEmcyHistory - 1), d.emcy(kEmcyHistory - 1).code);
}

TEST(BusMaster, GivenErrorPassiveThenLatchedUntilErrorActive) {
  bus.on_bus_event(BusEvent::kErrorPassive, 10);
  bus.on_bus_event(BusEvent::kErrorPassive, 20);
  CHECK_TRUE(bus.bus_status().error_passive);
  CHECK_EQUAL(1U, bus.bus_status().passive_episodes);
  bus.on_bus_event(BusEvent::kErrorActive, 30);  // the drives powered up and ACK
  CHECK_FALSE(bus.bus_status().error_passive);
  bus.on_bus_event(BusEvent::kErrorPassive, 40);
  CHECK_EQUAL(2U, bus.bus_status().passive_episodes);
}

TEST(BusMaster, GivenBusOffThenRestartReRunsEveryBringUp) {
  std::uint64_t t = 1000;
  bus.start(t);
  bus.cycle(t, rec);
  for (std::uint8_t n = 1; n <= 6; ++n) bus.on_frame(bootup(n), t + 1);
  CHECK_TRUE(bus.drive(0).phase() == DrivePhase::kConfiguring);
  bus.on_bus_event(BusEvent::kBusOff, t += 10);
  CHECK_TRUE(bus.bus_status().bus_off);
  bus.on_bus_event(BusEvent::kRestarted, t += 10);
  CHECK_FALSE(bus.bus_status().bus_off);
  CHECK_EQUAL(1U, bus.bus_status().restarts);
  rec.clear();
  bus.cycle(t += 4000, rec);
  CHECK_EQUAL(6, rec.count(0x000));  // reset communication to all six
  for (int j = 0; j < 6; ++j) {
    CHECK_TRUE(bus.drive(j).phase() == DrivePhase::kResetting);
    CHECK_EQUAL(2U, bus.drive(j).counters().bring_ups);
  }
}

TEST(BusMaster, GivenAForeignSyncNmtOrMasterHeartbeatThenSecondMasterStopsEveryJoint) {
  const Frame foreign[] = {co::encode_sync(), co::encode_nmt(co::NmtCommand::kStart, 0), hb(0x7F),
                           co::encode_rpdo1(4, {0x0F, 1000})};
  for (const Frame& f : foreign) {
    BusMaster m;
    hal::JointBusFeedback fb;
    m.on_frame(f, 100);
    CHECK_TRUE(m.bus_status().second_master);
    CHECK_EQUAL(f.id, m.bus_status().second_master_id);
    m.read(fb);
    for (const auto& j : fb.joints) CHECK_TRUE(j.state == hal::DriveState::kLost);
  }
  hal::JointBusFeedback fb;
  bus.on_frame(hb(0x05), 100);  // a drive's heartbeat is not a master's
  bus.on_frame(co::encode_rpdo1(9, {0x0F, 0}), 100);  // an RPDO1 of a node not ours
  CHECK_FALSE(bus.bus_status().second_master);
}

TEST(BusMaster, GivenThePhaseApiThenSyncOnlyWhenRunningAndCommandsCarryRpdosAndHeartbeat) {
  std::uint64_t t = 1000;
  bus.start(t);
  CHECK_FALSE(bus.send_sync(t, rec));  // nothing running: no SYNC
  CHECK_EQUAL(0, rec.count(0x080));
  bus.send_commands(t, rec);
  CHECK_EQUAL(6, rec.count(0x000));
  CHECK_EQUAL(1, rec.count(0x77F));
  for (std::uint8_t n = 1; n <= 6; ++n) bus.on_frame(bootup(n), t + 1);
  for (int i = 0; i < bus.drive(0).plan().count; ++i) {
    rec.clear();
    bus.send_commands(t += 4000, rec);
    for (const Frame& f : rec.frames)
      if (f.id > 0x600 && f.id <= 0x606) bus.on_frame(answer(f), t + 1);
  }
  bus.send_commands(t += 4000, rec);
  for (std::uint8_t n = 1; n <= 6; ++n) bus.on_frame(hb(n), t + 1);
  CHECK_TRUE(bus.any_running());
  CHECK_FALSE(bus.any_failed());
  rec.clear();
  CHECK_TRUE(bus.send_sync(t += 4000, rec));
  CHECK_EQUAL(1, static_cast<int>(rec.frames.size()));
  CHECK_TRUE(bus.awaiting_feedback());
  for (std::uint8_t n = 1; n <= 6; ++n) bus.on_frame(tpdo(n, hal::DriveState::kSwitchOnDisabled), t + 100);
  CHECK_FALSE(bus.awaiting_feedback());
  rec.clear();
  bus.send_commands(t + 200, rec);
  CHECK_EQUAL(6, static_cast<int>(rec.frames.size()));  // six RPDO1, heartbeat not yet due
  CHECK_EQUAL(0x201U, rec.frames[0].id);
}

TEST(DriveMaster, GivenConfiguredFactorGroupThenFeedbackAndTargetsAreScaledWithIt) {
  DriveConfig c;
  c.factor = {1048576, 1, 1, 1, si::velocity(-5, si::kRadian, si::kSecond)};  // 2^20 per turn, 10 urad/s
  Cia402Drive u{c};
  std::uint64_t t = bring_up(u, rec);
  u.request(hal::DriveRequest::kEnable);
  u.set_target_velocity(0.5);
  u.on_frame(tpdo(1, hal::DriveState::kOperationEnabled, 1 << 19, 300), t += 100);
  DOUBLES_EQUAL(M_PI, u.feedback(t).position_rad, 1e-12);  // half a turn
  DOUBLES_EQUAL(0.3, u.feedback(t).velocity_rad_s, 1e-12);  // 0x2100: 300 x 1e-3 rad/s
  rec.clear();
  u.process(t += 1000, rec);
  CHECK_EQUAL(50000, get_i32(*rec.last(0x201), 2));  // 0.5 rad/s in 10 urad/s increments
}

TEST(DriveMaster, GivenUnitsReadThenTheDrivesFactorGroupIsUploadedAndConvertedInSi) {
  DriveConfig c;
  c.units = UnitsPolicy::kRead;
  Cia402Drive u{c};
  std::uint64_t t = 1000;
  u.start(t);
  u.process(t, rec);
  u.on_frame(bootup(1), t += 100);
  const std::vector<co::Sdo> got = configure(u, rec, t);
  int uploads = 0;
  for (const co::Sdo& s : got) {
    CHECK_FALSE(s.kind == co::SdoKind::kDownloadRequest && (s.index == 0x608F || s.index == 0x6091 || s.index == 0x60A9));
    uploads += s.kind == co::SdoKind::kUploadRequest && (s.index == 0x608F || s.index == 0x6091 || s.index == 0x60A9);
  }
  CHECK_EQUAL(5, uploads);
  CHECK_TRUE(u.phase() == DrivePhase::kStarting);
  // drive_value(): 2^20 increments per motor turn, 50:1, 10^-4 degree/s
  DOUBLES_EQUAL(2.0 * M_PI / 1048576.0 / 50.0, u.units().position_rad, 1e-20);
  DOUBLES_EQUAL(M_PI / 180.0 * 1e-4, u.units().velocity_rad_s, 1e-20);
  rec.clear();
  u.process(t += 1000, rec);
  u.on_frame(hb(1), t += 100);
  u.request(hal::DriveRequest::kEnable);
  // 50 x 2^20 increments = one joint turn; 0x2100 = 1000 x 10^-2 degree/s = 10 degree/s
  u.on_frame(tpdo(1, hal::DriveState::kOperationEnabled, 50 * 1048576 / 4, 1000), t += 100);
  DOUBLES_EQUAL(M_PI / 2.0, u.feedback(t).position_rad, 1e-9);
  DOUBLES_EQUAL(10.0 * M_PI / 180.0, u.feedback(t).velocity_rad_s, 1e-12);
  u.set_target_velocity(M_PI / 180.0);  // 1 degree/s = 10^4 increments
  rec.clear();
  u.process(t += 1000, rec);
  CHECK_EQUAL(10000, get_i32(*rec.last(0x201), 2));
}

TEST(DriveMaster, GivenUnitsReadWhenTheDrivesFactorGroupIsUnusableOrNotTheExpectedThenNamedStartUpError) {
  DriveConfig c;
  c.units = UnitsPolicy::kRead;
  {
    Cia402Drive u{c};
    std::uint64_t t = 1000;
    u.start(t);
    u.process(t, rec);
    u.on_frame(bootup(1), t += 100);
    // A drive in rpm: 0x2100 would count 100 rpm.
    for (int i = 0; i < 100 && u.phase() == DrivePhase::kConfiguring; ++i) {
      rec.clear();
      u.process(t += 1000, rec);
      u.on_frame(answer(*rec.last(0x601), 0x60A9, 0x00B44700), t += 100);
    }
    CHECK_TRUE(u.phase() == DrivePhase::kFailed);
    CHECK_TRUE(u.bring_up_error().kind == BringUpError::Kind::kUnitsMismatch);
    char b[200];
    format(u.bring_up_error(), b, sizeof b);
    STRCMP_EQUAL("node 1: factor group mismatch in 0x60A9:00: 0x2100 coarser than 1e-3 rad/s per increment", b);
  }
  c.factor_expected = 1U << 2;  // the gear must be what the configuration says (100:1)
  Cia402Drive u{c};
  std::uint64_t t = 1000;
  u.start(t);
  u.process(t, rec);
  u.on_frame(bootup(1), t += 100);
  configure(u, rec, t);
  CHECK_TRUE(u.phase() == DrivePhase::kFailed);
  char b[200];
  format(u.bring_up_error(), b, sizeof b);
  STRCMP_EQUAL("node 1: factor group mismatch in 0x6091:01: read 0x00000032, want 0x00000064", b);
}

TEST(DriveMaster, GivenAFactorGroupTheMasterCannotUseThenNothingIsSentAndTheUnitsAreNamed) {
  FactorGroup f{};
  DriveUnits u;
  std::uint16_t index = 0;
  const char* why = nullptr;
  CHECK_TRUE(check_units(f, u, index, why));
  DOUBLES_EQUAL(2.0 * M_PI / 6553600.0, u.position_rad, 1e-20);  // the default: 65536 x 100 per joint turn
  DOUBLES_EQUAL(1e-6, u.velocity_rad_s, 1e-20);
  DOUBLES_EQUAL(1e-4, u.velocity16_rad_s, 1e-18);
  f.gear_shaft_revolutions = 0;
  CHECK_FALSE(check_units(f, u, index, why));
  CHECK_EQUAL(0x6091, index);
  f = FactorGroup{};
  f.encoder_increments = 4096;
  f.gear_motor_revolutions = 1;  // 1.5 mrad per increment
  CHECK_FALSE(check_units(f, u, index, why));
  CHECK_EQUAL(0x608F, index);
  f = FactorGroup{};
  f.si_unit_velocity = 0xFA110300;  // steradian per second
  CHECK_FALSE(check_units(f, u, index, why));
  CHECK_EQUAL(0x60A9, index);
  f.si_unit_velocity = si::velocity(-7, si::kRadian, si::kSecond);  // 0x2100 would reach 0.33 rad/s only
  CHECK_FALSE(check_units(f, u, index, why));
  STRCMP_EQUAL("0x2100 range below +-1 rad/s", why);
  DriveConfig c;
  c.factor = f;
  CHECK_FALSE(make_config_plan(c).ok);
  Cia402Drive d2{c};
  d2.start(0);
  CHECK_TRUE(d2.bring_up_error().kind == BringUpError::Kind::kBadConfig);
  rec.clear();
  d2.process(0, rec);
  CHECK_EQUAL(0, static_cast<int>(rec.frames.size()));
}
