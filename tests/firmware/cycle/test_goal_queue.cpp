// The cycle's goals (docs/operate.md) on hal's in-memory bus and feed, the drives following the
// command: the queue taken in order with arrival, dwell and the next goal; the hold with no
// goal; goto, cancel, a full queue, a goal's timeout; the streamed goal and its silence; the speed
// override. Every figure is a count of cycles or a command value, none a wall-clock time.
#include <cmath>
#include <cstdio>
#include <vector>

#include "kinematics/forward_kinematics.hpp"
#include "rig.hpp"

#include <CppUTest/TestHarness.h>

using firmware::cycle::AbandonReason;
using firmware::cycle::Goal;
using firmware::cycle::GoalCommand;
using firmware::cycle::GoalCommandKind;
using firmware::cycle::GoalEvent;
using firmware::cycle::GoalEventKind;
using firmware::cycle::GoalPhase;
using fwtest::Rig;

namespace {

// A rig with no configured target (the arm waits for goals) and the sphere moved out of the way.
struct GoalRig : Rig {
  std::vector<GoalEvent> events;

  GoalRig() {
    cfg.has_target = false;
    feed.list.items[0].position_m = {-0.6, -0.6, 0.9};
  }
  // The tool point at the drives' positions now.
  ivpf::Vec3 tool() const {
    kinematics::JointVector q;
    for (int j = 0; j < 6; ++j) q[j] = bus.feedback.joints[static_cast<std::size_t>(j)].position_rad;
    kinematics::Data kin;
    kinematics::forward_kinematics(model.robot, q, kin);
    return kinematics::tool_pose(kin).translation();
  }
  // One cycle with the drives following the last command; the events collected.
  void follow() {
    for (int j = 0; j < 6; ++j) {
      auto& f = bus.feedback.joints[static_cast<std::size_t>(j)];
      f.velocity_rad_s = bus.command.velocity_rad_s[static_cast<std::size_t>(j)];
      f.position_rad += f.velocity_rad_s * 0.004;
    }
    step();
    GoalEvent e;
    while (cc->pop_goal_event(e)) events.push_back(e);
  }
  // Cycles until an event of `kind` for goal `id` (at most `max`); its index in events, or -1.
  int until(GoalEventKind kind, std::uint32_t id, int max) {
    for (int i = 0; i < max; ++i) {
      for (std::size_t k = 0; k < events.size(); ++k) {
        if (events[k].kind == kind && events[k].goal == id) return static_cast<int>(k);
      }
      follow();
    }
    return -1;
  }
  void submit(GoalCommandKind kind, std::uint32_t id, const ivpf::Vec3& p, double value = 0.0, double dwell = 0.0) {
    GoalCommand c;
    c.kind = kind;
    c.goal.id = id;
    c.goal.target.position = p;
    c.goal.tolerance = 0.01;
    c.goal.dwell_s = dwell;
    c.value = value;
    CHECK(cc->submit(c));
  }
  int count(GoalEventKind kind, AbandonReason why = AbandonReason::kNone) const {
    int n = 0;
    for (const GoalEvent& e : events) n += e.kind == kind && e.reason == why ? 1 : 0;
    return n;
  }
};

}  // namespace

TEST_GROUP(ControlCycleGoals){};

TEST(ControlCycleGoals, GivenNoGoal_WhenRunning_ThenTheArmHolds) {
  GoalRig rig;
  rig.make();
  for (int i = 0; i < 20; ++i) rig.follow();
  CHECK_EQUAL(static_cast<int>(firmware::cycle::State::kRunning), static_cast<int>(rig.cc->state()));
  CHECK_EQUAL(static_cast<int>(GoalPhase::kIdle), static_cast<int>(rig.cc->goal_phase()));
  CHECK(rig.command_zero());
  CHECK_FALSE(rig.cc->arrived());
}

