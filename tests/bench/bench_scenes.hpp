// The benchmarks' scenes, one definition for bench_ivpf and bench_cycle: the arm at its home pose,
// a target ahead of it and 16 obstacles (2 of them thin boxes, the rest 4 cm spheres), slowly moving.
//
// - kTypical: spread over the workspace, a few near the arm;
// - kCrowded: every obstacle within 20 cm of the arm and none closer than kCrowdedClearance (a
//   scene the arm can be in: the ring of kInContact, each obstacle that is too close moved straight
//   away from the centre of the body it is closest to until it is clear);
// - kInContact: the ring as drawn, four obstacles inside the arm's bodies: the safety layer's worst
//   case (no command meets every damper, the evasion's bisections run; docs/safety.md).
//
// The clearing uses the model given, so the crowded scene stays a legal scene whatever the bodies.
#pragma once

#include <cmath>
#include <cstdlib>
#include <numbers>

#include "ivpf/controller.hpp"

namespace bench {

enum class Scene : int { kTypical = 0, kCrowded = 1, kInContact = 2 };

inline constexpr double kCrowdedClearance = 0.01;  // m

inline kinematics::JointVector home() {
  constexpr double kDeg = std::numbers::pi / 180.0;
  kinematics::JointVector q;
  q << 275 * kDeg, 167.5 * kDeg, 57 * kDeg, 240 * kDeg, 82.5 * kDeg, 75 * kDeg;
  return q;
}

inline ivpf::StepInput scene(const ivpf::Model& model, Scene which) {
  using ivpf::Vec3;
  namespace geo = ivpf::geometry;
  ivpf::StepInput in;
  in.q = home();
  in.target.position = Vec3(0.45, 0.0, 0.4);
  in.num_obstacles = 16;
  const bool ring = which != Scene::kTypical;
  for (int j = 0; j < 16; ++j) {
    ivpf::Obstacle& o = in.obstacles[static_cast<std::size_t>(j)];
    o.id = j;
    const double a = 0.39 * j;
    const Vec3 c = ring ? Vec3(0.3 + 0.18 * std::cos(a), -0.2 + 0.2 * std::sin(a), 0.35 + 0.015 * j)
                        : Vec3(0.55 * std::cos(a), 0.55 * std::sin(a), 0.15 + 0.04 * j);
    if (j == 4 || j == 11) {
      o.shape = geo::Box{c, Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(), Vec3(0.005, 0.12, 0.12)};
    } else {
      o.shape = geo::Sphere{c, 0.04};
    }
    o.velocity = Vec3(0.02 * (j % 3), -0.05, 0.01);
  }
  if (which != Scene::kCrowded) return in;
  ivpf::Data d;
  kinematics::forward_kinematics(model.robot, in.q, d.kin);
  ivpf::update_link_bodies(model, d);
  for (int j = 0; j < in.num_obstacles; ++j) {
    geo::Shape& s = in.obstacles[static_cast<std::size_t>(j)].shape;
    for (int step = 0; step < 200; ++step) {
      double closest = INFINITY;
      int body = -1;
      for (int b = 0; b < model.robot.num_bodies; ++b) {
        const double dist = geo::distance(d.arm.shape[static_cast<std::size_t>(b)], s).distance;
        if (dist < closest) {
          closest = dist;
          body = b;
        }
      }
      if (closest >= kCrowdedClearance) break;
      Vec3& c = std::holds_alternative<geo::Box>(s) ? std::get<geo::Box>(s).center : std::get<geo::Sphere>(s).center;
      const Vec3 away = c - d.arm.bound[static_cast<std::size_t>(body)].center;
      c += 0.002 * away.normalized();
      if (step == 199) std::abort();  // a scene the clearing cannot make legal: the benchmark is wrong
    }
  }
  return in;
}

}  // namespace bench
