// firmware::cycle::ControlCycle on hal's in-memory bus and feed: start-up, every watchdog and fault
// reaction (cycles to the zero command and to the quick stop, what is logged), recovery only on
// request, the separation monitor's scale, and no heap over thousands of cycles.
#include <cmath>
#include <cstdio>
#include <functional>
#include <algorithm>
#include <array>
#include <limits>
#include <string>

#include "alloc_counter.hpp"
#include "result_text.hpp"
#include "rig.hpp"

#include <CppUTest/TestHarness.h>

using firmware::cycle::FaultCause;
using firmware::cycle::State;
using fwtest::Rig;

namespace {

struct Outcome {
  int detect = -1;      // cycles after the injection until the state left kRunning (0: same cycle)
  int zero = -1;        // ... until the command written was zero
  int quick_stop = -1;  // ... until a quick stop was requested
  firmware::cycle::FaultEvent event;
};

// Runs 25 good cycles, injects, then up to 100 cycles; `each` runs before every cycle after the
// injection (to keep a condition up).
Outcome run_fault(Rig& rig, const std::function<void(Rig&)>& inject, const std::function<void(Rig&, int)>& each,
                  const char* label, const firmware::cycle::BusHealth& health_after = {}) {
  rig.make();
  for (int i = 0; i < 25; ++i) rig.step();
  CHECK_EQUAL(static_cast<int>(State::kRunning), static_cast<int>(rig.cc->state()));
  CHECK_FALSE(rig.command_zero());
  rig.bus.request_count = 0;
  inject(rig);
  Outcome o;
  for (int k = 0; k < 100; ++k) {
    if (each) each(rig, k);
    rig.step(health_after);
    if (o.detect < 0 && rig.cc->state() != State::kRunning) o.detect = k;
    if (o.zero < 0 && o.detect >= 0 && rig.command_zero()) o.zero = k;
    if (o.quick_stop < 0 && rig.quick_stop_requested()) o.quick_stop = k;
  }
  o.event = rig.cc->last_fault();
  std::printf("\n  fault test %-22s: stop detected after %d cycles, zero command after %d, quick stop after %d; "
              "logged \"%s\" joint %d detail 0x%X",
              label, o.detect, o.zero, o.quick_stop, firmware::cycle::to_string(o.event.cause), o.event.joint, o.event.detail);
  // The reaction: zero velocity in the detecting cycle, quick stop quick_stop_delay_cycles later,
  // and the latch holds (no automatic recovery).
  CHECK(o.detect >= 0);
  CHECK_EQUAL(o.detect, o.zero);
  CHECK_EQUAL(o.detect + rig.cfg.watchdog.quick_stop_delay_cycles, o.quick_stop);
  CHECK_EQUAL(static_cast<int>(State::kStopped), static_cast<int>(rig.cc->state()));
  CHECK(rig.command_zero());
  return o;
}

}  // namespace

TEST_GROUP(ControlCycleStartup){};

TEST(ControlCycleStartup, GivenEnabledDrivesAndSensor_WhenCycling_ThenRunsAndRequestsEnable) {
  Rig rig;
  rig.make();
  CHECK_EQUAL(1, rig.bus.request_count);
  CHECK(rig.bus.requests[0].what == hal::DriveRequest::kEnable);
  CHECK_EQUAL(-1, rig.bus.requests[0].joint);
  rig.step();
  CHECK_EQUAL(static_cast<int>(State::kRunning), static_cast<int>(rig.cc->state()));
  rig.step();
  CHECK_FALSE(rig.command_zero());  // the IVPF moves the arm towards the target
}

TEST(ControlCycleStartup, GivenDrivesNotYetEnabled_WhenTheyEnable_ThenStartsOnlyThen) {
  Rig rig;
  for (auto& f : rig.bus.feedback.joints) f.state = hal::DriveState::kSwitchedOn;
  rig.make();
  for (int i = 0; i < 10; ++i) {
    rig.step();
    CHECK_EQUAL(static_cast<int>(State::kStartup), static_cast<int>(rig.cc->state()));
    CHECK(rig.command_zero());
  }
  for (auto& f : rig.bus.feedback.joints) f.state = hal::DriveState::kOperationEnabled;
  rig.step();
  CHECK_EQUAL(static_cast<int>(State::kRunning), static_cast<int>(rig.cc->state()));
}

