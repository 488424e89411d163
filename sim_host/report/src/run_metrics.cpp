// The metrics of a run, computed in one place (see sim/report/run_metrics.hpp).
#include "sim/report/run_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ivpf/world/bodies.hpp"
#include "ivpf/world/self.hpp"

namespace sim::report {

using kinematics::JointVector;

double arm_obstacle_proximity(const Scenario& s, const kinematics::Model& robot, const JointVector& q, double t,
                              std::vector<ObstacleProximity>& per) {
  const ivpf::world::ArmBodies bodies = ivpf::world::bodies_at(robot, q);
  const double inf = std::numeric_limits<double>::infinity();
  per.assign(s.obstacles.size(), ObstacleProximity{inf, 0, Vec3::Zero(), Vec3::UnitX()});
  double best = inf;
  for (std::size_t j = 0; j < s.obstacles.size(); ++j) {
    const ivpf::world::Nearest n = ivpf::world::nearest_body(bodies, obstacle_shape_at(s.obstacles[j], t));
    ObstacleProximity& p = per[j];
    if (n.body >= 0) {
      p.distance = n.result.distance;
      p.link = robot.bodies[static_cast<std::size_t>(n.body)].link;
      p.point_arm = n.result.point_a;
      p.normal = n.result.normal;
    }
    best = std::min(best, p.distance);
  }
  return best;
}

bool obstacle_is_static(const ScenarioObstacle& o) noexcept {
  if (o.waypoints.empty()) return o.velocity.squaredNorm() == 0.0;
  for (const Waypoint& w : o.waypoints) {
    if (w.position != o.waypoints.front().position) return false;
  }
  return true;
}

RunMetrics::RunMetrics(const Scenario& s, Planner planner, Layers layers, bool keep_series)
    : s_(s), robot_(kinematics::j2n6s200(s.hand, s.fingers)), keep_series_(keep_series) {
  result_.scenario = s.name;
  result_.planner = planner;
  result_.metrics.layers = layers;
  ia_ = find_obstacle(s, s.obstacle_a);
  ib_ = find_obstacle(s, s.obstacle_b);
  for (const ScenarioObstacle& o : s.obstacles) static_.push_back(obstacle_is_static(o));
  in_contact_.assign(s.obstacles.size(), false);
  self_in_contact_.assign(
      static_cast<std::size_t>(robot_.num_self_pairs + robot_.num_bodies * ivpf::world::cell_elements(s_.cell)), false);
  Metrics& m = result_.metrics;
  m.min_d1_m = m.min_d2_m = m.min_distance_m = m.min_self_distance_m = std::numeric_limits<double>::infinity();
  m.legs.resize(s.targets.size());
  for (LegMetrics& l : m.legs) l.min_distance_m = std::numeric_limits<double>::infinity();
  dt_ = 1.0 / s.control_rate;
}

void RunMetrics::start_leg(int leg, double t) {
  Metrics& m = result_.metrics;
  if (leg < 0 || leg >= static_cast<int>(m.legs.size())) return;
  leg_ = leg;
  leg_contacts_ = static_cast<int>(m.contacts.size());
  m.legs[static_cast<std::size_t>(leg)].start_s = t;
}

void RunMetrics::arrive_leg(int leg, double t) {
  Metrics& m = result_.metrics;
  if (leg < 0 || leg >= static_cast<int>(m.legs.size())) return;
  LegMetrics& l = m.legs[static_cast<std::size_t>(leg)];
  if (l.arrived) return;
  l.arrived = true;
  l.time_s = t - l.start_s;
  bool all = true;
  for (const LegMetrics& x : m.legs) all = all && x.arrived;
  if (all && !m.arrived) {
    m.arrived = true;
    m.time_s = t;
  }
}

namespace {

// A new contact into the metrics: approaching or stopped, the run's first collision, the list.
void count_contact(const Contact& c, Metrics& m) {
  if (c.approach_speed_m_s > kContactApproachThreshold) {
    ++m.contacts_approaching;
  } else {
    ++m.contacts_stopped;
  }
  if (!m.collision) {
    m.collision = true;
    m.collision_time_s = c.t;
    m.collision_with = c.obstacle;
  }
  m.contacts.push_back(c);
}

}  // namespace

// The arm against itself and the mounting plane (ivpf::world::self.hpp): a contact per interval in
// which a self pair or a body and the plane touch, at its first sample. The approach speed is the
// rate at which the two sides close (n . (v_a - v_b); the plane does not move).
void RunMetrics::add_self_contacts(double t, const JointVector& vel) {
  ivpf::world::ArmBodies bodies;
  ivpf::world::place_bodies(robot_, kin_, bodies);  // kin_ holds this sample's q (add())
  Metrics& m = result_.metrics;
  const auto record = [&](std::size_t slot, int a, int b, const ivpf::geometry::DistanceResult& d) {
    const bool touching = d.distance <= 0.0;
    if (touching && !self_in_contact_[slot]) {
      const int link_a = robot_.bodies[static_cast<std::size_t>(a)].link;
      kinematics::point_jacobian(kin_, link_a, d.point_a, jac_);
      double approach = d.normal.dot(jac_.topRows<3>() * vel);
      Contact c;
      c.t = t;
      c.link = link_a;
      c.depth_m = -d.distance;
      if (b < 0) {  // a cell element: the plane, a fixed shape or a keep-out zone, all static
        c.obstacle = ivpf::world::is_zone(b) ? std::string("zone: ") + ivpf::world::cell_element_name(s_.cell, b)
                     : ivpf::world::is_cell_shape(b) ? std::string("cell: ") + ivpf::world::cell_element_name(s_.cell, b)
                                                     : std::string("mounting plane");
        c.obstacle_static = true;
        ++m.contacts_static;
      } else {
        const int link_b = robot_.bodies[static_cast<std::size_t>(b)].link;
        kinematics::point_jacobian(kin_, link_b, d.point_b, jac_);
        approach -= d.normal.dot(jac_.topRows<3>() * vel);
        c.obstacle = std::string("self: ") + robot_.bodies[static_cast<std::size_t>(a)].name + " / " +
                     robot_.bodies[static_cast<std::size_t>(b)].name;
        c.obstacle_static = false;
        ++m.contacts_self;
      }
      c.approach_speed_m_s = approach;
      count_contact(c, m);
    }
    self_in_contact_[slot] = touching;
    return d.distance;
  };
  double nearest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < robot_.num_self_pairs; ++i) {
    const ivpf::world::SelfDistance sd = ivpf::world::self_pair_distance(robot_, bodies, i);
    nearest = std::min(nearest, record(static_cast<std::size_t>(i), sd.a, sd.b, sd.result));
  }
  const int elements = ivpf::world::cell_elements(s_.cell);
  for (int e = 0; e < elements; ++e) {
    const int element = ivpf::world::cell_element(s_.cell, e);
    for (int b = 0; b < robot_.num_bodies; ++b) {
      if (!ivpf::world::cell_applies(robot_, s_.cell, element, b)) continue;
      const ivpf::geometry::DistanceResult d =
          ivpf::world::cell_distance(s_.cell, element, bodies.shape[static_cast<std::size_t>(b)]);
      const auto slot = static_cast<std::size_t>(robot_.num_self_pairs + e * robot_.num_bodies + b);
      nearest = std::min(nearest, record(slot, b, element, d));
    }
  }
  m.min_self_distance_m = std::min(m.min_self_distance_m, nearest);
}

