// The firmware's ControlCycle over the CAN master and six emulated drives on an in-memory bus: each
// bus fault, injected while running, ends in a controlled stop with its cause within a stated number
// of 4 ms cycles. The figures printed here are the ones quoted in docs/can.md.
#include <cstdio>
#include <memory>

#include "can/master/master.hpp"
#include "device_rig.hpp"
#include "firmware/cycle/control_cycle.hpp"
#include "kinematics/model.hpp"
#include "sim/standins/drive_emulator.hpp"

#include <CppUTest/TestHarness.h>

using can::co::Frame;
using firmware::cycle::FaultCause;
using firmware::cycle::State;

namespace {

// The shared in-memory bus (master, six emulated drives, the queues, the time, drop_to_master)
// with the firmware's cycle on top.
struct Loop : cantest::MemoryBus<sim::standins::DriveBank> {
  firmware::cycle::Config cfg;
  ivpf::Model model;
  std::unique_ptr<firmware::cycle::ControlCycle> cc;

  Loop() {
    cfg.has_target = true;
    cfg.target.position = ivpf::Vec3(0.45, 0.0, 0.4);
    cfg.watchdog.require_sensor = false;
    CHECK_TRUE(ivpf::make_model(kinematics::j2n6s200(kinematics::HandModel::kFine), cfg.params, model).ok());
    cc = std::make_unique<firmware::cycle::ControlCycle>(cfg, model, master, master);
    power_on();
    master.start(t);
    cc->start(t);
  }
  void cycle() {
    master.cycle(t, to_bank);
    deliver();
    const can::master::BusStatus& s = master.bus_status();
    cc->cycle(t, firmware::cycle::BusHealth{s.bus_off, s.error_passive});
    // As the executive does: a drive the master could not bring up refuses the start at once.
    for (int j = 0; j < hal::kJoints && cc->state() == State::kStartup; ++j) {
      if (master.drive(j).phase() == can::master::DrivePhase::kFailed) cc->refuse_start(t, j);
    }
    t += 4000;
  }
  // The controller is gone (killed): the drives alone for `us`, nothing reaches a master.
  void controller_gone(std::uint64_t us) {
    for (const std::uint64_t end = t + us; t < end; t += 4000) {
      to_bank.q.clear();
      bank.process(t, to_master);
      to_master.q.clear();
    }
  }
  // A fresh controller process on the same drives: a new master and cycle, started.
  void new_controller(hal::StartupFaultReset policy) {
    can::master::BusConfig bc = can::master::default_bus_config();
    for (auto& d : bc.drives) d.startup_fault_reset = policy;
    master = can::master::BusMaster{bc};
    cc = std::make_unique<firmware::cycle::ControlCycle>(cfg, model, master, master);
    master.start(t);
    cc->start(t);
  }
  int run_until(State want, int max) {
    for (int i = 1; i <= max; ++i) {
      cycle();
      if (cc->state() == want) return i;
    }
    return -1;
  }
  void running() { CHECK_EQUAL_TEXT(true, run_until(State::kRunning, 200) > 0, "firmware never ran"); }
};

// Cycles from the injection to the controlled stop (kStopping), with its cause.
struct Outcome {
  int to_stopping;
  int to_stopped;
  FaultCause cause;
  int joint;
};
template <typename Inject>
Outcome fault_run(const char* name, Inject inject) {
  Loop loop;
  loop.running();
  for (int i = 0; i < 25; ++i) loop.cycle();  // moving
  inject(loop);
  Outcome o{loop.run_until(State::kStopping, 400), 0, loop.cc->cause(), loop.cc->last_fault().joint};
  o.to_stopped = loop.run_until(State::kStopped, 50);
  std::printf("\n  %-22s -> %-18s joint %d after %d cycles, stopped %d cycles later", name, firmware::cycle::to_string(o.cause),
              o.joint + 1, o.to_stopping, o.to_stopped);
  CHECK_EQUAL(2, o.to_stopped);  // docs/can.md: quick stop, then 2 more cycles to kStopped in every case
  return o;
}

}  // namespace

TEST_GROUP(FirmwareOverCan){};

TEST(FirmwareOverCan, GivenSixEmulatedDrivesThenTheFirmwareStartsThroughTheFullBringUp) {
  Loop loop;
  const int n = loop.run_until(State::kRunning, 200);
  std::printf("\n  start-up: running after %d cycles", n);
  // docs/can.md: 1 reset, 41 SDO transfers, NMT start, 3 controlwords, the TPDO that reports the state
  CHECK_EQUAL(47, n);
  CHECK_EQUAL(1U, loop.master.drive(0).counters().bring_ups);
}

// ---- a restart: the drives in Fault because the last controller went away ------------------------