TEST(ControlCycleStartup, GivenAJointOutsideItsLimits_ThenRefusesToStart) {
  Rig rig;
  rig.bus.feedback.joints[2].position_rad = 2.0 * fwtest::kDeg;  // joint 3: 19..341 deg
  rig.make();
  rig.step();
  CHECK_EQUAL(static_cast<int>(State::kStartFailed), static_cast<int>(rig.cc->state()));
  CHECK_EQUAL(static_cast<int>(FaultCause::kStartupLimits), static_cast<int>(rig.cc->cause()));
  CHECK_EQUAL(2, rig.cc->last_fault().joint);
  CHECK(rig.command_zero());
}

// The bus file's per-drive limits (ivpf-fw --bus) reach the controller through
// firmware::cycle::apply_joint_limits, as main.cpp applies them before the model is made.
TEST(ControlCycleStartup, GivenBusFileLimits_ThenTheCycleUsesThemForStartAndCommands) {
  std::array<hal::DriveLimits, kinematics::kDof> o{};
  o[2].has_position = true;  // joint 3 at 57 deg: outside a 60..300 deg range
  o[2].lower = 60.0 * fwtest::kDeg;
  o[2].upper = 300.0 * fwtest::kDeg;
  {
    Rig rig;
    kinematics::Model robot = kinematics::j2n6s200(kinematics::HandModel::kFine);
    std::string err;
    CHECK_TEXT(passed(firmware::cycle::apply_joint_limits(o, robot), err), err.c_str());
    CHECK_TRUE(ivpf::make_model(robot, rig.cfg.params, rig.model).ok());
    rig.make();
    rig.step();
    CHECK_EQUAL(static_cast<int>(State::kStartFailed), static_cast<int>(rig.cc->state()));
    CHECK_EQUAL(static_cast<int>(FaultCause::kStartupLimits), static_cast<int>(rig.cc->cause()));
    CHECK_EQUAL(2, rig.cc->last_fault().joint);
  }
  // Joint 1 slowed to 0.05 rad/s: its command never exceeds it, while without it it does.
  double fastest[2] = {0.0, 0.0};
  for (int with = 0; with < 2; ++with) {
    Rig rig;
    kinematics::Model robot = kinematics::j2n6s200(kinematics::HandModel::kFine);
    std::array<hal::DriveLimits, kinematics::kDof> speed{};
    speed[0].has_max_speed = with == 1;
    speed[0].max_speed = 0.05;
    std::string err;
    CHECK_TRUE(passed(firmware::cycle::apply_joint_limits(speed, robot), err));
    CHECK_TRUE(ivpf::make_model(robot, rig.cfg.params, rig.model).ok());
    rig.make();
    for (int i = 0; i < 200; ++i) {
      rig.step();
      fastest[with] = std::max(fastest[with], std::abs(rig.bus.command.velocity_rad_s[0]));
    }
    CHECK_EQUAL(static_cast<int>(State::kRunning), static_cast<int>(rig.cc->state()));
  }
  CHECK(fastest[0] > 0.05);
  CHECK(fastest[1] <= 0.05 + 1e-12);
  CHECK(fastest[1] > 0.0);
}

TEST(ControlCycleStartup, GivenNoSensor_ThenTimesOutAndRefuses) {
  Rig rig;
  rig.sensor_on = false;
  rig.cfg.watchdog.startup_timeout_s = 0.1;
  rig.make();
  for (int i = 0; i < 30; ++i) rig.step();
  CHECK_EQUAL(static_cast<int>(State::kStartFailed), static_cast<int>(rig.cc->state()));
  CHECK_EQUAL(static_cast<int>(FaultCause::kStartupTimeout), static_cast<int>(rig.cc->cause()));
  CHECK_EQUAL(0x100U, rig.cc->last_fault().detail);
}

TEST(ControlCycleStartup, GivenADriveInFault_ThenRefusesToStart) {
  Rig rig;
  rig.bus.feedback.joints[4].state = hal::DriveState::kFault;
  rig.make();
  for (int i = 0; i < 15; ++i) rig.step();
  CHECK_EQUAL(static_cast<int>(State::kStartFailed), static_cast<int>(rig.cc->state()));
  CHECK_EQUAL(static_cast<int>(FaultCause::kDriveFault), static_cast<int>(rig.cc->cause()));
  CHECK_EQUAL(4, rig.cc->last_fault().joint);
}

TEST_GROUP(ControlCycleFaults){};