TEST(ControlCycleGoals, GivenThreeQueuedGoals_ThenEachArrivesInOrderAndTheLastIsHeld) {
  GoalRig rig;
  rig.make();
  rig.follow();
  const ivpf::Vec3 p0 = rig.tool();
  const ivpf::Vec3 goals[3] = {p0 + ivpf::Vec3(0.04, 0.0, 0.0), p0 + ivpf::Vec3(0.04, 0.04, 0.0),
                               p0 + ivpf::Vec3(0.0, 0.0, 0.03)};
  for (std::uint32_t k = 0; k < 3; ++k) rig.submit(GoalCommandKind::kQueue, k + 1, goals[k]);
  for (std::uint32_t k = 0; k < 3; ++k) {
    const int a = rig.until(GoalEventKind::kArrived, k + 1, 2000);
    CHECK(a >= 0);
    CHECK((rig.tool() - goals[k]).norm() < 0.0105);  // arrived: d0 below the tolerance (one step on)
  }
  rig.follow();
  // Order: started 1, arrived 1, done 1, started 2, ... done 3, idle.
  std::vector<GoalEventKind> kinds;
  std::vector<std::uint32_t> ids;
  for (const GoalEvent& e : rig.events) {
    kinds.push_back(e.kind);
    ids.push_back(e.goal);
  }
  const GoalEventKind expect[] = {GoalEventKind::kStarted, GoalEventKind::kArrived, GoalEventKind::kDone};
  CHECK_EQUAL(10U, rig.events.size());
  for (std::size_t i = 0; i < 9; ++i) {
    CHECK_EQUAL(static_cast<int>(expect[i % 3]), static_cast<int>(kinds[i]));
    CHECK_EQUAL(i / 3 + 1, ids[i]);
  }
  CHECK_EQUAL(static_cast<int>(GoalEventKind::kIdle), static_cast<int>(kinds[9]));
  CHECK_EQUAL(static_cast<int>(GoalPhase::kHolding), static_cast<int>(rig.cc->goal_phase()));
  CHECK(rig.cc->arrived());
  CHECK_EQUAL(3U, rig.cc->counters().goals_arrived);
  // Held: pushed 2 cm off, the field brings the tool back to the last goal.
  rig.bus.feedback.joints[0].position_rad += 0.04;
  for (int i = 0; i < 500; ++i) rig.follow();
  CHECK((rig.tool() - goals[2]).norm() < 0.01);
}

TEST(ControlCycleGoals, GivenADwell_ThenTheNextGoalStartsThatManyCyclesAfterTheArrival) {
  GoalRig rig;
  rig.make();
  rig.follow();
  const ivpf::Vec3 p0 = rig.tool();
  rig.submit(GoalCommandKind::kQueue, 7, p0 + ivpf::Vec3(0.03, 0.0, 0.0), 0.0, 0.2);  // 0.2 s = 50 cycles
  rig.submit(GoalCommandKind::kQueue, 8, p0);
  const int a = rig.until(GoalEventKind::kArrived, 7, 2000);
  CHECK(a >= 0);
  const int s = rig.until(GoalEventKind::kStarted, 8, 200);
  CHECK(s >= 0);
  const auto arrived = rig.events[static_cast<std::size_t>(a)].cycle;
  const auto started = rig.events[static_cast<std::size_t>(s)].cycle;
  CHECK_EQUAL(50U, started - arrived);
  CHECK(rig.until(GoalEventKind::kArrived, 8, 2000) >= 0);
}

TEST(ControlCycleGoals, GivenGoalsQueued_WhenGoto_ThenTheyAreAbandonedAndTheNewGoalIsFollowed) {
  GoalRig rig;
  rig.make();
  rig.follow();
  const ivpf::Vec3 p0 = rig.tool();
  rig.submit(GoalCommandKind::kQueue, 1, p0 + ivpf::Vec3(0.1, 0.0, 0.0));
  rig.submit(GoalCommandKind::kQueue, 2, p0 + ivpf::Vec3(0.1, 0.1, 0.0));
  for (int i = 0; i < 10; ++i) rig.follow();
  rig.submit(GoalCommandKind::kGoto, 3, p0 + ivpf::Vec3(0.0, 0.0, 0.04));
  rig.follow();
  CHECK_EQUAL(2, rig.count(GoalEventKind::kAbandoned, AbandonReason::kReplaced));
  CHECK_EQUAL(3U, rig.cc->goal().id);
  CHECK_EQUAL(0, rig.cc->queued());
  CHECK(rig.until(GoalEventKind::kArrived, 3, 2000) >= 0);
  CHECK(rig.until(GoalEventKind::kArrived, 1, 100) < 0);  // never taken again
}

TEST(ControlCycleGoals, GivenAGoal_WhenCancelled_ThenAbandonedAndTheArmHolds) {
  GoalRig rig;
  rig.make();
  rig.follow();
  rig.submit(GoalCommandKind::kQueue, 1, rig.tool() + ivpf::Vec3(0.1, 0.0, 0.0));
  for (int i = 0; i < 10; ++i) rig.follow();
  CHECK_FALSE(rig.command_zero());
  rig.submit(GoalCommandKind::kCancel, 0, ivpf::Vec3::Zero());
  rig.follow();
  CHECK_EQUAL(1, rig.count(GoalEventKind::kAbandoned, AbandonReason::kCancelled));
  CHECK_EQUAL(static_cast<int>(GoalPhase::kIdle), static_cast<int>(rig.cc->goal_phase()));
  // The field's command is zero now; the safety layer brakes what is left of the motion.
  for (int i = 0; i < 100; ++i) rig.follow();
  CHECK(rig.command_zero());
}