void RunMetrics::add(double t, const JointVector& q_now, const JointVector& vel, const JointVector& qdot,
                     Sample extra) {
  kinematics::forward_kinematics(robot_, q_now, kin_);
  const Vec3 ee = kinematics::tool_pose(kin_).translation();
  const double dmin = arm_obstacle_proximity(s_, robot_, q_now, t, per_obstacle_);
  Metrics& m = result_.metrics;
  const double inf = std::numeric_limits<double>::infinity();
  const bool task = !s_.targets.empty();
  const Vec3 goal = task && leg_ >= 0 ? goal_position_at(s_.targets[static_cast<std::size_t>(leg_)], t)
                                      : s_.target.position;
  const double d0 = (goal - ee).norm();
  const double d1 = ia_ >= 0 ? per_obstacle_[static_cast<std::size_t>(ia_)].distance : inf;
  const double d2 = ib_ >= 0 ? per_obstacle_[static_cast<std::size_t>(ib_)].distance : inf;
  m.min_d1_m = std::min(m.min_d1_m, d1);
  m.min_d2_m = std::min(m.min_d2_m, d2);
  m.min_distance_m = std::min(m.min_distance_m, dmin);
  // Contacts: one per interval in which an obstacle touches the arm, taken at its first sample.
  for (std::size_t j = 0; j < per_obstacle_.size(); ++j) {
    const ObstacleProximity& p = per_obstacle_[j];
    const bool touching = p.distance <= 0.0;
    if (touching && !in_contact_[j]) {
      kinematics::point_jacobian(kin_, p.link, p.point_arm, jac_);
      Contact c;
      c.t = t;
      c.obstacle = s_.obstacles[j].name;
      c.link = p.link;
      c.obstacle_static = static_[j];
      c.approach_speed_m_s = p.normal.dot(jac_.topRows<3>() * vel);
      c.depth_m = -p.distance;
      if (c.obstacle_static) ++m.contacts_static;
      count_contact(c, m);
    }
    in_contact_[j] = touching;
  }
  add_self_contacts(t, vel);
  if (have_prev_) m.path_length_m += (ee - prev_ee_).norm();
  m.peak_joint_speed = std::max(m.peak_joint_speed, vel.cwiseAbs().maxCoeff());
  // Jerk from the second difference of the drives' velocity at the control rate.
  if (nvel_ >= 2) {
    const JointVector jerk = (vel - 2.0 * vel1_ + vel2_) / (dt_ * dt_);
    m.jerk_cost += jerk.squaredNorm() * dt_;
  }
  vel2_ = vel1_;
  vel1_ = vel;
  ++nvel_;
  prev_ee_ = ee;
  have_prev_ = true;
  m.final_d0_m = d0;
  if (task && leg_ >= 0) {
    LegMetrics& l = m.legs[static_cast<std::size_t>(leg_)];
    l.min_distance_m = std::min(l.min_distance_m, dmin);
    l.contacts = static_cast<int>(m.contacts.size()) - leg_contacts_;
  }
  if (!task && !m.arrived && d0 < s_.tolerance) {
    m.arrived = true;
    m.time_s = t;
  }
  if (keep_series_) {
    extra.t = t;
    extra.q = q_now;
    extra.qdot = qdot;
    extra.ee = ee;
    extra.d0 = d0;
    extra.d1 = d1;
    extra.d2 = d2;
    extra.d_min = dmin;
    extra.contact = dmin <= 0.0;
    result_.series.push_back(extra);
  }
}

}  // namespace sim::report