TEST(ControlCycleFaults, FeedbackMissingForNCycles) {
  Rig rig;
  // Joint 2's feedback stamp stops advancing (its TPDO no longer arrives).
  const Outcome o = run_fault(rig, [](Rig& r) { r.silent_joint = 1; }, nullptr, "feedback-missing");
  CHECK_EQUAL(static_cast<int>(FaultCause::kFeedbackMissing), static_cast<int>(o.event.cause));
  CHECK_EQUAL(1, o.event.joint);
  CHECK_EQUAL(rig.cfg.watchdog.feedback_missing_cycles - 1, o.detect);
}

TEST(ControlCycleFaults, FeedbackNotFresh) {
  Rig rig;
  const Outcome o = run_fault(rig, [](Rig& r) { r.bus.feedback.joints[5].fresh = false; }, nullptr, "feedback-stale");
  CHECK_EQUAL(static_cast<int>(FaultCause::kFeedbackMissing), static_cast<int>(o.event.cause));
  CHECK_EQUAL(5, o.event.joint);
}

TEST(ControlCycleFaults, HeartbeatLost) {
  Rig rig;
  const Outcome o =
      run_fault(rig, [](Rig& r) { r.bus.feedback.joints[3].state = hal::DriveState::kLost; }, nullptr, "heartbeat-lost");
  CHECK_EQUAL(static_cast<int>(FaultCause::kHeartbeatLost), static_cast<int>(o.event.cause));
  CHECK_EQUAL(3, o.event.joint);
  CHECK_EQUAL(0, o.detect);
}

TEST(ControlCycleFaults, Emcy) {
  Rig rig;
  const Outcome o = run_fault(rig, [](Rig& r) { r.bus.feedback.joints[0].last_emcy = 0x4210; }, nullptr, "emcy");
  CHECK_EQUAL(static_cast<int>(FaultCause::kEmcy), static_cast<int>(o.event.cause));
  CHECK_EQUAL(0x4210U, o.event.detail);
  CHECK_EQUAL(0, o.detect);
}

TEST(ControlCycleFaults, DriveInFault) {
  Rig rig;
  const Outcome o = run_fault(
      rig,
      [](Rig& r) {
        r.bus.feedback.joints[2].state = hal::DriveState::kFault;
        r.bus.feedback.joints[2].statusword = 0x0008;
      },
      nullptr, "drive-fault");
  CHECK_EQUAL(static_cast<int>(FaultCause::kDriveFault), static_cast<int>(o.event.cause));
  CHECK_EQUAL(2, o.event.joint);
  CHECK_EQUAL(0x0008U, o.event.detail);
}

TEST(ControlCycleFaults, DriveLeftOperationEnabled) {
  Rig rig;
  const Outcome o = run_fault(
      rig, [](Rig& r) { r.bus.feedback.joints[2].state = hal::DriveState::kSwitchOnDisabled; }, nullptr,
      "drive-disabled");
  CHECK_EQUAL(static_cast<int>(FaultCause::kDriveNotEnabled), static_cast<int>(o.event.cause));
}

TEST(ControlCycleFaults, BusOff) {
  Rig rig;
  firmware::cycle::BusHealth h;
  h.bus_off = true;
  const Outcome o = run_fault(rig, [](Rig&) {}, nullptr, "bus-off", h);
  CHECK_EQUAL(static_cast<int>(FaultCause::kBusOff), static_cast<int>(o.event.cause));
  CHECK_EQUAL(0, o.detect);
}

TEST(ControlCycleFaults, ErrorPassive) {
  Rig rig;
  firmware::cycle::BusHealth h;
  h.error_passive = true;
  const Outcome o = run_fault(rig, [](Rig&) {}, nullptr, "error-passive", h);
  CHECK_EQUAL(static_cast<int>(FaultCause::kErrorPassive), static_cast<int>(o.event.cause));
}

TEST(ControlCycleFaults, NanPosition) {
  Rig rig;
  const Outcome o = run_fault(
      rig, [](Rig& r) { r.bus.feedback.joints[4].position_rad = std::numeric_limits<double>::quiet_NaN(); }, nullptr,
      "nan-position");
  CHECK_EQUAL(static_cast<int>(FaultCause::kInvalidFeedback), static_cast<int>(o.event.cause));
  CHECK_EQUAL(4, o.event.joint);
}

