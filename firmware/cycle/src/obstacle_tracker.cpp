#include "firmware/cycle/obstacle_tracker.hpp"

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

ivpf::geometry::Shape to_shape(const hal::Obstacle& o, const ivpf::Vec3& p) noexcept {
  const ivpf::Quat q(o.orientation_wxyz[0], o.orientation_wxyz[1], o.orientation_wxyz[2], o.orientation_wxyz[3]);
  return ivpf::geometry::shape_of(o.shape, p, q.normalized(), ivpf::Vec3(o.size_m[0], o.size_m[1], o.size_m[2]));
}

ObstacleCheck ObstacleTracker::update(const hal::ObstacleList& list, const WatchdogConfig& w) noexcept {
  if (list.stamp_us == 0 || list.stamp_us == last_list_us_) return ObstacleCheck::kOk;
  const int n = list.count < 0 ? 0 : (list.count > hal::kMaxObstacles ? hal::kMaxObstacles : list.count);
  for (int i = 0; i < n; ++i) {
    const ObstacleCheck c = check_obstacle(list.items[static_cast<std::size_t>(i)], w);
    if (c != ObstacleCheck::kOk) return c;
  }
  last_list_us_ = list.stamp_us;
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
    if (slot == nullptr) slot = free_slot != nullptr ? free_slot : oldest;
    slot->o = o;
    if (slot->o.stamp_us == 0) slot->o.stamp_us = list.stamp_us;
    slot->used = true;
  }
  return ObstacleCheck::kOk;
}

int ObstacleTracker::tracks() const noexcept {
  int n = 0;
  for (const Track& t : tracks_) n += t.used ? 1 : 0;
  return n;
}

int ObstacleTracker::build(std::uint64_t now_us, std::uint64_t stale_age_us, ivpf::StepInput& in) const noexcept {
  int n = 0;
  int stale = 0;
  for (const Track& t : tracks_) {
    if (!t.used) continue;
    const hal::Obstacle& o = t.o;
    const ivpf::Vec3 p0(o.position_m[0], o.position_m[1], o.position_m[2]);
    const ivpf::Vec3 v(o.velocity_m_s[0], o.velocity_m_s[1], o.velocity_m_s[2]);
    const std::uint64_t age_us = now_us > o.stamp_us ? now_us - o.stamp_us : 0;
    ivpf::Obstacle& out = in.obstacles[static_cast<std::size_t>(n)];
    out.id = o.id;
    if (age_us > stale_age_us) {
      out.shape = to_shape(o, p0);  // held at its last pose
      out.velocity = ivpf::Vec3::Zero();
      ++stale;
    } else {
      out.shape = to_shape(o, p0 + v * (static_cast<double>(age_us) * 1e-6));
      out.velocity = v;
    }
    ++n;
  }
  in.num_obstacles = n;
  return stale;
}

}  // namespace firmware::cycle
