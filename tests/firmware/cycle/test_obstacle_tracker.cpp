// firmware::cycle::ObstacleTracker: extrapolation with the velocity, stale tracks, shapes.
#include <cmath>
#include <limits>

#include "firmware/cycle/config.hpp"
#include "firmware/cycle/obstacle_tracker.hpp"

#include <CppUTest/TestHarness.h>

TEST_GROUP(FirmwareTracker){};

TEST(FirmwareTracker, ExtrapolatesWithVelocityThenHoldsStaleTracks) {
  firmware::cycle::WatchdogConfig w;
  firmware::cycle::ObstacleTracker tr;
  hal::ObstacleList l;
  l.count = 1;
  l.stamp_us = 1000000;
  l.items[0].id = 7;
  l.items[0].position_m = {0.5, 0.0, 0.4};
  l.items[0].velocity_m_s = {0.0, 0.2, 0.0};
  l.items[0].size_m = {0.05, 0, 0};
  l.items[0].stamp_us = 1000000;
  CHECK(tr.update(l, w) == firmware::cycle::ObstacleCheck::kOk);
  ivpf::StepInput in;
  CHECK_EQUAL(0, tr.build(1050000, 100000, in));  // 50 ms later: extrapolated 1 cm
  CHECK_EQUAL(1, in.num_obstacles);
  const auto& s = std::get<ivpf::geometry::Sphere>(in.obstacles[0].shape);
  DOUBLES_EQUAL(0.01, s.center.y(), 1e-12);
  CHECK_EQUAL(7, in.obstacles[0].id);
  CHECK_EQUAL(1, tr.build(1150000, 100000, in));  // 150 ms: stale, held at its last pose
  const auto& s2 = std::get<ivpf::geometry::Sphere>(in.obstacles[0].shape);
  DOUBLES_EQUAL(0.0, s2.center.y(), 1e-12);
  CHECK(in.obstacles[0].velocity.isZero());
  // A track missing from a newer list is kept; a new id takes a new slot.
  l.stamp_us = 1200000;
  l.items[0].id = 8;
  l.items[0].stamp_us = 1200000;
  CHECK(tr.update(l, w) == firmware::cycle::ObstacleCheck::kOk);
  CHECK_EQUAL(2, tr.tracks());
  // An implausible list is refused and not taken.
  l.stamp_us = 1300000;
  l.items[0].position_m[0] = std::numeric_limits<double>::infinity();
  CHECK(tr.update(l, w) == firmware::cycle::ObstacleCheck::kNonFinite);
  CHECK_EQUAL(1200000U, tr.last_list_us());
}

TEST(FirmwareTracker, Shapes) {
  hal::Obstacle o;
  o.shape = hal::ObstacleShape::kCapsule;
  o.size_m = {0.05, 0.2, 0};
  const auto c = std::get<ivpf::geometry::Capsule>(firmware::cycle::to_shape(o, ivpf::Vec3(0, 0, 1)));
  DOUBLES_EQUAL(0.8, c.a.z(), 1e-12);
  DOUBLES_EQUAL(1.2, c.b.z(), 1e-12);
  o.shape = hal::ObstacleShape::kBox;
  o.size_m = {0.1, 0.2, 0.3};
  const auto b = std::get<ivpf::geometry::Box>(firmware::cycle::to_shape(o, ivpf::Vec3(0, 0, 1)));
  DOUBLES_EQUAL(0.3, b.half_extents.z(), 1e-12);
}