TEST(ControlCycleFaults, PositionOutOfRange) {
  Rig rig;
  const Outcome o =
      run_fault(rig, [](Rig& r) { r.bus.feedback.joints[1].position_rad = 10.0 * fwtest::kDeg; }, nullptr,
                "position-out-of-range");  // joint 2: 47..313 deg
  CHECK_EQUAL(static_cast<int>(FaultCause::kInvalidFeedback), static_cast<int>(o.event.cause));
  CHECK_EQUAL(1, o.event.joint);
}

TEST(ControlCycleFaults, VelocityOutOfRange) {
  Rig rig;
  const Outcome o =
      run_fault(rig, [](Rig& r) { r.bus.feedback.joints[0].velocity_rad_s = 3.0; }, nullptr, "velocity-out-of-range");
  CHECK_EQUAL(static_cast<int>(FaultCause::kInvalidFeedback), static_cast<int>(o.event.cause));
}

TEST(ControlCycleFaults, NanObstacle) {
  Rig rig;
  const Outcome o = run_fault(
      rig, [](Rig& r) { r.feed.list.items[0].position_m[1] = std::numeric_limits<double>::quiet_NaN(); }, nullptr,
      "nan-obstacle");
  CHECK_EQUAL(static_cast<int>(FaultCause::kInvalidObstacle), static_cast<int>(o.event.cause));
}

TEST(ControlCycleFaults, ObstacleOutOfRange) {
  Rig rig;
  const Outcome o = run_fault(rig, [](Rig& r) { r.feed.list.items[0].size_m[0] = -0.01; }, nullptr,
                              "obstacle-out-of-range");
  CHECK_EQUAL(static_cast<int>(FaultCause::kInvalidObstacle), static_cast<int>(o.event.cause));
}

TEST(ControlCycleFaults, SensorSilent) {
  Rig rig;
  const Outcome o = run_fault(rig, [](Rig& r) { r.sensor_on = false; }, nullptr, "sensor-silent");
  CHECK_EQUAL(static_cast<int>(FaultCause::kSensorSilent), static_cast<int>(o.event.cause));
  // 0.25 s of silence at 4 ms per cycle, counted from the last list (at most 8 cycles earlier).
  CHECK(o.detect >= 62 - 8 && o.detect <= 63);
}

TEST(ControlCycleFaults, CycleOverrunConsecutive) {
  Rig rig;
  // Every cycle after the injection starts 2 periods after the previous one.
  const Outcome o = run_fault(rig, [](Rig&) {}, [](Rig& r, int) { r.now += r.period; }, "overrun-consecutive");
  CHECK_EQUAL(static_cast<int>(FaultCause::kCycleOverrun), static_cast<int>(o.event.cause));
  CHECK_EQUAL(rig.cfg.watchdog.overrun_fault_cycles - 1, o.detect);
  CHECK_EQUAL(8000U, o.event.detail);
}

TEST(ControlCycleFaults, CycleOverrunOneLongGap) {
  Rig rig;
  const Outcome o = run_fault(rig, [](Rig& r) { r.now += 5 * r.period; }, nullptr, "overrun-long-gap");
  CHECK_EQUAL(static_cast<int>(FaultCause::kCycleOverrun), static_cast<int>(o.event.cause));
  CHECK_EQUAL(0, o.detect);
  CHECK_EQUAL(24000U, o.event.detail);
}

TEST(ControlCycleFaults, SingleLateCycleIsCountedNotFatal) {
  Rig rig;
  rig.make();
  for (int i = 0; i < 10; ++i) rig.step();
  rig.now += rig.period;  // one cycle two periods late
  for (int i = 0; i < 10; ++i) rig.step();
  CHECK_EQUAL(static_cast<int>(State::kRunning), static_cast<int>(rig.cc->state()));
  CHECK_EQUAL(1U, rig.cc->counters().overruns);
}