TEST(ControlCycleGoals, GivenAFullQueue_ThenTheNextGoalIsRefusedByName) {
  GoalRig rig;
  rig.make();
  rig.follow();
  const ivpf::Vec3 p0 = rig.tool();
  // The commands of one cycle are taken before its goal: 33 goals meet a queue of 32.
  for (std::uint32_t k = 1; k <= 33; ++k) rig.submit(GoalCommandKind::kQueue, k, p0 + ivpf::Vec3(0.02, 0.0, 0.0));
  rig.follow();
  CHECK_EQUAL(1, rig.count(GoalEventKind::kAbandoned, AbandonReason::kRefused));
  CHECK_EQUAL(33U, rig.events.front().goal);  // the refusal, then goal 1 started
  CHECK_EQUAL(static_cast<int>(GoalEventKind::kStarted), static_cast<int>(rig.events.back().kind));
  CHECK_EQUAL(firmware::cycle::kGoalQueueCapacity - 1, rig.cc->queued());
  STRCMP_EQUAL("queue-full", firmware::cycle::to_string(AbandonReason::kRefused));
}

TEST(ControlCycleGoals, GivenATimeout_ThenTheGoalIsAbandonedAndTheNextOneStarts) {
  GoalRig rig;
  rig.make();
  rig.follow();
  const ivpf::Vec3 p0 = rig.tool();
  GoalCommand c;
  c.goal.id = 1;
  c.goal.target.position = p0 + ivpf::Vec3(0.2, 0.0, 0.0);
  c.goal.timeout_s = 0.1;  // 25 cycles: far too short for 20 cm
  CHECK(rig.cc->submit(c));
  rig.submit(GoalCommandKind::kQueue, 2, p0);
  const int t = rig.until(GoalEventKind::kAbandoned, 1, 100);
  CHECK(t >= 0);
  CHECK_EQUAL(static_cast<int>(AbandonReason::kTimeout), static_cast<int>(rig.events[static_cast<std::size_t>(t)].reason));
  const int s = rig.until(GoalEventKind::kStarted, 2, 5);
  CHECK(s >= 0);
  CHECK_EQUAL(26U, rig.events[static_cast<std::size_t>(t)].cycle - rig.events[0].cycle);
}

TEST(ControlCycleGoals, GivenAStream_WhenItGoesSilent_ThenTheArmHoldsAfterItsTimeout) {
  GoalRig rig;
  rig.make();
  rig.follow();
  const ivpf::Vec3 p0 = rig.tool();
  for (int i = 0; i < 40; ++i) {  // a goal moving at 5 cm/s, updated every cycle
    rig.submit(GoalCommandKind::kStream, 5, p0 + ivpf::Vec3(0.0002 * i, 0.0, 0.0), 0.1);
    rig.follow();
  }
  CHECK_EQUAL(1, rig.count(GoalEventKind::kStarted));  // one stream, one start
  CHECK_EQUAL(static_cast<int>(GoalPhase::kStreaming), static_cast<int>(rig.cc->goal_phase()));
  CHECK_FALSE(rig.command_zero());
  int silent = 0;
  while (rig.count(GoalEventKind::kStreamTimeout) == 0 && silent < 100) {
    rig.follow();
    ++silent;
  }
  CHECK_EQUAL(26, silent);  // 0.1 s = 25 periods; the first cycle past it
  CHECK_EQUAL(static_cast<int>(GoalPhase::kIdle), static_cast<int>(rig.cc->goal_phase()));
  for (int i = 0; i < 100; ++i) rig.follow();
  CHECK(rig.command_zero());
}

