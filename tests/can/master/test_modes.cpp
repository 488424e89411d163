// The master's operating modes against a scripted drive (CiA 402): cyclic synchronous position and
// interpolated position (the velocity command integrated into the set-point every SYNC, with the
// master's own following-error supervision), profile velocity, the standard feedback (0x606C in
// TPDO2), and the transactional bring-up (reset communication after a configuration that failed
// part-way). Time is an argument; nothing sleeps.
#include "device_rig.hpp"  // before CppUTest: its standard headers (CppUTest redefines new)

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <vector>

#include "alloc_counter.hpp"
#include "can/master/master.hpp"

namespace co = can::co;
using can::co::Frame;
using namespace can::master;

namespace {

using Recorder = cantest::FrameLog;

constexpr std::uint16_t kOperationEnabled = 0x0237;  // 0x27 with bit 9 (remote) and bit 4 (voltage)

// A drive that has every mode and answers its mode display with `mode`.
struct ScriptedDrive {
  std::int8_t mode = 9;
  std::uint16_t abort_index = 0;  // an abort on the first download to this index
  Frame answer(const Frame& req) const {
    std::uint8_t node = 0;
    co::Sdo s{};
    CHECK_TRUE(co::decode_sdo_request(req, node, s) == co::Status::kOk);
    if (s.index == abort_index && s.kind == co::SdoKind::kDownloadRequest) {
      return co::encode_sdo_response(node, {co::SdoKind::kAbort, s.index, s.subindex, co::abort_code::kNotMappable, 0});
    }
    if (s.kind == co::SdoKind::kUploadRequest) {
      std::uint32_t v = 0;
      switch (s.index) {
        case 0x1000: v = 0x00020192; break;
        case 0x6502: v = 0x1C4; break;  // pv, ip, csp, csv
        case 0x6061: v = static_cast<std::uint8_t>(mode); break;
        case 0x1014: v = 0x80U + node; break;
        default: v = 0; break;
      }
      return co::encode_sdo_response(node, {co::SdoKind::kUploadResponse, s.index, s.subindex, v, 4});
    }
    return co::encode_sdo_response(node, {co::SdoKind::kDownloadResponse, s.index, s.subindex, 0, 0});
  }
};

// Runs the configuration; returns the SDO requests in order.
std::vector<co::Sdo> configure(Cia402Drive& d, const ScriptedDrive& drive, Recorder& rec, std::uint64_t& t) {
  std::vector<co::Sdo> reqs;
  for (int i = 0; i < 120 && d.phase() == DrivePhase::kConfiguring; ++i) {
    rec.frames.clear();
    d.process(t += 1000, rec);
    const Frame* req = rec.last(0x600U + d.config().node);
    CHECK(req != nullptr);
    std::uint8_t node = 0;
    co::Sdo s{};
    co::decode_sdo_request(*req, node, s);
    reqs.push_back(s);
    d.on_frame(drive.answer(*req), t += 100);
  }
  return reqs;
}

// Node 1 in `mode` with the standard feedback, brought to kRunning.
std::uint64_t bring_up(Cia402Drive& d, const ScriptedDrive& drive, Recorder& rec, std::uint64_t t = 1000) {
  d.start(t);
  d.process(t, rec);
  d.on_frame(co::encode_heartbeat(1, co::NmtState::kBootUp), t += 100);
  configure(d, drive, rec, t);
  CHECK_TRUE(d.phase() == DrivePhase::kStarting);
  d.process(t += 1000, rec);
  d.on_frame(co::encode_heartbeat(1, co::NmtState::kOperational), t += 100);
  CHECK_TRUE(d.phase() == DrivePhase::kRunning);
  return t;
}

DriveConfig config(OperatingMode m) {
  DriveConfig c;
  c.mode = m;
  c.velocity_feedback = VelocityFeedback::kVelocityActual;
  c.error_code_feedback = true;
  if (m == OperatingMode::kCyclicSyncPosition) c.optional[static_cast<std::size_t>(Optional::kFollowingWindow)] = ObjectUse::kWrite;
  return c;
}

// One SYNC period: SYNC seen, the drive's TPDOs at `position` / `velocity`, then the master's RPDO1.
co::Rpdo1 cycle(Cia402Drive& d, Recorder& rec, std::uint64_t& t, std::int32_t position, std::int32_t velocity = 0,
                std::uint16_t statusword = kOperationEnabled) {
  d.note_sync(t);
  d.on_frame(co::encode_heartbeat(1, co::NmtState::kOperational), t + 100);  // the drive's heartbeat, kept alive
  d.on_frame(co::encode_tpdo1_standard(1, statusword, position), t + 200);
  d.on_frame(co::encode_tpdo2(1, {velocity, 0, true}), t + 250);
  rec.frames.clear();
  d.process(t += 4000, rec);
  co::Rpdo1 r{};
  std::uint8_t node = 0;
  CHECK_TRUE(co::decode_rpdo1(*rec.last(0x201), node, r) == co::Status::kOk);
  return r;
}

}  // namespace