TEST(ControlCycleFaults, RecoveryOnlyOnRequest) {
  Rig rig;
  run_fault(rig, [](Rig& r) { r.bus.feedback.joints[0].last_emcy = 0x4210; }, nullptr, "emcy-then-recovery");
  // The cause goes away (fault reset by hand): the firmware stays stopped.
  rig.bus.feedback.joints[0].last_emcy = 0;
  for (int i = 0; i < 50; ++i) rig.step();
  CHECK_EQUAL(static_cast<int>(State::kStopped), static_cast<int>(rig.cc->state()));
  CHECK(rig.command_zero());
  rig.bus.request_count = 0;
  CHECK(rig.cc->request_recovery(rig.now));
  CHECK(rig.bus.requests[0].what == hal::DriveRequest::kFaultReset);
  CHECK(rig.bus.requests[1].what == hal::DriveRequest::kEnable);
  rig.step();
  rig.step();
  CHECK_EQUAL(static_cast<int>(State::kRunning), static_cast<int>(rig.cc->state()));
  CHECK_FALSE(rig.command_zero());
  CHECK_EQUAL(1U, rig.cc->counters().recoveries);
  // Events: the fault, then the recovery.
  firmware::cycle::FaultEvent e;
  CHECK(rig.cc->pop_event(e));
  CHECK_EQUAL(static_cast<int>(FaultCause::kEmcy), static_cast<int>(e.cause));
  CHECK(rig.cc->pop_event(e));
  CHECK(e.recovery);
  CHECK_FALSE(rig.cc->request_recovery(rig.now));  // only from a stop
}

TEST(ControlCycleFaults, OperatorStop) {
  Rig rig;
  const Outcome o = run_fault(rig, [](Rig& r) { r.cc->operator_stop(r.now); }, nullptr, "operator-stop");
  CHECK_EQUAL(static_cast<int>(FaultCause::kOperatorStop), static_cast<int>(o.event.cause));
}

TEST_GROUP(ControlCycleObstacles){};

TEST(ControlCycleObstacles, StaleTracksAreCountedAndHeld) {
  Rig rig;
  rig.cfg.watchdog.sensor_timeout_s = 1.0;
  rig.feed.list.items[0].velocity_m_s = {0.0, 0.1, 0.0};
  rig.make();
  for (int i = 0; i < 20; ++i) rig.step();
  CHECK_EQUAL(0U, rig.cc->counters().stale_obstacle_cycles);
  rig.sensor_on = false;
  for (int i = 0; i < 60; ++i) rig.step();  // 0.24 s without updates: stale after 0.1 s
  CHECK_EQUAL(static_cast<int>(State::kRunning), static_cast<int>(rig.cc->state()));
  CHECK(rig.cc->counters().stale_obstacle_cycles >= 30);
  CHECK_EQUAL(1, static_cast<int>(rig.cc->record().stale));
}

TEST_GROUP(ControlCycleEnvelope){};

TEST(ControlCycleEnvelope, ScalesDownWhenApproachingAndNeverUp) {
  Rig rig;
  // An obstacle beyond the target on the hand's way, and a separation requirement larger than
  // any distance (Z_d = 1 m): every approach is stopped, every retreat passes.
  rig.cfg.envelope.z_d = 1.0;
  rig.make();
  rig.step();
  const ivpf::Vec3 ee = rig.cc->step_output().ee_position;
  const ivpf::Vec3 dir = (rig.cfg.target.position - ee).normalized();
  hal::Obstacle& o = rig.feed.list.items[0];
  const ivpf::Vec3 c = rig.cfg.target.position + dir * 0.2;
  o.position_m = {c.x(), c.y(), c.z()};
  o.size_m = {0.05, 0, 0};
  rig.seq = 0;
  double min_scale = 1.0;
  int limited = 0;
  for (int i = 0; i < 20; ++i) {
    const firmware::cycle::CycleRecord& r = rig.step();
    CHECK(r.envelope_scale <= 1.0 && r.envelope_scale >= 0.0);
    for (int j = 0; j < 6; ++j) {
      CHECK(std::abs(r.qdot_cmd[static_cast<std::size_t>(j)]) <=
            std::abs(r.qdot_ivpf[static_cast<std::size_t>(j)]) + 1e-12);
    }
    limited += r.envelope_scale < 1.0 ? 1 : 0;
    min_scale = std::min(min_scale, r.envelope_scale);
  }
  std::printf("\n  envelope: min scale %.3f, %d of 20 cycles limited", min_scale, limited);
  DOUBLES_EQUAL(0.0, min_scale, 1e-12);
  CHECK_EQUAL(static_cast<int>(rig.cc->counters().envelope_limited_cycles), limited);
}

