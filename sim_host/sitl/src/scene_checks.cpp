// Scene checks before a run (see sim/sitl/scene_checks.hpp).
#include "sim/sitl/scene_checks.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <variant>

#include "ivpf/geometry/distance.hpp"
#include "ivpf/world/bodies.hpp"
#include "ivpf/world/self.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "sim/report/run_metrics.hpp"

namespace sim::sitl {

using report::obstacle_is_static;

std::vector<StartOverlap> start_overlaps(const Scenario& s, double margin_m) {
  const kinematics::Model robot = kinematics::j2n6s200(s.hand, s.fingers);
  const ivpf::world::ArmBodies arm = ivpf::world::bodies_at(robot, s.start_q);
  std::vector<StartOverlap> out;
  for (const ScenarioObstacle& o : s.obstacles) {
    const ivpf::geometry::Shape shape = obstacle_shape_at(o, 0.0);
    for (int b = 0; b < robot.num_bodies; ++b) {
      const auto ub = static_cast<std::size_t>(b);
      const double d = ivpf::geometry::distance(arm.shape[ub], shape).distance;
      if (d <= margin_m) {
        out.push_back(StartOverlap{o.name, robot.bodies[ub].link, robot.bodies[ub].name, d});
      }
    }
  }
  return out;
}

std::vector<int> fixed_bodies(const kinematics::Model& robot) {
  const ivpf::world::ArmBodies at_zero = ivpf::world::bodies_at(robot, kinematics::JointVector::Zero());
  std::vector<int> out;
  for (int b = 0; b < robot.num_bodies; ++b) {
    const auto ub = static_cast<std::size_t>(b);
    bool fixed = true;
    for (int j = 0; j < robot.bodies[ub].link && fixed; ++j) {
      // Two turns of joint j (not multiples of each other's symmetry): any body off the axis moves.
      for (const double turn : {0.7, 2.1}) {
        kinematics::JointVector q = kinematics::JointVector::Zero();
        q[j] = turn;
        const ivpf::world::ArmBodies turned = ivpf::world::bodies_at(robot, q);
        // The same shape: zero distance both ways is not enough (overlapping shapes), so compare
        // the defining points of the capsule (the only fixed kind a model uses) to 1e-9 m.
        const auto* a = std::get_if<ivpf::geometry::Capsule>(&at_zero.shape[ub]);
        const auto* c = std::get_if<ivpf::geometry::Capsule>(&turned.shape[ub]);
        if (a == nullptr || c == nullptr || (a->a - c->a).norm() > 1e-9 || (a->b - c->b).norm() > 1e-9) {
          fixed = false;
          break;
        }
      }
    }
    if (fixed) out.push_back(b);
  }
  return out;
}

namespace {

using BodyMask = std::array<bool, kinematics::kMaxBodies>;

BodyMask fixed_mask(const kinematics::Model& robot) {
  BodyMask mask{};
  for (const int b : fixed_bodies(robot)) mask[static_cast<std::size_t>(b)] = true;
  return mask;
}

// fixed_bodies of the model with each hand, computed once (the sweep asks for every scene it
// draws), as masks: the cache holds nothing on the heap.
const BodyMask& fixed_bodies_with(kinematics::HandModel hand) {
  using kinematics::HandModel;
  static const std::array<BodyMask, 2> fixed = {fixed_mask(kinematics::j2n6s200(HandModel::kFine)),
                                                fixed_mask(kinematics::j2n6s200(HandModel::kCoarse))};
  return fixed[hand == HandModel::kFine ? 0 : 1];
}

}  // namespace

bool mover_hits_fixed_body(const Scenario& s, double margin_m, double step_s, std::string& why) {
  const kinematics::Model robot = kinematics::j2n6s200(s.hand, s.fingers);
  const BodyMask& fixed = fixed_bodies_with(s.hand);
  if (std::none_of(fixed.begin(), fixed.end(), [](bool f) { return f; })) return false;
  const ivpf::world::ArmBodies arm = ivpf::world::bodies_at(robot, s.start_q);  // fixed bodies: any q will do
  const int steps = static_cast<int>(std::ceil(s.duration / step_s));
  for (const ScenarioObstacle& o : s.obstacles) {
    if (obstacle_is_static(o)) continue;
    for (int k = 0; k <= steps; ++k) {
      const double t = std::min(s.duration, k * step_s);
      const ivpf::geometry::Shape shape = obstacle_shape_at(o, t);
      for (int b = 0; b < robot.num_bodies; ++b) {
        const auto ub = static_cast<std::size_t>(b);
        if (!fixed[ub]) continue;
        const double d = ivpf::geometry::distance(arm.shape[ub], shape).distance;
        if (d <= margin_m) {
          char buf[200];
          std::snprintf(buf, sizeof buf, "obstacle '%s' passes within %.3f m of the fixed %s (link %d) at t = %.2f s",
                        o.name.c_str(), margin_m, robot.bodies[ub].name, robot.bodies[ub].link, t);
          why = buf;
          return true;
        }
      }
    }
  }
  return false;
}

hal::Result<> check_start(const Scenario& s) {
  const kinematics::Model robot = kinematics::j2n6s200(s.hand, s.fingers);
  const ivpf::world::SelfDistance self =
      ivpf::world::nearest_self(robot, s.cell, ivpf::world::bodies_at(robot, s.start_q));
  if (self.result.distance <= 0.0) {
    char buf[256];
    const std::string with =
        self.b >= 0 ? std::string("itself: ") + robot.bodies[static_cast<std::size_t>(self.a)].name + " / " +
                          robot.bodies[static_cast<std::size_t>(self.b)].name
        : ivpf::world::is_zone(self.b)
            ? std::string("the keep-out zone '") + ivpf::world::cell_element_name(s.cell, self.b) + "': " +
                  robot.bodies[static_cast<std::size_t>(self.a)].name
        : ivpf::world::is_cell_shape(self.b)
            ? std::string("the cell's '") + ivpf::world::cell_element_name(s.cell, self.b) + "': " +
                  robot.bodies[static_cast<std::size_t>(self.a)].name
            : std::string("the mounting plane: ") + robot.bodies[static_cast<std::size_t>(self.a)].name;
    std::snprintf(buf, sizeof buf, "the start pose is in contact with %s (link %d) at distance %.4f m; change robot.start",
                  with.c_str(), robot.bodies[static_cast<std::size_t>(self.a)].link, self.result.distance);
    return hal::Error{s.file, "", buf};
  }
  const std::vector<StartOverlap> bad = start_overlaps(s, 0.0);
  if (bad.empty()) {
    return {};
  }
  const StartOverlap& f = bad.front();
  char buf[256];
  std::snprintf(buf, sizeof buf, "obstacle '%s' overlaps link %d (%s) at the start: distance %.4f m",
                f.obstacle.c_str(), f.link, f.body.c_str(), f.distance_m);
  hal::Error error{s.file, "", buf};
  if (bad.size() > 1) {
    error.reason += " (and " + std::to_string(bad.size() - 1) + " more obstacle-link pair" +
                    (bad.size() > 2 ? "s" : "") + ")";
  }
  error.reason += "; move the obstacle or change robot.start";
  return error;
}

double arm_reach_m(const kinematics::Model& robot) {
  kinematics::Data kin;
  kinematics::forward_kinematics(robot, kinematics::JointVector::Zero(), kin);
  // Consecutive frame origins are a fixed distance apart whatever q is (sqrt(a^2 + d^2)).
  double reach = 0.0;
  for (int f = 1; f < kinematics::kDof; ++f) {
    reach += (kin.frames[static_cast<std::size_t>(f + 1)].translation() -
              kin.frames[static_cast<std::size_t>(f)].translation())
                 .norm();
  }
  return reach + robot.tool.translation().norm();
}

double target_distance_from_shoulder(const Scenario& s) {
  const kinematics::Model robot = kinematics::j2n6s200(s.hand, s.fingers);
  kinematics::Data kin;
  kinematics::forward_kinematics(robot, s.start_q, kin);
  return (s.target.position - kin.frames[1].translation()).norm();
}

std::vector<std::string> obstacles_containing_target(const Scenario& s) {
  std::vector<std::string> out;
  const ivpf::geometry::Shape point = ivpf::geometry::Sphere{s.target.position, 0.0};
  for (const ScenarioObstacle& o : s.obstacles) {
    if (ivpf::geometry::distance(point, obstacle_shape_at(o, 0.0)).distance <= 0.0) {
      out.push_back(o.name);
    }
  }
  return out;
}

std::vector<std::string> target_warnings(const Scenario& s) {
  std::vector<std::string> out;
  const double reach = arm_reach_m(kinematics::j2n6s200(s.hand, s.fingers));
  const double d = target_distance_from_shoulder(s);
  char buf[256];
  if (d > reach) {
    std::snprintf(buf, sizeof buf,
                  "target (%.3f, %.3f, %.3f) is out of the arm's reach: %.3f m from the shoulder, "
                  "the arm reaches %.3f m",
                  s.target.position.x(), s.target.position.y(), s.target.position.z(), d, reach);
    out.emplace_back(buf);
  }
  for (const std::string& name : obstacles_containing_target(s)) {
    std::snprintf(buf, sizeof buf, "target (%.3f, %.3f, %.3f) is inside obstacle '%s' at t = 0",
                  s.target.position.x(), s.target.position.y(), s.target.position.z(), name.c_str());
    out.emplace_back(buf);
  }
  return out;
}

}  // namespace sim::sitl