TEST_GROUP(Modes) {
  Recorder rec;
};

TEST(Modes, GivenEachModeThenThePlanWritesItMapsItsTargetAndChecksItsDisplay) {
  const struct {
    OperatingMode mode;
    std::uint32_t target_entry;
    std::uint32_t mode_bit;
  } rows[] = {{OperatingMode::kCyclicSyncVelocity, 0x60FF0020, 0x100},
              {OperatingMode::kCyclicSyncPosition, 0x607A0020, 0x080},
              {OperatingMode::kInterpolatedPosition, 0x60C10120, 0x040},
              {OperatingMode::kProfileVelocity, 0x60FF0020, 0x004}};
  for (const auto& r : rows) {
    DriveConfig c = config(r.mode);
    if (r.mode == OperatingMode::kProfileVelocity) {
      c.optional[static_cast<std::size_t>(Optional::kInterpolationPeriod)] = ObjectUse::kSkip;
      c.optional[static_cast<std::size_t>(Optional::kInterpolationIndex)] = ObjectUse::kSkip;
    }
    const ConfigPlan p = make_config_plan(c);
    CHECK_TRUE(p.ok);
    bool mapped = false, written = false, displayed = false, modes = false, window = false, interpolation = false;
    for (int i = 0; i < p.count; ++i) {
      const ConfigStep& st = p.steps[static_cast<std::size_t>(i)];
      const bool w = st.kind == co::SdoKind::kDownloadRequest;
      mapped = mapped || (w && st.index == 0x1600 && st.subindex == 2 && st.value == r.target_entry);
      written = written || (w && st.index == 0x6060 && st.value == static_cast<std::uint32_t>(r.mode));
      displayed = displayed || (!w && st.index == 0x6061 && st.value == static_cast<std::uint32_t>(r.mode));
      modes = modes || (!w && st.index == 0x6502 && st.value == r.mode_bit && st.check == StepCheck::kAllBits);
      window = window || (w && st.index == 0x6065);
      interpolation = interpolation || st.index == 0x60C2;
      // Standard feedback: TPDO1 = 0x6041 + 0x6064 (2 entries), TPDO2 = 0x606C + 0x603F, enabled.
      if (w && st.index == 0x1A00 && st.subindex == 3) FAIL("0x1A00:03 written: TPDO1 has two entries");
    }
    CHECK_TEXT(mapped, to_string(r.mode));
    CHECK_TEXT(written, to_string(r.mode));
    CHECK_TEXT(displayed, to_string(r.mode));
    CHECK_TEXT(modes, to_string(r.mode));
    CHECK_EQUAL(r.mode == OperatingMode::kCyclicSyncPosition, window);
    CHECK_EQUAL(r.mode != OperatingMode::kProfileVelocity, interpolation);
  }
}