TEST(ControlCycleEnvelope, MonitorScalesToTheAllowedApproachSpeed) {
  firmware::cycle::EnvelopeConfig e;
  const kinematics::Model robot = kinematics::j2n6s200();
  ivpf::Data data;
  kinematics::JointVector q;
  q << 275, 167.5, 57, 240, 82.5, 75;
  q *= fwtest::kDeg;
  kinematics::forward_kinematics(robot, q, data.kin);
  kinematics::Jacobian jt;
  kinematics::tool_jacobian(data.kin, jt);
  // A joint velocity moving the tool point at 0.2 m/s along +x, no rotation.
  Eigen::Matrix<double, 6, 1> twist;
  twist << 0.2, 0, 0, 0, 0, 0;
  const kinematics::JointVector qdot = jt.colPivHouseholderQr().solve(twist);
  const ivpf::Vec3 tool = kinematics::tool_pose(data.kin).translation();
  ivpf::StepInput in;
  in.num_obstacles = 1;
  in.obstacles[0].velocity = ivpf::Vec3(-0.1, 0, 0);  // approaching at 0.1 m/s
  ivpf::StepOutput out;
  out.num_obstacles = 1;
  out.obstacles[0].link = 6;
  out.obstacles[0].rho_b = 0.03;
  out.obstacles[0].o_j = tool;
  out.obstacles[0].p_j = tool + ivpf::Vec3(0.03, 0, 0);
  firmware::cycle::SeparationMonitor mon;
  const firmware::cycle::EnvelopeResult r = mon.evaluate(e, data, in, out, qdot);
  const double v_allow = firmware::cycle::allowed_approach_speed(e, 0.03, 0.1);
  DOUBLES_EQUAL(0.2, r.v_r, 1e-9);
  DOUBLES_EQUAL(v_allow / 0.2, r.scale, 1e-9);
  CHECK(r.scale < 1.0);
  // S_p at the scaled speed equals the separation: the arm can still stop in time.
  DOUBLES_EQUAL(0.03, firmware::cycle::protective_distance(e, r.scale * 0.2, 0.1), 1e-9);
  // Moving away is never limited.
  const firmware::cycle::EnvelopeResult away = mon.evaluate(e, data, in, out, -qdot);
  DOUBLES_EQUAL(1.0, away.scale, 0);
}

TEST_GROUP(ControlCycleHeap){};

TEST(ControlCycleHeap, NoAllocationOverThousandsOfCycles) {
  Rig rig;
  rig.feed.list.count = 3;
  rig.feed.list.items[1] = rig.feed.list.items[0];
  rig.feed.list.items[1].id = 2;
  rig.feed.list.items[1].position_m = {0.45, -0.1, 0.4};
  rig.feed.list.items[1].velocity_m_s = {0.0, 0.02, 0.0};
  hal::Obstacle& box = rig.feed.list.items[2];
  box.id = 3;
  box.shape = hal::ObstacleShape::kBox;
  box.position_m = {0.3, 0.3, 0.2};
  box.size_m = {0.05, 0.1, 0.2};
  // A declared imperfect sensor: margins on every track and the tracker's own velocity estimate.
  rig.cfg.sensor.noise_m = 0.005;
  rig.cfg.sensor.velocity_noise_m_s = 0.05;
  rig.cfg.sensor.max_accel_m_s2 = 2.0;
  rig.cfg.sensor.estimate_velocity = true;
  rig.make();
  rig.step();
  firmware::cycle::TelemetryRing* ring = new firmware::cycle::TelemetryRing;
  firmware::cycle::CycleRecord out;
  ivpf::test::AllocStats st;
  int safety_cycles = 0;
  int max_pairs = 0;
  int submitted = 0;
  int goal_events = 0;
  firmware::cycle::GoalEvent goal_event;
  {
    ivpf::test::AllocScope scope;
    for (int i = 0; i < 5000; ++i) {
      // The drives follow the command (so the arm moves and the field changes).
      for (int j = 0; j < 6; ++j) {
        auto& f = rig.bus.feedback.joints[static_cast<std::size_t>(j)];
        f.velocity_rad_s = rig.bus.command.velocity_rad_s[static_cast<std::size_t>(j)];
        f.position_rad += f.velocity_rad_s * 0.004;
      }
      // Goals handed in and their events taken while counting: a queue of three, a goto, a
      // stream, the speed override, a cancel.
      if (i % 250 == 0) {
        firmware::cycle::GoalCommand c;
        c.goal.id = static_cast<std::uint32_t>(i);
        c.goal.target.position = ivpf::Vec3(0.45 + 0.01 * ((i / 250) % 5), -0.05, 0.4);
        c.goal.dwell_s = 0.05;
        c.goal.speed_scale = 0.8;
        const int phase = (i / 250) % 5;
        c.kind = phase == 0 ? firmware::cycle::GoalCommandKind::kQueue
                 : phase == 1 ? firmware::cycle::GoalCommandKind::kGoto
                 : phase == 2 ? firmware::cycle::GoalCommandKind::kStream
                 : phase == 3 ? firmware::cycle::GoalCommandKind::kSpeed
                              : firmware::cycle::GoalCommandKind::kCancel;
        c.value = phase == 2 ? 0.5 : 0.7;
        for (int k = 0; k < (phase == 0 ? 3 : 1); ++k) submitted += rig.cc->submit(c) ? 1 : 0;
      }
      while (rig.cc->pop_goal_event(goal_event)) ++goal_events;
      const firmware::cycle::CycleRecord& rec = rig.step();
      safety_cycles += rec.safety != 0 ? 1 : 0;
      max_pairs = rec.safety_constraints > max_pairs ? rec.safety_constraints : max_pairs;
      ring->push(rec);
      if (i % 64 == 0) {
        while (ring->pop(out)) {
        }
      }
    }
    st = scope.stats();
  }
  delete ring;
  std::printf("\n  heap: %llu allocations over 5000 cycles (state %s; safety layer active in %d, up to %d pairs; "
              "%d goal commands, %d goal events, %u goals started)",
              static_cast<unsigned long long>(st.allocations), firmware::cycle::to_string(rig.cc->state()), safety_cycles,
              max_pairs, submitted, goal_events, rig.cc->counters().goals_started);
  CHECK_EQUAL(submitted, static_cast<int>(rig.cc->counters().goal_commands));  // every command taken
  CHECK(rig.cc->counters().goals_started >= 8);
  CHECK(goal_events > 20);
  CHECK(safety_cycles > 0);  // the QP path ran inside the counted scope
  CHECK_EQUAL(static_cast<int>(State::kRunning), static_cast<int>(rig.cc->state()));
  if (ivpf::test::alloc_counting_available()) {
    CHECK_EQUAL(0U, st.allocations);
  }
}