TEST(ControlCycleGoals, GivenASpeedOverride_ThenTheCommandIsScaledByIt) {
  // Without the safety layer and the monitor the command is the field's times the override.
  GoalRig rig;
  rig.cfg.safety.enabled = false;
  rig.cfg.envelope.enabled = false;
  rig.make();
  rig.follow();
  rig.submit(GoalCommandKind::kQueue, 1, rig.tool() + ivpf::Vec3(0.1, 0.0, 0.0));
  rig.submit(GoalCommandKind::kSpeed, 0, ivpf::Vec3::Zero(), 0.25);
  rig.step();
  const firmware::cycle::CycleRecord& r = rig.cc->record();
  double field = 0.0;
  for (int j = 0; j < 6; ++j) {
    const auto k = static_cast<std::size_t>(j);
    DOUBLES_EQUAL(0.25 * r.qdot_ivpf[k], r.qdot_cmd[k], 1e-12);
    field += std::abs(r.qdot_ivpf[k]);
  }
  CHECK(field > 1e-3);
  rig.submit(GoalCommandKind::kSpeed, 0, ivpf::Vec3::Zero(), 0.0);
  rig.step();
  CHECK(rig.command_zero());
  DOUBLES_EQUAL(0.0, rig.cc->speed_override(), 0.0);
  rig.submit(GoalCommandKind::kSpeed, 0, ivpf::Vec3::Zero(), 7.0);  // clamped to 1
  rig.step();
  DOUBLES_EQUAL(1.0, rig.cc->speed_override(), 0.0);
}

TEST(ControlCycleGoals, GivenAConfiguredTarget_ThenItIsTheFirstGoalAndArrivesAsBefore) {
  Rig rig;  // the paper's static scene: target (0.45, 0, 0.4), sphere beside it
  rig.make();
  for (int i = 0; i < 3; ++i) rig.step();
  CHECK_EQUAL(static_cast<int>(GoalPhase::kMoving), static_cast<int>(rig.cc->goal_phase()));
  CHECK_EQUAL(0U, rig.cc->goal().id);
  DOUBLES_EQUAL(0.45, rig.cc->goal().target.position.x(), 0.0);
  CHECK_EQUAL(1U, rig.cc->counters().goals_started);
}

TEST(ControlCycleGoals, GivenAMovingGoal_ThenItArrivesOnlyOnceItHasStopped) {
  GoalRig rig;
  rig.make();
  rig.follow();
  const ivpf::Vec3 p0 = rig.tool();
  GoalCommand q;  // where the tool is: would arrive at once, but it is queued as a moving goal
  q.goal.id = 4;
  q.goal.target.position = p0;
  q.goal.moving = true;
  CHECK(rig.cc->submit(q));
  GoalCommand m;
  m.kind = GoalCommandKind::kMove;
  m.goal.id = 4;
  m.goal.moving = true;
  for (int i = 0; i < 100; ++i) {  // 2 cm/s along y for 0.4 s
    m.goal.target.position = p0 + ivpf::Vec3(0.0, 0.00008 * i, 0.0);
    CHECK(rig.cc->submit(m));
    rig.follow();
  }
  CHECK_EQUAL(0, rig.count(GoalEventKind::kArrived));
  CHECK_EQUAL(static_cast<int>(GoalPhase::kMoving), static_cast<int>(rig.cc->goal_phase()));
  DOUBLES_EQUAL(p0.y() + 0.00792, rig.cc->goal().target.position.y(), 1e-12);
  m.goal.moving = false;
  m.goal.id = 9;  // another goal's move: ignored
  CHECK(rig.cc->submit(m));
  rig.follow();
  CHECK(rig.cc->goal().moving);
  m.goal.id = 4;
  CHECK(rig.cc->submit(m));
  CHECK(rig.until(GoalEventKind::kArrived, 4, 500) >= 0);
}

TEST(ControlCycleGoals, GivenAGoalBehindTheSphere_WhenTheFieldStalls_ThenAStallEventPerPlanRequest) {
  // The paper's static scene with the real hand: the tool cannot reach the target beside the
  // sphere (docs/results.md), the field stalls and the route layer asks for a way round.
  GoalRig rig;
  rig.feed.list.items[0].position_m = {0.45, 0.1, 0.4};
  rig.make();
  rig.follow();
  rig.submit(GoalCommandKind::kQueue, 6, ivpf::Vec3(0.45, 0.0, 0.4));
  ivpf::route::PlanRequest req;
  for (int i = 0; i < 3000; ++i) {
    rig.follow();
    while (rig.cc->pop_plan_request(req)) {
      ivpf::route::Route none;  // the planner found nothing: the field goes on
      none.request = req.id;
      rig.cc->deliver_route(none);
    }
  }
  const auto requests = rig.cc->counters().route_requests;
  std::printf("\n  goal behind the sphere: %u plan requests, %d stall events", requests, rig.count(GoalEventKind::kStalled));
  CHECK(requests > 0);
  CHECK_EQUAL(static_cast<int>(requests), rig.count(GoalEventKind::kStalled));
  CHECK_EQUAL(requests, rig.cc->counters().goal_stalls);
  for (const GoalEvent& e : rig.events) {
    if (e.kind == GoalEventKind::kStalled) CHECK_EQUAL(6U, e.goal);
  }
}