TEST(Modes, GivenCspWhenCommandedThenTheSetPointIntegratesTheVelocityEverySyncFromTheActualPosition) {
  Cia402Drive d{config(OperatingMode::kCyclicSyncPosition)};
  ScriptedDrive drive;
  drive.mode = 8;
  std::uint64_t t = bring_up(d, drive, rec);
  d.request(hal::DriveRequest::kEnable);
  d.set_target_velocity(0.1);
  // Not yet enabled: the set-point is the actual position (no jump at enable).
  const co::Rpdo1 first = cycle(d, rec, t, 100000, 0, 0x0250);  // switch on disabled
  CHECK_EQUAL(100000, first.target_velocity);
  // Enabled: +0.1 rad/s x 4 ms = 4e-4 rad = 417.2 increments of 2 pi / 6553600 rad per SYNC.
  const double per_sync = 0.1 * 0.004 / (2.0 * 3.14159265358979323846 / 6553600.0);
  DOUBLES_EQUAL(417.2, per_sync, 0.05);
  std::int32_t position = 100000;
  std::int32_t sent = 0;
  {
    ivpf::test::AllocScope scope;
    for (int k = 1; k <= 50; ++k) {
      sent = cycle(d, rec, t, position).target_velocity;
      position = sent;  // a drive that follows exactly
    }
    CHECK_EQUAL(0U, scope.stats().allocations);
  }
  CHECK_EQUAL(static_cast<std::int32_t>(std::lround(100000 + 50 * per_sync)), sent);
  CHECK_EQUAL(0x000F, d.last_controlword());
  CHECK_FALSE(d.following_fault());
  // The velocity feedback comes from 0x606C in TPDO2: 100000 x 10^-6 rad/s.
  cycle(d, rec, t, position, 100000);
  DOUBLES_EQUAL(0.1, d.feedback(t).velocity_rad_s, 1e-12);
}

TEST(Modes, GivenCspWhenTheDriveDoesNotFollowThenFollowingErrorFaultQuickStopAndResetClearsIt) {
  Cia402Drive d{config(OperatingMode::kCyclicSyncPosition)};
  ScriptedDrive drive;
  drive.mode = 8;
  std::uint64_t t = bring_up(d, drive, rec);
  d.request(hal::DriveRequest::kEnable);
  d.set_target_velocity(0.1);
  // The drive lags: 200 increments per SYNC for 417.2 commanded. At SYNC k the set-point is
  // k x 417.2 ahead of the start, the position (k - 1) x 200: the error passes the 0.05 rad window
  // (52151.9 increments) at k x 217.2 + 200 > 52151.9, k = 240.
  const double unit = 2.0 * 3.14159265358979323846 / 6553600.0;
  const double per_sync = 0.1 * 0.004 / unit;
  const int expected = static_cast<int>(std::floor((0.05 / unit - 200.0) / (per_sync - 200.0))) + 1;
  CHECK_EQUAL(240, expected);
  int k = 0;
  std::int32_t position = 0;
  while (k < 400 && !d.following_fault()) {
    cycle(d, rec, t, position);
    position += 200;
    ++k;
  }
  CHECK_EQUAL(expected, k);
  CHECK_EQUAL(1U, d.counters().following_errors);
  CHECK_TRUE(d.state() == hal::DriveState::kFault);
  // The next RPDO1: quick stop, the set-point back at the actual position.
  const co::Rpdo1 r = cycle(d, rec, t, position);
  CHECK_EQUAL(co::cw::kQuickStop, r.controlword);
  CHECK_EQUAL(position, r.target_velocity);
  d.request(hal::DriveRequest::kFaultReset);
  CHECK_FALSE(d.following_fault());
  CHECK_TRUE(d.state() == hal::DriveState::kOperationEnabled);
}