TEST(ControlCycleObstacles, GivenAListOlderThanTheBoundOnArrivalThenItIsCountedAndReportedOnceASecond) {
  Rig rig;
  rig.make();
  for (int i = 0; i < 10; ++i) rig.step();  // running
  firmware::cycle::FaultEvent e;
  while (rig.cc->pop_event(e)) {
  }
  // From now on every list arrives 130 ms after its capture: older than the 0.1 s bound.
  for (int i = 0; i < 400; ++i) {  // 1.6 s
    rig.world();
    rig.feed.list.capture_us = rig.feed.list.stamp_us - 130000;
    rig.cc->cycle(rig.now);
    rig.now += rig.period;
  }
  CHECK(rig.cc->counters().late_lists >= 40);  // a list every 8 cycles
  CHECK_EQUAL(130000U, rig.cc->counters().max_list_age_us);
  int reports = 0;
  while (rig.cc->pop_event(e)) {
    if (!e.late_list) continue;
    ++reports;
    CHECK_EQUAL(130000U, e.detail);
    CHECK_EQUAL(100000U, e.bound_us);
    CHECK(e.count >= 1U);
  }
  CHECK_EQUAL(2, reports);  // at its first, and a second later
  // Its tracks are stale from the start (held), and the arm keeps running.
  CHECK_EQUAL(static_cast<int>(State::kRunning), static_cast<int>(rig.cc->state()));
  CHECK(rig.cc->counters().stale_obstacle_cycles > 300);
}

TEST(ControlCycleObstacles, AListStampedAfterTheCycleTimeIsFresh) {
  // The executive collects frames after SYNC, so a list can carry a stamp later than the cycle's
  // time: that is age 0, not an underflow.
  Rig rig;
  rig.make();
  for (int i = 0; i < 100; ++i) {
    rig.feed.list.stamp_us = rig.now + 1500;
    rig.feed.list.items[0].stamp_us = rig.now + 1500;
    rig.world();
    rig.feed.list.stamp_us = rig.now + 1500;
    rig.cc->cycle(rig.now);
    rig.now += rig.period;
  }
  CHECK_EQUAL(static_cast<int>(State::kRunning), static_cast<int>(rig.cc->state()));
}
