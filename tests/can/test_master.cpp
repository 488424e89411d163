// The CiA 402 master against a scripted drive: every timeout is driven by the time argument, no
// sleeping. Given/When/Then in the test names.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "can/master.hpp"

using can::Frame;
using namespace can;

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
  return map::encode_tpdo1(n, {static_cast<std::uint16_t>(can::cia402::encode_state(s) | 0x0200), pos, vel});
}

// Answers the SDO request the drive master just sent, as a well-behaved drive would.
Frame answer(const Frame& req, std::uint32_t upload_value = 9) {
  std::uint8_t node = 0;
  co::Sdo s{};
  CHECK_TRUE(co::decode_sdo_request(req, node, s) == co::Status::kOk);
  if (s.kind == co::SdoKind::kUploadRequest) {
    return co::encode_sdo_response(node, {co::SdoKind::kUploadResponse, s.index, s.subindex, upload_value, 1});
  }
  return co::encode_sdo_response(node, {co::SdoKind::kDownloadResponse, s.index, s.subindex, 0, 0});
}

// Brings one drive master (node 1) from start() to kRunning; returns the time reached.
std::uint64_t bring_up(Cia402Drive& d, Recorder& rec, std::uint64_t t = 1000) {
  d.start(t);
  d.process(t, rec);
  CHECK_EQUAL(1, rec.count(0x000));
  d.on_frame(bootup(1), t += 100);
  for (int i = 0; i < 5; ++i) {
    rec.clear();
    d.process(t += 1000, rec);
    const Frame* req = rec.last(0x601);
    CHECK(req != nullptr);
    d.on_frame(answer(*req), t += 100);
  }
  CHECK_TRUE(d.phase() == DrivePhase::kStarting);
  rec.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0x01, rec.last(0x000)->data[0]);
  d.on_frame(hb(1), t += 100);
  CHECK_TRUE(d.phase() == DrivePhase::kRunning);
  return t;
}

}  // namespace

TEST_GROUP(DriveMaster){
  Recorder rec;
  Cia402Drive d{DriveConfig{}};
};

TEST(DriveMaster, GivenBootUpWhenConfiguredThenSdoSequenceIsMode9HeartbeatsAndModeCheck) {
  d.start(0);
  d.process(0, rec);
  CHECK_EQUAL(0x82, rec.frames[0].data[0]);  // reset communication first
  CHECK_TRUE(d.awaiting_reply());
  d.on_frame(bootup(1), 10);
  std::vector<Frame> reqs;
  std::uint64_t t = 10;
  for (int i = 0; i < 5; ++i) {
    rec.clear();
    d.process(t += 2000, rec);
    CHECK_EQUAL(1, static_cast<int>(rec.frames.size()));  // one SDO at a time
    reqs.push_back(rec.frames[0]);
    d.on_frame(answer(rec.frames[0]), t + 10);
  }
  std::uint8_t node = 0;
  co::Sdo s{};
  co::decode_sdo_request(reqs[0], node, s);
  CHECK_EQUAL(0x6060, s.index);
  CHECK_EQUAL(9U, s.value);
  co::decode_sdo_request(reqs[1], node, s);
  CHECK_EQUAL(0x1006, s.index);
  CHECK_EQUAL(4000U, s.value);
  co::decode_sdo_request(reqs[2], node, s);
  CHECK_EQUAL(0x1017, s.index);
  CHECK_EQUAL(100U, s.value);
  co::decode_sdo_request(reqs[3], node, s);
  CHECK_EQUAL(0x1016, s.index);
  CHECK_EQUAL(1, s.subindex);
  CHECK_EQUAL((0x7FU << 16) | 150U, s.value);
  co::decode_sdo_request(reqs[4], node, s);
  CHECK_TRUE(s.kind == co::SdoKind::kUploadRequest);
  CHECK_EQUAL(0x6061, s.index);
  CHECK_TRUE(d.phase() == DrivePhase::kStarting);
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
  d.on_frame(co::encode_sdo_response(1, {co::SdoKind::kAbort, 0x6060, 0, co::abort_code::kValueRange, 0}), 200);
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  CHECK_EQUAL(co::abort_code::kValueRange, d.last_abort());
}

TEST(DriveMaster, GivenDriveThatRefusesMode9ThenConfigFails) {
  d.start(0);
  d.process(0, rec);
  d.on_frame(bootup(1), 10);
  std::uint64_t t = 10;
  for (int i = 0; i < 5; ++i) {
    rec.clear();
    d.process(t += 1000, rec);
    d.on_frame(answer(rec.frames[0], 3), t + 10);  // modes display says 3
  }
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  CHECK_EQUAL(co::abort_code::kValueRange, d.last_abort());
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
  DOUBLES_EQUAL(1.0, fb.position_rad, 1e-12);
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
  for (int i = 0; i < 5; ++i) {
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
  bus.on_frame(map::encode_rpdo1(9, {0, 0}), 1);
  bus.request(hal::DriveRequest::kEnable, 7);
  CHECK_EQUAL(1U, bus.unknown_frames());
  CHECK_EQUAL(2U, bus.error_count());
  hal::ObstacleList l;
  CHECK_FALSE(bus.read(l));
}
