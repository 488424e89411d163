// firmware::cycle::ObstacleTracker: extrapolation with the velocity, stale tracks, shapes.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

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

namespace {

hal::ObstacleList one_sphere(std::uint64_t arrival_us, std::uint64_t capture_us, double y, double vy) {
  hal::ObstacleList l;
  l.count = 1;
  l.stamp_us = arrival_us;
  l.capture_us = capture_us;
  l.items[0].id = 3;
  l.items[0].position_m = {0.5, y, 0.4};
  l.items[0].velocity_m_s = {0.0, vy, 0.0};
  l.items[0].size_m = {0.05, 0, 0};
  l.items[0].stamp_us = arrival_us;
  return l;
}

double center_y(const ivpf::StepInput& in) { return std::get<ivpf::geometry::Sphere>(in.obstacles[0].shape).center.y(); }
double radius(const ivpf::StepInput& in) { return std::get<ivpf::geometry::Sphere>(in.obstacles[0].shape).radius; }

}  // namespace

TEST(FirmwareTracker, GivenACaptureTimeThenTheTrackIsExtrapolatedFromTheCaptureNotTheArrival) {
  firmware::cycle::WatchdogConfig w;
  firmware::cycle::ObstacleTracker tr;
  // Captured at 1.00 s at y = 0, moving +0.2 m/s, arrived 70 ms later.
  CHECK(tr.update(one_sphere(1070000, 1000000, 0.0, 0.2), w) == firmware::cycle::ObstacleCheck::kOk);
  CHECK_EQUAL(70000U, tr.last_list_age_us());
  ivpf::StepInput in;
  firmware::cycle::TrackPolicy p;
  p.stale_us = 200000;
  CHECK_EQUAL(0, tr.build(1080000, p, in));  // 80 ms after the capture: 1.6 cm on
  DOUBLES_EQUAL(0.016, center_y(in), 1e-12);
  // A capture "after" its arrival (clocks apart) is not believed: the arrival is taken.
  firmware::cycle::ObstacleTracker tr2;
  CHECK(tr2.update(one_sphere(1070000, 1090000, 0.0, 0.2), w) == firmware::cycle::ObstacleCheck::kOk);
  CHECK_EQUAL(0U, tr2.last_list_age_us());
  tr2.build(1080000, p, in);
  DOUBLES_EQUAL(0.002, center_y(in), 1e-12);
}

TEST(FirmwareTracker, GivenDeclaredErrorsThenTheMarginGrowsWithAgeUpToItsBoundAndMoreWhenStale) {
  firmware::cycle::TrackPolicy p;
  p.stale_us = 100000;
  p.margins = true;
  p.noise_m = 0.005;
  p.velocity_noise_m_s = 0.02;
  p.max_accel_m_s2 = 2.0;
  p.max_speed_m_s = 1.0;
  p.max_margin_m = 0.3;
  // Fresh, 50 ms: 5 mm + 0.02 x 0.05 + 2 x 0.05^2 / 2 = 8.5 mm.
  DOUBLES_EQUAL(0.0085, firmware::cycle::track_margin(p, 0.05, 0.2, false), 1e-12);
  // Stale, 150 ms, moving 0.2 m/s: + 0.2 x 0.15 held where it was.
  DOUBLES_EQUAL(0.005 + 0.02 * 0.15 + 0.5 * 2.0 * 0.15 * 0.15 + 0.2 * 0.15,
                firmware::cycle::track_margin(p, 0.15, 0.2, true), 1e-12);
  // Long unseen: the speed change is at most 2 v_max, then the bound.
  DOUBLES_EQUAL(0.3, firmware::cycle::track_margin(p, 2.0, 0.0, false), 1e-12);
  p.max_margin_m = 10.0;  // unbounded: 5 mm + 4 cm + min(4 m, 2 x 1 m/s x 2 s)
  DOUBLES_EQUAL(0.005 + 0.04 + 4.0, firmware::cycle::track_margin(p, 2.0, 0.0, false), 1e-12);
  p.max_accel_m_s2 = 0.5;  // now the acceleration bounds it: 0.5 x 0.5 x 4 = 1 m
  DOUBLES_EQUAL(0.005 + 0.04 + 1.0, firmware::cycle::track_margin(p, 2.0, 0.0, false), 1e-12);
  p.max_accel_m_s2 = 2.0;
  p.max_margin_m = 0.3;
  // An ideal sensor (nothing declared): no margin.
  firmware::cycle::TrackPolicy ideal;
  DOUBLES_EQUAL(0.0, firmware::cycle::track_margin(ideal, 1.0, 1.0, true), 0.0);
  // In the shapes: the sphere's radius grows by the margin.
  firmware::cycle::WatchdogConfig w;
  firmware::cycle::ObstacleTracker tr;
  tr.update(one_sphere(1000000, 1000000, 0.0, 0.0), w, p);
  ivpf::StepInput in;
  tr.build(1050000, p, in);
  DOUBLES_EQUAL(0.05 + firmware::cycle::track_margin(p, 0.05, 0.0, false), radius(in), 1e-12);
  DOUBLES_EQUAL(firmware::cycle::track_margin(p, 0.05, 0.0, false), tr.last_max_margin(), 1e-12);
  // Boxes grow on every half extent, capsules on their radius only.
  hal::Obstacle b;
  b.shape = hal::ObstacleShape::kBox;
  b.size_m = {0.1, 0.2, 0.3};
  const auto box = std::get<ivpf::geometry::Box>(firmware::cycle::to_shape(b, ivpf::Vec3::Zero(), 0.01));
  DOUBLES_EQUAL(0.11, box.half_extents.x(), 1e-12);
  DOUBLES_EQUAL(0.31, box.half_extents.z(), 1e-12);
  hal::Obstacle c;
  c.shape = hal::ObstacleShape::kCapsule;
  c.size_m = {0.05, 0.2, 0};
  const auto cap = std::get<ivpf::geometry::Capsule>(firmware::cycle::to_shape(c, ivpf::Vec3::Zero(), 0.01));
  DOUBLES_EQUAL(0.06, cap.radius, 1e-12);
  DOUBLES_EQUAL(0.4, (cap.b - cap.a).norm(), 1e-12);
}