namespace {

// A drive that reaches its position set-point within one SYNC as far as its acceleration allows
// (the emulator's cyclic synchronous position, can/device): the velocity (set-point - position) / dt,
// limited to a change of accel x dt per SYNC. Returns the largest |set-point - position| in rad
// over `syncs` SYNCs of `command` rad/s, then as many of -command (a reversal); `faulted` whether the
// master's supervision stopped it.
double follow(double setpoint_accel, double command, int syncs, bool& faulted) {
  DriveConfig c = config(OperatingMode::kCyclicSyncPosition);
  c.setpoint_accel_rad_s2 = setpoint_accel;
  Cia402Drive d{c};
  ScriptedDrive drive;
  drive.mode = 8;
  Recorder rec;
  std::uint64_t t = bring_up(d, drive, rec);
  d.request(hal::DriveRequest::kEnable);
  const double unit = 2.0 * 3.14159265358979323846 / 6553600.0;
  const double dt = 0.004;
  const double accel = 2.0;  // the drive's, rad/s^2
  double q = 0.0;            // rad
  double v = 0.0;            // rad/s
  double worst = 0.0;
  faulted = false;
  for (int k = 0; k < 2 * syncs && !faulted; ++k) {
    d.set_target_velocity(k < syncs ? command : -command);
    const auto position = static_cast<std::int32_t>(std::lround(q / unit));
    const co::Rpdo1 r = cycle(d, rec, t, position, static_cast<std::int32_t>(std::lround(v * 1e6)));
    faulted = d.following_fault();
    if (d.last_controlword() != 0x000F) continue;  // not yet enabled: the set-point is the position
    const double sp = static_cast<double>(r.target_velocity) * unit;
    worst = std::fmax(worst, std::fabs(sp - q));
    const double want = (sp - q) / dt;
    v = std::fmax(v - accel * dt, std::fmin(v + accel * dt, want));
    q += v * dt;
  }
  return worst;
}

}  // namespace

TEST(Modes, GivenCspWithTheDrivesAccelerationThenTheSetPointRampsAndAStepNeverBecomesAFollowingError) {
  // The IVPF's first command stepped joint 5 to 0.575 rad/s: integrated at once, a 2 rad/s^2 drive
  // falls v^2 / 2a = 0.083 rad behind, past the 0.05 rad supervision (measured on vcan, docs/can.md).
  bool faulted = false;
  follow(0.0, 0.575, 150, faulted);
  CHECK_TRUE(faulted);
  // Ramped within the drive's 2 rad/s^2: the set-point stays within a few SYNCs of motion, through
  // the step and the reversal to -0.575 rad/s, and the supervision never trips.
  const double worst = follow(2.0, 0.575, 150, faulted);
  CHECK_FALSE(faulted);
  CHECK_TRUE(worst < 0.575 * 0.004 * 2.0);
  CHECK_TRUE(worst > 0.0);
}

TEST(Modes, GivenCspWithAnAccelerationThenEachSyncsStepGrowsByAccelTimesDtSquared) {
  DriveConfig c = config(OperatingMode::kCyclicSyncPosition);
  c.setpoint_accel_rad_s2 = 2.0;
  Cia402Drive d{c};
  ScriptedDrive drive;
  drive.mode = 8;
  std::uint64_t t = bring_up(d, drive, rec);
  d.request(hal::DriveRequest::kEnable);
  d.set_target_velocity(0.5);
  const double unit = 2.0 * 3.14159265358979323846 / 6553600.0;
  std::int32_t position = 100000;
  cycle(d, rec, t, position, 0, 0x0250);  // switch on disabled: not driven
  double setpoint = 100000.0;
  std::int32_t sent = 0;
  {
    ivpf::test::AllocScope scope;
    for (int k = 1; k <= 100; ++k) {
      sent = cycle(d, rec, t, position).target_velocity;
      // SYNC k: the set-point's speed min(k x 2 rad/s^2 x 4 ms, 0.5 rad/s), 63 SYNCs to full speed.
      setpoint += std::fmin(k * 2.0 * 0.004, 0.5) * 0.004 / unit;
      CHECK_EQUAL(static_cast<std::int32_t>(std::lround(setpoint)), sent);
      position = sent;
    }
    CHECK_EQUAL(0U, scope.stats().allocations);
  }
  // A stop command ramps down the same way: the first step after it is one a*dt^2 shorter, not 0.
  d.set_target_velocity(0.0);
  const std::int32_t next = cycle(d, rec, t, position).target_velocity;
  DOUBLES_EQUAL((0.5 - 2.0 * 0.004) * 0.004 / unit, static_cast<double>(next - position), 1.0);
}

