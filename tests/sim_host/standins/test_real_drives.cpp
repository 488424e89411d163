// The emulator as each real drive of ../shared/eds (maxon EPOS4, ZeroErr eDriver, Pilz PRBT's DCF,
// ros2_canopen's CiA 402 slave), six of it on an in-memory bus under the master planned from the
// same file: every drive reaches Operation enabled in the mode its file gives, then 2 s of motion
// at 0.1 rad/s read back in SI units against the emulated plants. Skipped loudly without the folder.
#include <cmath>
#include <cstdio>
#include <string>

#include "can/config/drive_plan.hpp"
#include "device_rig.hpp"
#include "sim/standins/drive_emulator.hpp"

#include <CppUTest/TestHarness.h>

namespace co = can::co;
using can::co::Frame;
using can::master::OperatingMode;
using hal::DriveState;

namespace {

const std::string kDir = IVPF_REAL_EDS_DIR;

bool present() { return cantest::real_eds_present(kDir); }

// The drive's units, as the bus file declares them where its EDS has no factor group (the
// emulator's fixed units for it too): tests/can/device_rig.hpp.
const co::FactorGroup& kDeclared = cantest::kDeclaredUnits;

// The shared in-memory bus, counting the drives' EMCYs.
struct Bus : cantest::MemoryBus<sim::standins::DriveBank> {
  int emcys = 0;
  explicit Bus(const can::master::BusConfig& c) : MemoryBus{c} {
    seen = [this](const Frame& f) { emcys += (f.id > 0x80 && f.id < 0x100) ? 1 : 0; };
  }
  Bus(const Bus&) = delete;  // `seen` counts into this one
  Bus& operator=(const Bus&) = delete;
};

struct Result {
  int cycles_to_enabled = 0;
  OperatingMode mode{};
};

// Six drives of `file`, planned and emulated; enabled, then 500 cycles (2 s) at 0.1 rad/s.
Result run_drives(const std::string& file, OperatingMode want, bool forced = false) {
  Result out;
  can::config::EdsDictionary eds;
  const hal::Result<> loaded = can::config::load_eds(kDir + "/" + file, eds);
  CHECK_TEXT(loaded.ok(), loaded.message().c_str());
  can::master::BusConfig cfg = can::master::default_bus_config();
  for (int j = 0; j < 6; ++j) {
    can::master::DriveConfig d = cfg.drives[static_cast<std::size_t>(j)];
    d.factor = kDeclared;
    can::config::PlanRequest req;
    req.bitrate = 1000000;
    if (forced) req.modes = {want};  // the bus file's `mode`
    const can::config::DrivePlan p = can::config::plan_drive(eds, d, req);
    std::string problems;
    for (const hal::Error& e : p.problems) problems += e.message() + "\n";
    CHECK_TEXT(p.accepted(), (file + ": " + problems).c_str());
    CHECK_TEXT(p.cfg.mode == want, (file + ": " + can::master::to_string(p.cfg.mode)).c_str());
    cfg.drives[static_cast<std::size_t>(j)] = p.cfg;
  }
  out.mode = cfg.drives[0].mode;
  Bus bus{cfg};
  for (int j = 0; j < 6; ++j) {
    sim::standins::DriveEmulator& e = bus.bank.drive(j);
    const hal::Result<> r = e.load_dictionary(eds);
    CHECK_TEXT(r.ok(), r.message().c_str());
    e.set_factor_defaults(kDeclared);
  }
  bus.power_on();
  bus.master.start(bus.t);
  bus.master.request(hal::DriveRequest::kEnable);
  while (!bus.master.all_in(DriveState::kOperationEnabled) && out.cycles_to_enabled < 200) {
    bus.cycle();
    ++out.cycles_to_enabled;
  }
  for (int j = 0; j < 6; ++j) {
    char b[200] = "";
    can::master::format(bus.master.drive(j).bring_up_error(), b, sizeof b);
    CHECK_TEXT(bus.master.drive(j).state() == DriveState::kOperationEnabled, (file + ": " + b).c_str());
    CHECK_EQUAL(static_cast<int>(want), bus.bank.drive(j).mode());  // the emulator runs that mode
  }
  hal::JointBusFeedback fb0, fb;
  bus.master.read(fb0);
  double q0[6];
  for (int j = 0; j < 6; ++j) q0[j] = bus.bank.drive(j).plant().position();
  hal::JointCommand cmd;
  cmd.velocity_rad_s = {0.1, 0.1, 0.1, -0.1, -0.1, -0.1};
  for (int i = 0; i < 500; ++i) {
    bus.master.write(cmd);
    bus.cycle();
  }
  bus.master.read(fb);
  for (int j = 0; j < 6; ++j) {
    const hal::JointFeedback& a = fb.joints[static_cast<std::size_t>(j)];
    const double sign = j < 3 ? 1.0 : -1.0;
    CHECK_TEXT(a.fresh, file.c_str());
    // The feedback in SI units: 0.1 rad/s read as 0.1 rad/s, the position as the plant's.
    DOUBLES_EQUAL(sign * 0.1, a.velocity_rad_s, 2e-4);
    const double q = bus.bank.drive(j).plant().position();
    DOUBLES_EQUAL(q, a.position_rad, 1e-4);
    // Velocity modes: 2 s at 0.1 rad/s after a 0.05 s ramp at 2 rad/s^2, 0.2 rad less 2.5 mrad.
    // Position modes: the set-point moved 0.2 rad and the drive caught up with it after the ramp.
    const double moved = can::master::position_mode(want) ? 0.2 : 0.1975;
    DOUBLES_EQUAL(sign * moved, q - q0[j], 5e-4);
  }
  CHECK_EQUAL(0, bus.emcys);
  return out;
}

}  // namespace

TEST_GROUP(EmulatedRealDrives){};

TEST(EmulatedRealDrives, GivenSixMaxonEpos4ThenOperationEnabledInCsvAndTwoSecondsOfMotionInSi) {
  if (!present()) return;
  run_drives("maxon_epos4_module_50-5.eds", OperatingMode::kCyclicSyncVelocity);
}

TEST(EmulatedRealDrives, GivenSixZeroErrEDriversThenOperationEnabledInCsvAndTwoSecondsOfMotionInSi) {
  if (!present()) return;
  run_drives("zeroerr_driver_v1.5.eds", OperatingMode::kCyclicSyncVelocity);
}

TEST(EmulatedRealDrives, GivenSixRos2CanopenSlavesThenOperationEnabledInCspAndTwoSecondsOfMotionInSi) {
  if (!present()) return;
  run_drives("ros2_canopen_cia402_slave.eds", OperatingMode::kCyclicSyncPosition);
}

TEST(EmulatedRealDrives, GivenSixPilzPrbtsThenOperationEnabledInInterpolatedPositionAndTwoSecondsOfMotionInSi) {
  if (!present()) return;
  run_drives("pilz_prbt_0_1.dcf", OperatingMode::kInterpolatedPosition);
}

TEST(EmulatedRealDrives, GivenSixMaxonEpos4InProfileVelocityThenOperationEnabledAndTwoSecondsOfMotionInSi) {
  if (!present()) return;
  run_drives("maxon_epos4_module_50-5.eds", OperatingMode::kProfileVelocity, true);  // `mode: pv`
}