TEST(FirmwareOverCan, GivenTheDrivesFaultedByTheLossOfTheLastControllerThenANewOneResetsThemAndRuns) {
  Loop loop;
  loop.running();
  for (int i = 0; i < 25; ++i) loop.cycle();  // moving
  loop.controller_gone(500000);               // kill -9: the drives' 150 ms heartbeat consumer faults them
  for (int j = 0; j < 6; ++j) CHECK_TRUE(loop.bank.drive(j).state() == hal::DriveState::kFault);
  loop.new_controller(hal::StartupFaultReset::kCommunication);
  const int n = loop.run_until(State::kRunning, 200);
  std::printf("\n  restart after a lost heartbeat: running after %d cycles", n);
  // The fresh start-up's 47 cycles, plus the cycle of the 0x603F upload (answered within it) and the
  // one of the reset edge: docs/can.md, "Start-up faults".
  CHECK_EQUAL(49, n);
  for (int j = 0; j < 6; ++j) {
    const auto& f = loop.master.drive(j).startup_fault();
    CHECK_TRUE(f.found);
    CHECK_TRUE(f.reset);
    CHECK_EQUAL(0x8130, f.code);
  }
}

TEST(FirmwareOverCan, GivenADriveInFaultForAnotherCauseThenTheStartIsRefusedNamingItUnlessAll) {
  Loop loop;
  loop.running();
  loop.bank.inject(3, can::device::DriveFault::kFault, loop.t, loop.to_master);  // over-temperature
  CHECK_TRUE(loop.run_until(State::kStopped, 50) > 0);
  loop.controller_gone(500000);
  loop.new_controller(hal::StartupFaultReset::kCommunication);
  const int n = loop.run_until(State::kStartFailed, 200);
  CHECK_TRUE(n > 0);
  CHECK_TRUE(loop.cc->cause() == FaultCause::kBringUpFailed);
  CHECK_EQUAL(2, loop.cc->last_fault().joint);
  const can::master::BringUpError& e = loop.master.drive(2).bring_up_error();
  CHECK_TRUE(e.kind == can::master::BringUpError::Kind::kFaultNotReset);
  char why[200];
  can::master::format(e, why, sizeof why);
  std::printf("\n  restart with drive 3 over-temperature: refused after %d cycles: %s", n, why);
  STRCMP_EQUAL("node 3: in Fault at start-up, not reset: 0x4210 (excess temperature device), startup_fault_reset: communication", why);
  // The same drives under `startup_fault_reset: all`: reset and running.
  loop.controller_gone(500000);
  loop.new_controller(hal::StartupFaultReset::kAll);
  CHECK_TRUE(loop.run_until(State::kRunning, 200) > 0);
  CHECK_EQUAL(0x4210, loop.master.drive(2).startup_fault().code);
  CHECK_TRUE(loop.master.drive(2).startup_fault().reset);
}

TEST(FirmwareOverCan, GivenPolicyNoneThenEvenAHeartbeatLossFaultRefusesTheStart) {
  Loop loop;
  loop.running();
  for (int i = 0; i < 25; ++i) loop.cycle();  // the drives' consumers watch from the first heartbeat on
  loop.controller_gone(500000);
  loop.new_controller(hal::StartupFaultReset::kNone);
  CHECK_TRUE(loop.run_until(State::kStartFailed, 200) > 0);
  CHECK_TRUE(loop.master.drive(0).bring_up_error().kind == can::master::BringUpError::Kind::kFaultNotReset);
  CHECK_EQUAL(0x8130U, loop.master.drive(0).bring_up_error().got);
}

TEST(FirmwareOverCan, GivenDriveFaultThenStopWithEmcy) {
  const Outcome o = fault_run("drive fault (EMCY)", [](Loop& l) { l.bank.inject(3, can::device::DriveFault::kFault, l.t, l.to_master); });
  CHECK_TRUE(o.cause == FaultCause::kDriveFault);  // the TPDO with Fault and the EMCY arrive in one cycle
  CHECK_EQUAL(2, o.joint);
  CHECK_EQUAL(1, o.to_stopping);
}

TEST(FirmwareOverCan, GivenDriveDropsToPreOperationalThenStopWithLostDrive) {
  const Outcome o = fault_run("NMT pre-operational", [](Loop& l) { l.bank.inject(2, can::device::DriveFault::kPreOperational, l.t, l.to_master); });
  CHECK_TRUE(o.cause == FaultCause::kDrivePreOperational);
  CHECK_EQUAL(1, o.joint);
  CHECK_EQUAL(1, o.to_stopping);
}

TEST(FirmwareOverCan, GivenDriveDropsToStoppedThenStopWithLostDrive) {
  const Outcome o = fault_run("NMT stopped", [](Loop& l) { l.bank.inject(6, can::device::DriveFault::kStopped, l.t, l.to_master); });
  CHECK_TRUE(o.cause == FaultCause::kDriveNmtStopped);
  CHECK_EQUAL(5, o.joint);
  CHECK_EQUAL(1, o.to_stopping);
}