TEST(Modes, GivenInterpolatedPositionThenOperationEnabledCarriesBit4AndTheSetPointMoves) {
  Cia402Drive d{config(OperatingMode::kInterpolatedPosition)};
  ScriptedDrive drive;
  drive.mode = 7;
  std::uint64_t t = bring_up(d, drive, rec);
  d.request(hal::DriveRequest::kEnable);
  d.set_target_velocity(-0.05);
  cycle(d, rec, t, 5000);
  const co::Rpdo1 r = cycle(d, rec, t, 5000);
  CHECK_EQUAL(0x001F, r.controlword);  // enable operation + enable ip mode (bit 4)
  CHECK(r.target_velocity < 5000);
  CHECK_EQUAL(static_cast<std::int32_t>(std::lround(5000 - 2 * 208.6)), r.target_velocity);
}

TEST(Modes, GivenStandardFeedbackThenTheDriveAwaitsBothTpdosOfTheSync) {
  Cia402Drive d{config(OperatingMode::kCyclicSyncVelocity)};
  ScriptedDrive drive;
  std::uint64_t t = bring_up(d, drive, rec);
  d.note_sync(t);
  CHECK_TRUE(d.awaiting_reply());
  d.on_frame(co::encode_tpdo1_standard(1, kOperationEnabled, 42), t + 100);
  CHECK_TRUE(d.awaiting_reply());  // TPDO2 still owed
  d.on_frame(co::encode_tpdo2(1, {-250000, 0x0000, true}), t + 200);
  CHECK_FALSE(d.awaiting_reply());
  const hal::JointFeedback fb = d.feedback(t + 300);
  DOUBLES_EQUAL(-0.25, fb.velocity_rad_s, 1e-12);
  DOUBLES_EQUAL(42 * 2.0 * 3.14159265358979323846 / 6553600.0, fb.position_rad, 1e-12);
  // An 8-byte TPDO1 (the 0x2100 layout) is malformed for this drive.
  const std::uint32_t bad = d.counters().bad_frames;
  d.on_frame(co::encode_tpdo1(1, {kOperationEnabled, 0, 0}), t + 400);
  CHECK_EQUAL(bad + 1, d.counters().bad_frames);
}

TEST(Modes, GivenAConfigurationThatFailsAfterWritesThenResetCommunicationPutsTheDriveBack) {
  Cia402Drive d{config(OperatingMode::kCyclicSyncVelocity)};
  ScriptedDrive drive;
  drive.abort_index = 0x1A01;  // TPDO2's mapping refused, after RPDO1 and TPDO1 were written
  std::uint64_t t = 1000;
  d.start(t);
  d.process(t, rec);
  d.on_frame(co::encode_heartbeat(1, co::NmtState::kBootUp), t += 100);
  configure(d, drive, rec, t);
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
  CHECK_EQUAL(0x1A01, d.bring_up_error().index);
  rec.frames.clear();
  d.process(t += 1000, rec);
  const Frame* nmt = rec.last(0x000);
  CHECK(nmt != nullptr);
  CHECK_EQUAL(0x82, nmt->data[0]);  // reset communication
  CHECK_EQUAL(1, nmt->data[1]);
  CHECK_EQUAL(1U, d.counters().rollbacks);
  // Once only, and the refusal stays.
  rec.frames.clear();
  d.process(t += 1000, rec);
  CHECK_EQUAL(0, static_cast<int>(rec.frames.size()));
  CHECK_TRUE(d.phase() == DrivePhase::kFailed);
}

TEST(Modes, GivenAFailureBeforeAnyWriteThenNothingIsReset) {
  Cia402Drive d{config(OperatingMode::kCyclicSyncVelocity)};
  ScriptedDrive drive;
  drive.mode = 3;  // answers the wrong mode only at the very end; fail the identity instead:
  DriveConfig c = config(OperatingMode::kCyclicSyncVelocity);
  c.vendor_id = 0x12345678;  // the drive answers 0
  Cia402Drive other{c};
  std::uint64_t t = 1000;
  other.start(t);
  other.process(t, rec);
  other.on_frame(co::encode_heartbeat(1, co::NmtState::kBootUp), t += 100);
  configure(other, drive, rec, t);
  CHECK_TRUE(other.phase() == DrivePhase::kFailed);
  CHECK_EQUAL(0x1018, other.bring_up_error().index);
  rec.frames.clear();
  other.process(t += 1000, rec);
  CHECK_EQUAL(0, rec.count(0x000));
  CHECK_EQUAL(0U, other.counters().rollbacks);
}