TEST(FirmwareTracker, GivenNoisyPositionsThenTheEstimatedVelocityConvergesOnTheTrueOne) {
  // 15 Hz captures of an obstacle moving (0.3, -0.1, 0) m/s, each position off by up to 5 mm, the
  // reported velocity garbage (the filter must not use it).
  firmware::cycle::WatchdogConfig w;
  firmware::cycle::TrackPolicy p;
  p.estimate_velocity = true;
  p.stale_us = 1000000;
  firmware::cycle::ObstacleTracker tr;
  std::uint64_t state = 12345;
  const auto noise = [&state]() {  // uniform in [-5, 5] mm, a fixed sequence
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * 0.01;
  };
  const double vx = 0.3, vy = -0.1;
  const double period = 1.0 / 15.0;
  ivpf::StepInput in;
  double worst_late = 0.0;
  for (int k = 0; k < 60; ++k) {
    const double t = period * k;
    hal::ObstacleList l;
    l.count = 1;
    const auto capture = static_cast<std::uint64_t>(std::llround((1.0 + t) * 1e6));
    l.capture_us = capture;
    l.stamp_us = capture + 100000;  // 100 ms latency
    l.items[0].id = 9;
    l.items[0].position_m = {0.2 + vx * t + noise(), vy * t + noise(), 0.5 + noise()};
    l.items[0].velocity_m_s = {-2.0, 2.0, 1.0};
    l.items[0].size_m = {0.05, 0, 0};
    l.items[0].stamp_us = l.stamp_us;
    CHECK(tr.update(l, w, p) == firmware::cycle::ObstacleCheck::kOk);
    tr.build(l.stamp_us, p, in);
    if (k >= 30) {
      worst_late = std::max(worst_late, (in.obstacles[0].velocity - ivpf::Vec3(vx, vy, 0.0)).norm());
    }
  }
  // After 2 s: within 5 cm/s of the truth (the noise alone is 15 cm/s between two captures).
  CHECK_TEXT(worst_late < 0.05, std::to_string(worst_late).c_str());
  // And the extrapolated position 100 ms after the capture within 1 cm of the true one.
  const double t_last = period * 59;
  const ivpf::Vec3 truth(0.2 + vx * (t_last + 0.1), vy * (t_last + 0.1), 0.5);
  const ivpf::Vec3 c = std::get<ivpf::geometry::Sphere>(in.obstacles[0].shape).center;
  CHECK_TEXT((c - truth).norm() < 0.01, std::to_string((c - truth).norm()).c_str());
}