TEST(FirmwareOverCan, GivenDriveInLocalModeThenStopWithLostDrive) {
  const Outcome o = fault_run("statusword bit 9 clear", [](Loop& l) { l.bank.inject(1, can::device::DriveFault::kLocal, l.t, l.to_master); });
  CHECK_TRUE(o.cause == FaultCause::kDriveNotRemote);
  CHECK_EQUAL(0, o.joint);
  CHECK_EQUAL(1, o.to_stopping);
}

TEST(FirmwareOverCan, GivenSilentDriveThenStopWithMissingFeedback) {
  const Outcome o = fault_run("silent drive", [](Loop& l) { l.bank.inject(4, can::device::DriveFault::kSilent, l.t, l.to_master); });
  CHECK_TRUE(o.cause == FaultCause::kFeedbackMissing);
  CHECK_EQUAL(3, o.joint);
  CHECK_EQUAL(3, o.to_stopping);  // feedback_missing_cycles
}

TEST(FirmwareOverCan, GivenCorruptPdoThenStopWithMissingFeedback) {
  const Outcome o = fault_run("corrupt TPDO1", [](Loop& l) { l.bank.inject(5, can::device::DriveFault::kCorruptPdo, l.t, l.to_master); });
  CHECK_TRUE(o.cause == FaultCause::kFeedbackMissing);
  CHECK_EQUAL(4, o.joint);
  CHECK_EQUAL(3, o.to_stopping);
}

TEST(FirmwareOverCan, GivenBusOffThenStopWithBusOff) {
  const Outcome o = fault_run("bus-off", [](Loop& l) { l.master.on_bus_event(can::master::BusEvent::kBusOff, l.t); });
  CHECK_TRUE(o.cause == FaultCause::kBusOff);
  CHECK_EQUAL(1, o.to_stopping);
}

TEST(FirmwareOverCan, GivenErrorPassiveThenStopAndErrorActiveClearsTheBusState) {
  Loop loop;
  loop.running();
  loop.master.on_bus_event(can::master::BusEvent::kErrorPassive, loop.t);
  CHECK_EQUAL(1, loop.run_until(State::kStopping, 10));
  CHECK_TRUE(loop.cc->cause() == FaultCause::kErrorPassive);
  loop.master.on_bus_event(can::master::BusEvent::kErrorActive, loop.t);
  CHECK_TRUE(loop.run_until(State::kStopped, 50) > 0);
  CHECK_TRUE(loop.cc->request_recovery(loop.t));
  const int n = loop.run_until(State::kRunning, 200);
  std::printf("\n  error passive -> active: running again %d cycles after the recovery", n);
  CHECK_EQUAL(1, n);
}

TEST(FirmwareOverCan, GivenSecondMasterSyncThenStopWithLostDrives) {
  const Outcome o = fault_run("second master (SYNC)", [](Loop& l) { l.to_master.q.push_back(can::co::encode_sync()); });
  CHECK_TRUE(o.cause == FaultCause::kSecondMaster);
  CHECK_EQUAL(1, o.to_stopping);
}

TEST(FirmwareOverCan, GivenPreOperationalDriveWhenRecoveredThenFullReBringUpAndRunningAgain) {
  Loop loop;
  loop.running();
  loop.bank.inject(2, can::device::DriveFault::kPreOperational, loop.t, loop.to_master);
  CHECK_TRUE(loop.run_until(State::kStopped, 50) > 0);
  CHECK_TRUE(loop.cc->request_recovery(loop.t));
  const int n = loop.run_until(State::kRunning, 200);
  std::printf("\n  pre-operational drive recovered: running again after %d cycles (re-bring-up)", n);
  CHECK_EQUAL(43, n);  // docs/can.md
  CHECK_EQUAL(2U, loop.master.drive(1).counters().bring_ups);
}

TEST(FirmwareOverCan, GivenBusOffRestartThenEveryDriveIsBroughtUpAgainAndRecoveryRuns) {
  Loop loop;
  loop.running();
  loop.master.on_bus_event(can::master::BusEvent::kBusOff, loop.t);
  CHECK_TRUE(loop.run_until(State::kStopped, 50) > 0);
  loop.master.on_bus_event(can::master::BusEvent::kRestarted, loop.t);
  for (int j = 0; j < 6; ++j) CHECK_EQUAL(2U, loop.master.drive(j).counters().bring_ups);
  CHECK_TRUE(loop.cc->request_recovery(loop.t));
  const int n = loop.run_until(State::kRunning, 200);
  std::printf("\n  bus-off restart: running again after %d cycles (six drives brought up again)", n);
  CHECK_EQUAL(47, n);  // docs/can.md
}
