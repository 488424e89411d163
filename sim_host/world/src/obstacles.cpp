// A scenario obstacle at time t, in one place: where it is and how fast it moves, its shape as the
// controller, the metrics and the RRT* world see it (sim/scenario.hpp), and what the obstacle
// sensor reports of it (sim/sensor.hpp).
#include <cstdint>

#include "sim/scenario.hpp"
#include "sim/sensor.hpp"

namespace sim {

namespace {
// Piecewise-linear along the waypoints (not empty), held before the first and after the last.
Vec3 along_waypoints(const std::vector<Waypoint>& w, double t) noexcept {
  if (t <= w.front().t) {
    return w.front().position;
  }
  for (std::size_t i = 1; i < w.size(); ++i) {
    const Waypoint& a = w[i - 1];
    const Waypoint& b = w[i];
    if (t <= b.t) {
      const double u = (t - a.t) / (b.t - a.t);
      return a.position + u * (b.position - a.position);
    }
  }
  return w.back().position;
}
}  // namespace

Vec3 obstacle_position_at(const ScenarioObstacle& o, double t) noexcept {
  if (o.waypoints.empty()) {
    return o.position + t * o.velocity;
  }
  return along_waypoints(o.waypoints, t);
}

Vec3 goal_position_at(const ScenarioGoal& g, double t) noexcept {
  return g.waypoints.empty() ? g.target.position : along_waypoints(g.waypoints, t);
}

Vec3 obstacle_velocity_at(const ScenarioObstacle& o, double t) noexcept {
  if (o.waypoints.empty()) {
    return o.velocity;
  }
  for (std::size_t i = 1; i < o.waypoints.size(); ++i) {
    const Waypoint& a = o.waypoints[i - 1];
    const Waypoint& b = o.waypoints[i];
    if (t >= a.t && t < b.t) {
      return (b.position - a.position) / (b.t - a.t);
    }
  }
  return Vec3::Zero();
}

ivpf::geometry::Shape obstacle_shape_at(const ScenarioObstacle& o, double t) noexcept {
  const Vec3 size = o.type == hal::ObstacleShape::kBox ? Vec3(0.5 * o.size) : Vec3(o.radius, o.half_length, 0.0);
  return ivpf::geometry::shape_of(o.type, obstacle_position_at(o, t), o.orientation, size);
}

hal::Obstacle sensor_obstacle(const ScenarioObstacle& o, double t) {
  hal::Obstacle h;
  h.id = static_cast<std::uint8_t>(o.id);
  const Vec3 p = obstacle_position_at(o, t);
  const Vec3 v = obstacle_velocity_at(o, t);
  h.position_m = {p.x(), p.y(), p.z()};
  h.velocity_m_s = {v.x(), v.y(), v.z()};
  h.orientation_wxyz = {o.orientation.w(), o.orientation.x(), o.orientation.y(), o.orientation.z()};
  switch (o.type) {
    case hal::ObstacleShape::kSphere:
    case hal::ObstacleShape::kHull:  // not in a scenario: the sensor publishes it as a sphere
      h.shape = hal::ObstacleShape::kSphere;
      h.size_m = {o.radius, 0.0, 0.0};
      break;
    case hal::ObstacleShape::kCapsule:
      h.shape = hal::ObstacleShape::kCapsule;
      h.size_m = {o.radius, o.half_length, 0.0};
      break;
    case hal::ObstacleShape::kBox:
      h.shape = hal::ObstacleShape::kBox;
      h.size_m = {0.5 * o.size.x(), 0.5 * o.size.y(), 0.5 * o.size.z()};
      break;
  }
  return h;
}

}  // namespace sim
