// The stand-ins' drives: the plant as their axis, then the master against six emulated drives
// (sim::standins::DriveBank) over an in-memory bus: the whole protocol without a kernel, checked
// against the same golden traces as the vcan suite.
#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include "can/master/master.hpp"
#include "sim/joint_plant.hpp"
#include "sim/standins/drive_emulator.hpp"
#include "device_rig.hpp"
#include "trace.hpp"

#include <CppUTest/TestHarness.h>

using can::co::Frame;
namespace co = can::co;
using hal::DriveState;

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

// ---- master + six emulated drives over an in-memory bus ----------------------------------------

namespace {
// The shared in-memory bus (tests/can/device_rig.hpp) with every delivered frame in the trace.
struct MemoryLoop : cantest::MemoryBus<sim::standins::DriveBank> {
  cantest::Trace trace;

  explicit MemoryLoop(const can::master::BusConfig& c = can::master::default_bus_config(), const can::co::FactorGroup* drives = nullptr)
      : MemoryBus{c} {
    for (int j = 0; drives != nullptr && j < 6; ++j) bank.drive(j).set_factor_defaults(*drives);
    power_on();
    seen = [this](const Frame& f) { trace.add(f); };
  }
  MemoryLoop(const MemoryLoop&) = delete;  // `seen` holds this loop's trace
  MemoryLoop& operator=(const MemoryLoop&) = delete;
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
  // 1 reset + 41 SDO transfers + NMT start + 3 controlwords + the TPDO that reports the state.
  CHECK_EQUAL(47, cycles);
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
  loop.bank.inject(3, can::device::DriveFault::kFault, loop.t, loop.to_master);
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
    const can::master::Cia402Drive& d = loop.master.drive(j);
    CHECK_TRUE(d.phase() == can::master::DrivePhase::kRunning);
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
  loop.bank.inject(4, can::device::DriveFault::kPreOperational, loop.t, loop.to_master);
  int cycles = 0;
  while (loop.master.drive(3).state() != DriveState::kLost && cycles < 50) {
    loop.cycle();
    ++cycles;
  }
  CHECK_EQUAL(1, cycles);  // the heartbeat announcing the change arrives within the cycle
  CHECK_TRUE(loop.master.drive(3).link_fault() == can::master::LinkFault::kPreOperational);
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
  CHECK_EQUAL(43, cycles);  // reset, 41 SDO transfers, NMT start (the drive kept its power state)
}

TEST(MasterWithEmulatedDrives, GivenDriveStoppedOrLocalThenLostWithItsCause) {
  loop.master.start(loop.t);
  loop.master.request(hal::DriveRequest::kEnable);
  for (int i = 0; i < 100 && !loop.master.all_in(DriveState::kOperationEnabled); ++i) loop.cycle();
  loop.bank.inject(2, can::device::DriveFault::kStopped, loop.t, loop.to_master);
  loop.bank.inject(5, can::device::DriveFault::kLocal, loop.t, loop.to_master);
  loop.cycle();
  CHECK_TRUE(loop.master.drive(1).link_fault() == can::master::LinkFault::kStopped);
  CHECK_TRUE(loop.master.drive(4).link_fault() == can::master::LinkFault::kNotRemote);
  CHECK_TRUE(loop.master.drive(4).state() == DriveState::kLost);
  hal::JointBusFeedback fb;
  loop.master.read(fb);
  CHECK_FALSE(fb.joints[4].fresh);
  loop.bank.inject(5, can::device::DriveFault::kNone, loop.t, loop.to_master);
  loop.cycle();
  CHECK_TRUE(loop.master.drive(4).link_fault() == can::master::LinkFault::kNone);  // bit 9 back: no re-bring-up
  CHECK_TRUE(loop.master.drive(4).state() == DriveState::kOperationEnabled);
}

TEST(MasterWithEmulatedDrives, GivenDriveFaultAndResetThenEmcyHistoryHoldsTheCodeAndTheReset) {
  loop.master.start(loop.t);
  loop.master.request(hal::DriveRequest::kEnable);
  for (int i = 0; i < 100 && !loop.master.all_in(DriveState::kOperationEnabled); ++i) loop.cycle();
  loop.bank.inject(1, can::device::DriveFault::kFault, loop.t, loop.to_master);
  int cycles = 0;
  while (loop.master.drive(0).state() != DriveState::kFault && cycles < 100) {
    loop.cycle();
    ++cycles;
  }
  CHECK_TRUE(loop.master.drive(0).state() == DriveState::kFault);
  CHECK(cycles <= 2);
  loop.master.request(hal::DriveRequest::kFaultReset, 0);
  for (int i = 0; i < 10; ++i) loop.cycle();
  const can::master::Cia402Drive& d = loop.master.drive(0);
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
  loop.bank.inject(3, can::device::DriveFault::kFault, loop.t, loop.to_master);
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
  loop.bank.inject(2, can::device::DriveFault::kSilent, loop.t, loop.to_master);
  int cycles = 0;
  while (loop.master.drive(1).state() != DriveState::kLost && cycles < 200) {
    loop.cycle();
    ++cycles;
  }
  CHECK_TRUE(loop.master.drive(1).link_fault() == can::master::LinkFault::kHeartbeatTimeout);
  // The last heartbeat came up to 100 ms before the silence; the timeout is 300 ms.
  CHECK(cycles >= 50);
  CHECK(cycles <= 76);
  const std::string diff = cantest::check_golden("lost_heartbeat.log", loop.trace.text());
  CHECK_TEXT(diff.empty(), diff.c_str());
}

TEST(MasterWithEmulatedDrives, GivenBusOffRestartThenFullBringUpAgainMatchesGoldenTrace) {
  enable_all(loop);
  loop.master.on_bus_event(can::master::BusEvent::kBusOff, loop.t);
  loop.master.on_bus_event(can::master::BusEvent::kRestarted, loop.t);
  int cycles = 0;
  while (!loop.master.all_in(DriveState::kOperationEnabled) && cycles < 100) {
    loop.cycle();
    ++cycles;
  }
  CHECK_TRUE(loop.master.all_in(DriveState::kOperationEnabled));
  CHECK_EQUAL(47, cycles);  // reset communication, 41 SDO transfers, NMT start, the enable ladder
  const std::string text = loop.trace.text();
  CHECK(text.find("000#8201") != std::string::npos);
  CHECK(text.find("601#2F001A0003000000") != std::string::npos);  // 0x1A00:0 = 3 again
  const std::string diff = cantest::check_golden("bus_off_recovery.log", text);
  CHECK_TEXT(diff.empty(), diff.c_str());
}

TEST(MasterWithEmulatedDrives, GivenSilentMasterThenDrivesFaultAndGoPreOperationalAndRecoveryReBringsAllUp) {
  enable_all(loop);
  // Running for 100 ms: the drives' consumers have seen a master heartbeat since 0x1016:1 was
  // written (they watch only from the first one, CiA 301).
  for (int i = 0; i < 25; ++i) loop.cycle();
  // The master stops cycling for 400 ms but keeps listening.
  for (int i = 0; i < 100; ++i) {
    loop.deliver();
    loop.t += 4000;
  }
  for (int j = 0; j < 6; ++j) {
    CHECK_EQUAL(co::emcy::kHeartbeat, loop.master.drive(j).last_emcy());
    CHECK_TRUE(loop.master.drive(j).link_fault() == can::master::LinkFault::kPreOperational);
    CHECK_TRUE(loop.bank.drive(j).state() == DriveState::kFault);
  }
  loop.master.request(hal::DriveRequest::kFaultReset);
  int cycles = 0;
  while (!loop.master.all_in(DriveState::kOperationEnabled) && cycles < 150) {
    loop.cycle();
    ++cycles;
  }
  CHECK_TRUE(loop.master.all_in(DriveState::kOperationEnabled));
  CHECK_EQUAL(48, cycles);  // reset, 41 SDO transfers, NMT start, fault reset, the ladder
}

namespace {
// Six drives of another make: 2^17 increments per motor turn, 160:1, velocity in 10^-4 degree/s.
const can::co::FactorGroup& kOtherDrive = cantest::kDeclaredUnits;

can::master::BusConfig units_config(can::master::UnitsPolicy p) {
  can::master::BusConfig c = can::master::default_bus_config();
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
  MemoryLoop other{units_config(can::master::UnitsPolicy::kRead), &kOtherDrive};
  moves_in_si(other);
  DOUBLES_EQUAL(2.0 * M_PI / (131072.0 * 160.0), other.master.drive(0).units().position_rad, 1e-20);
  CHECK_EQUAL(131072U, other.bank.drive(0).factor_group().encoder_increments);  // nothing written
}

TEST(MasterWithEmulatedDrives, GivenDrivesWithAnotherFactorGroupWhenUnitsConfiguredThenTheDrivesTakeTheMasters) {
  MemoryLoop other{units_config(can::master::UnitsPolicy::kConfigure), &kOtherDrive};
  moves_in_si(other);
  CHECK_EQUAL(65536U, other.bank.drive(0).factor_group().encoder_increments);
  CHECK_EQUAL(0xFA100300U, other.bank.drive(5).factor_group().si_unit_velocity);
}

TEST(MasterWithEmulatedDrives, GivenAMasterThatAssumesItsUnitsThenTheFeedbackIsWrong) {
  MemoryLoop other{units_config(can::master::UnitsPolicy::kConfigure), &kOtherDrive};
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
  MemoryLoop vendor{units_config(can::master::UnitsPolicy::kRead)};
  vendor.master.start(vendor.t);
  for (int i = 0; i < 100 && !vendor.master.any_failed(); ++i) vendor.cycle();
  for (int j = 0; j < 6; ++j) {
    const can::master::BringUpError& e = vendor.master.drive(j).bring_up_error();
    CHECK_TRUE(e.kind == can::master::BringUpError::Kind::kUnitsMismatch);
    char b[200];
    can::master::format(e, b, sizeof b);
    // 4096 increments per turn without a gear: 1.5 mrad per increment.
    const std::string want = "node " + std::to_string(j + 1) +
                             ": factor group mismatch in 0x608F:01: position coarser than 1e-4 rad per increment";
    STRCMP_EQUAL(want.c_str(), b);
  }
}
