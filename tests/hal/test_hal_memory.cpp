#include <CppUTest/TestHarness.h>

#include <cmath>
#include <limits>

#include "alloc_counter.hpp"
#include "hal/memory.hpp"

// Given the in-memory hal, when the firmware reads and writes, then it sees what the test set and
// the test sees what it wrote, with no heap on the way.
TEST_GROUP(HalMemory){};

TEST(HalMemory, ReadReportsFreshnessAndCopiesFeedback) {
  hal::MemoryJointBus bus;
  hal::JointBusFeedback fb;
  CHECK_FALSE(bus.read(fb));
  bus.feedback.joints[2].fresh = true;
  bus.feedback.joints[2].position_rad = 1.25;
  bus.feedback.joints[2].state = hal::DriveState::kOperationEnabled;
  CHECK_TRUE(bus.read(fb));
  DOUBLES_EQUAL(1.25, fb.joints[2].position_rad, 0.0);
  STRCMP_EQUAL("operation enabled", hal::to_string(fb.joints[2].state));
}

TEST(HalMemory, NonFiniteCommandsBecomeZeroAndAreCounted) {
  hal::MemoryJointBus bus;
  hal::JointCommand cmd;
  cmd.velocity_rad_s = {0.1, std::numeric_limits<double>::quiet_NaN(), 0.3,
                        std::numeric_limits<double>::infinity(), 0.0, -0.2};
  bus.write(cmd);
  DOUBLES_EQUAL(0.0, bus.command.velocity_rad_s[1], 0.0);
  DOUBLES_EQUAL(0.0, bus.command.velocity_rad_s[3], 0.0);
  DOUBLES_EQUAL(-0.2, bus.command.velocity_rad_s[5], 0.0);
  CHECK_EQUAL(2U, bus.rejected_commands);
}

TEST(HalMemory, RequestsQueueAndBadJointIsRejected) {
  hal::MemoryJointBus bus;
  bus.request(hal::DriveRequest::kEnable);
  bus.request(hal::DriveRequest::kFaultReset, 3);
  bus.request(hal::DriveRequest::kQuickStop, 6);
  CHECK_EQUAL(2, bus.request_count);
  CHECK_EQUAL(3, bus.requests[1].joint);
  CHECK_EQUAL(1U, bus.rejected_requests);
}

TEST(HalMemory, ObstacleFeedAndClockDoNotAllocate) {
  hal::MemoryObstacleFeed feed;
  hal::ManualClock clock{10};
  hal::ObstacleList list;
  feed.list.count = 1;
  feed.list.items[0].shape = hal::ObstacleShape::kBox;
  ivpf::test::AllocScope scope;
  CHECK_FALSE(feed.read(list));
  feed.list.stamp_us = 5;
  CHECK_TRUE(feed.read(list));
  clock.advance(990);
  CHECK_EQUAL(1000U, clock.now_us());
  CHECK_EQUAL(0U, scope.stats().allocations);
  CHECK_EQUAL(1, list.count);
}

TEST(HalMemory, SteadyClockIsMonotonic) {
  hal::SteadyClock c;
  const auto a = c.now_us();
  const auto b = c.now_us();
  CHECK(b >= a);
  CHECK(a > 0U);
}

TEST(HalMemory, SteadyClockSleepsToAnAbsoluteTime) {
  hal::SteadyClock c;
  const auto t = c.now_us() + 2000;
  c.sleep_until_us(t);
  CHECK(c.now_us() >= t);
  const auto before = c.now_us();
  c.sleep_until_us(before - 1000);  // past: at once
  CHECK(c.now_us() - before < 100000);
}

// The clock adapter: scene time runs `scale` times slower than the wall from its construction;
// a scene deadline is slept to in wall time; scale 1 is the wall clock unchanged.
TEST(HalMemory, ScaledClockRunsSceneTimeScaleTimesSlower) {
  hal::ManualClock wall{5000000};
  const hal::ScaledClock scene{wall, 10.0};
  CHECK_EQUAL(5000000U, scene.now_us());  // both read the same at construction
  wall.advance(40000);                    // 40 ms of wall time ...
  CHECK_EQUAL(5004000U, scene.now_us());  // ... are 4 ms of scene time
  scene.sleep_until_us(5008000);          // the next 4 ms period's deadline
  CHECK_EQUAL(5080000U, wall.now_us());   // 40 ms more of wall time
  CHECK_EQUAL(5008000U, scene.now_us());
  DOUBLES_EQUAL(6.0, scene.scene_s(60.0), 1e-12);
  DOUBLES_EQUAL(0.04, scene.wall_s(0.004), 1e-12);
  CHECK_TRUE(scene.scaled());
  const hal::ScaledClock same{wall, 1.0};
  wall.advance(1234);
  CHECK_EQUAL(wall.now_us(), same.now_us());
  CHECK_FALSE(same.scaled());
  const hal::ScaledClock bad{wall, 0.0};  // not a scale: the wall's
  DOUBLES_EQUAL(1.0, bad.scale(), 0.0);
}
