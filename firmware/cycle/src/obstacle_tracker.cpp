#include "firmware/cycle/obstacle_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace firmware::cycle {

ObstacleCheck check_obstacle(const hal::Obstacle& o, const WatchdogConfig& w) noexcept {
  double p2 = 0.0, v2 = 0.0, q2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!std::isfinite(o.position_m[k]) || !std::isfinite(o.velocity_m_s[k]) || !std::isfinite(o.size_m[k])) {
      return ObstacleCheck::kNonFinite;
    }
    p2 += o.position_m[k] * o.position_m[k];
    v2 += o.velocity_m_s[k] * o.velocity_m_s[k];
  }
  for (double q : o.orientation_wxyz) {
    if (!std::isfinite(q)) return ObstacleCheck::kNonFinite;
    q2 += q * q;
  }
  if (std::sqrt(p2) > w.workspace_radius || std::sqrt(v2) > w.max_obstacle_speed) return ObstacleCheck::kOutOfRange;
  const int used = o.shape == hal::ObstacleShape::kSphere ? 1 : o.shape == hal::ObstacleShape::kCapsule ? 2 : 3;
  if (static_cast<int>(o.shape) > 2) return ObstacleCheck::kOutOfRange;
  for (int i = 0; i < used; ++i) {
    const double s = o.size_m[static_cast<std::size_t>(i)];
    if (s < 0.0 || s > w.max_obstacle_size || (i == 0 && s <= 0.0)) return ObstacleCheck::kOutOfRange;
  }
  if (o.shape == hal::ObstacleShape::kBox && (o.size_m[1] <= 0.0 || o.size_m[2] <= 0.0)) {
    return ObstacleCheck::kOutOfRange;
  }
  if (o.shape != hal::ObstacleShape::kSphere && std::abs(std::sqrt(q2) - 1.0) > 0.01) {
    return ObstacleCheck::kOutOfRange;
  }
  return ObstacleCheck::kOk;
}

ivpf::geometry::Shape to_shape(const hal::Obstacle& o, const ivpf::Vec3& p, double margin) noexcept {
  const ivpf::Quat q(o.orientation_wxyz[0], o.orientation_wxyz[1], o.orientation_wxyz[2], o.orientation_wxyz[3]);
  ivpf::Vec3 size(o.size_m[0], o.size_m[1], o.size_m[2]);
  if (margin > 0.0) {
    // Sphere: radius; capsule: radius (its half length stays); box: every half extent.
    if (o.shape == hal::ObstacleShape::kBox) size.array() += margin;
    else size[0] += margin;
  }
  return ivpf::geometry::shape_of(o.shape, p, q.normalized(), size);
}

TrackPolicy track_policy(const Config& c) noexcept {
  const SensorTiming t = sensor_timing(c);
  TrackPolicy p;
  p.stale_us = static_cast<std::uint64_t>(std::llround(t.stale_s * 1e6));
  p.margins = t.margins;
  p.noise_m = c.sensor.noise_m;
  p.velocity_noise_m_s = c.sensor.velocity_noise_m_s;
  p.max_speed_m_s = c.sensor.max_speed_m_s;
  p.max_accel_m_s2 = c.sensor.max_accel_m_s2;
  p.max_margin_m = c.sensor.max_margin_m;
  p.estimate_velocity = c.sensor.estimate_velocity;
  return p;
}

double track_margin(const TrackPolicy& p, double age_s, double speed, bool stale) noexcept {
  if (!p.margins) return 0.0;
  const double a = std::max(age_s, 0.0);
  // The speed it may have gained since: a_max x age, at most from -v_max to v_max.
  const double drift = std::min(0.5 * p.max_accel_m_s2 * a * a, 2.0 * p.max_speed_m_s * a);
  double m = p.noise_m + p.velocity_noise_m_s * a + drift;
  if (stale) m += speed * a;
  return std::min(m, p.max_margin_m);
}

ObstacleCheck ObstacleTracker::update(const hal::ObstacleList& list, const WatchdogConfig& w,
                                     const TrackPolicy& p) noexcept {
  if (list.stamp_us == 0 || list.stamp_us == last_list_us_) return ObstacleCheck::kOk;
  const int n = list.count < 0 ? 0 : (list.count > hal::kMaxObstacles ? hal::kMaxObstacles : list.count);
  for (int i = 0; i < n; ++i) {
    const ObstacleCheck c = check_obstacle(list.items[static_cast<std::size_t>(i)], w);
    if (c != ObstacleCheck::kOk) return c;
  }
  // The list's capture: before its arrival, never after it; not given, each obstacle's arrival.
  const bool captured = list.capture_us != 0 && list.capture_us <= list.stamp_us;
  last_list_us_ = list.stamp_us;
  last_age_us_ = captured ? list.stamp_us - list.capture_us : 0;
  ++lists_;
  for (int i = 0; i < n; ++i) {
    const hal::Obstacle& o = list.items[static_cast<std::size_t>(i)];
    Track* slot = nullptr;
    Track* free_slot = nullptr;
    Track* oldest = &tracks_[0];
    for (Track& t : tracks_) {
      if (t.used && t.o.id == o.id) {
        slot = &t;
        break;
      }
      if (!t.used && free_slot == nullptr) free_slot = &t;
      if (t.used && t.o.stamp_us < oldest->o.stamp_us) oldest = &t;
    }
    const bool same = slot != nullptr;
    if (slot == nullptr) slot = free_slot != nullptr ? free_slot : oldest;
    const hal::Obstacle before = slot->o;
    const std::uint64_t before_us = slot->capture_us;
    slot->o = o;
    if (slot->o.stamp_us == 0) slot->o.stamp_us = list.stamp_us;
    slot->capture_us = captured ? list.capture_us : slot->o.stamp_us;
    slot->used = true;
    slot->reports = same ? slot->reports + 1 : 1;
    if (p.estimate_velocity) estimate(*slot, before, before_us);
  }
  return ObstacleCheck::kOk;
}

// The alpha-beta estimate of track t's position and velocity from its new report (in t.o) and the
// estimate `before` at `before_us`: the first report has no velocity, the second the difference,
// then the filter. A report captured no later than the previous one keeps the previous velocity.
void ObstacleTracker::estimate(Track& t, const hal::Obstacle& before, std::uint64_t before_us) noexcept {
  const double dt = t.capture_us > before_us ? static_cast<double>(t.capture_us - before_us) * 1e-6 : 0.0;
  for (std::size_t k = 0; k < 3; ++k) {
    if (t.reports == 1) {
      t.o.velocity_m_s[k] = 0.0;
    } else if (!(dt > 0.0)) {
      t.o.velocity_m_s[k] = before.velocity_m_s[k];
    } else if (t.reports == 2) {
      t.o.velocity_m_s[k] = (t.o.position_m[k] - before.position_m[k]) / dt;
    } else {
      const double predicted = before.position_m[k] + before.velocity_m_s[k] * dt;
      const double r = t.o.position_m[k] - predicted;
      t.o.position_m[k] = predicted + kVelocityAlpha * r;
      t.o.velocity_m_s[k] = before.velocity_m_s[k] + kVelocityBeta * r / dt;
    }
  }
}

int ObstacleTracker::tracks() const noexcept {
  int n = 0;
  for (const Track& t : tracks_) n += t.used ? 1 : 0;
  return n;
}

int ObstacleTracker::build(std::uint64_t now_us, const TrackPolicy& p, ivpf::StepInput& in) noexcept {
  int n = 0;
  int stale = 0;
  max_margin_ = 0.0;
  for (const Track& t : tracks_) {
    if (!t.used) continue;
    const hal::Obstacle& o = t.o;
    const ivpf::Vec3 p0(o.position_m[0], o.position_m[1], o.position_m[2]);
    ivpf::Vec3 v(o.velocity_m_s[0], o.velocity_m_s[1], o.velocity_m_s[2]);
    // A reported speed within the declared velocity noise is not told apart from standing still:
    // taken as 0 (the margin's velocity-noise term covers what it may be).
    if (p.margins && !p.estimate_velocity && v.norm() <= p.velocity_noise_m_s) v.setZero();
    const std::uint64_t age_us = now_us > t.capture_us ? now_us - t.capture_us : 0;
    const double age_s = static_cast<double>(age_us) * 1e-6;
    ivpf::Obstacle& out = in.obstacles[static_cast<std::size_t>(n)];
    out.id = o.id;
    const bool held = age_us > p.stale_us;
    const double margin = track_margin(p, age_s, v.norm(), held);
    max_margin_ = std::max(max_margin_, margin);
    if (held) {
      out.shape = to_shape(o, p0, margin);  // held at its last pose
      out.velocity = ivpf::Vec3::Zero();
      ++stale;
    } else {
      out.shape = to_shape(o, p0 + v * age_s, margin);
      out.velocity = v;
    }
    ++n;
  }
  in.num_obstacles = n;
  return stale;
}

}  // namespace firmware::cycle
