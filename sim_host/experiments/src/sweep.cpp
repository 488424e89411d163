// Randomized sweep scenes (see sim/experiments/sweep.hpp).
#include "sim/experiments/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "hal/base/enum_names.hpp"
#include "hal/base/splitmix.hpp"
#include "ivpf/geometry/distance.hpp"
#include "ivpf/parameters.hpp"
#include "ivpf/world/goal_check.hpp"
#include "ivpf/world/self.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "sim/baselines/rrt_planner.hpp"
#include "sim/scenario_writer.hpp"
#include "sim/sitl/scene_checks.hpp"

namespace sim::experiments {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// The scenes' draws: hal's portable generator (the same numbers on every platform and standard
// library, unlike std::uniform_real_distribution) and what the scenes draw from it.
class Rng : public hal::SplitMix64 {
 public:
  using SplitMix64::SplitMix64;
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  Vec3 unit_vector() {
    const double z = uniform(-1.0, 1.0);
    const double phi = uniform(0.0, 2.0 * kPi);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return Vec3(r * std::cos(phi), r * std::sin(phi), z);
  }
  // A uniformly random rotation (Shoemake), as the scenario reader will read it back.
  Quat rotation() {
    const double u1 = uniform(0.0, 1.0);
    const double u2 = uniform(0.0, 2.0 * kPi);
    const double u3 = uniform(0.0, 2.0 * kPi);
    const double a = std::sqrt(1.0 - u1);
    const double b = std::sqrt(u1);
    return canonical_orientation(Quat(a * std::cos(u2), a * std::sin(u2), b * std::cos(u3), b * std::sin(u3)));
  }
};

kinematics::JointVector home() {
  kinematics::JointVector q;
  q << 275 * kDeg, 167.5 * kDeg, 57 * kDeg, 240 * kDeg, 82.5 * kDeg, 75 * kDeg;
  return q;
}

std::string letter_name(int k) { return std::string(1, static_cast<char>('A' + k)); }

// An obstacle of `type` centred at c, its size and orientation still to set.
ScenarioObstacle obstacle(const std::string& name, int id, hal::ObstacleShape type, const Vec3& c) {
  ScenarioObstacle o;
  o.name = name;
  o.id = id;
  o.type = type;
  o.position = c;
  return o;
}

ScenarioObstacle sphere(const std::string& name, int id, const Vec3& c, double r) {
  ScenarioObstacle o = obstacle(name, id, hal::ObstacleShape::kSphere, c);
  o.radius = r;
  return o;
}

ScenarioObstacle box(const std::string& name, int id, const Vec3& c, const Vec3& size, const Quat& q) {
  ScenarioObstacle o = obstacle(name, id, hal::ObstacleShape::kBox, c);
  o.size = size;
  o.orientation = canonical_orientation(q);
  return o;
}

ScenarioObstacle capsule(const std::string& name, int id, const Vec3& c, double r, double half_length,
                         const Quat& q) {
  ScenarioObstacle o = obstacle(name, id, hal::ObstacleShape::kCapsule, c);
  o.radius = r;
  o.half_length = half_length;
  o.orientation = canonical_orientation(q);
  return o;
}

// A unit vector perpendicular to d.
Vec3 perpendicular(const Vec3& d) {
  const Vec3 a = std::abs(d.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return d.cross(a).normalized();
}

// The thin wall of the wall families: 1 cm thick, `side` square, centred at c, facing along d.
ScenarioObstacle wall(const Vec3& c, const Vec3& d, double side) {
  return box("wall", 1, c, Vec3(0.01, side, side), Quat::FromTwoVectors(Vec3::UnitX(), d));
}

// A point on the straight way from p to the target, a fraction u of the way along.
Vec3 along(const Vec3& p, const Vec3& target, double u) { return p + u * (target - p); }

// Moves `o` from where it is at `velocity` through the point it reaches at t_aim, and stops it 1 m
// past that point (two waypoints; held after the last): an obstacle that has passed the arm stays
// in the sensor's workspace instead of flying on for metres (the firmware refuses obstacle
// centres beyond its workspace radius, 3 m).
void pass_through(ScenarioObstacle& o, const Vec3& velocity, double t_aim) {
  const double speed = velocity.norm();
  const double t_end = t_aim + 1.0 / speed;
  o.waypoints = {Waypoint{0.0, o.position}, Waypoint{t_end, o.position + t_end * velocity}};
  o.velocity = Vec3::Zero();
}

// An obstacle of a random kind (sphere, capsule or box) of about `scale` across, moving through
// `aim` at time t_hit with speed `speed` from a random direction.
ScenarioObstacle mover(Rng& rng, const std::string& name, int id, const Vec3& aim, double speed, double t_hit,
                       int kind) {
  const Vec3 dir = rng.unit_vector();
  const Vec3 start = aim + speed * t_hit * dir;
  ScenarioObstacle o;
  if (kind == 0) {
    o = sphere(name, id, start, rng.uniform(0.04, 0.08));
  } else if (kind == 1) {
    o = capsule(name, id, start, rng.uniform(0.03, 0.06), rng.uniform(0.05, 0.15), rng.rotation());
  } else {
    o = box(name, id, start, Vec3(rng.uniform(0.05, 0.15), rng.uniform(0.05, 0.15), rng.uniform(0.05, 0.15)),
            rng.rotation());
  }
  pass_through(o, -speed * dir, t_hit);
  return o;
}

// Draw `attempt` of scene `index`.
Scenario draw(unsigned seed, int index, int attempt, SweepFamily family) {
  const std::uint64_t key = (std::uint64_t{seed} << 32U) | std::uint64_t{static_cast<std::uint32_t>(index)};
  // Draw 0 uses the former generator's seed of (seed, index); draw k mixes k in.
  Rng rng(key ^ std::uint64_t{0x5EED} ^ (std::uint64_t{static_cast<std::uint32_t>(attempt)} * 0xD1B54A32D192ED03ULL));
  Scenario s;
  s.name = std::string("sweep_") + std::to_string(index) + "_" + to_string(family);
  s.description = std::string("sweep scene ") + std::to_string(index) + " (seed " + std::to_string(seed) +
                  ", family " + to_string(family) + ", draw " + std::to_string(attempt + 1) + ")";
  s.start_q = home();
  s.hand = kinematics::HandModel::kFine;
  s.params = ivpf::tuned();
  s.vpf_params = ivpf::vpf_baseline();
  s.duration = 20.0;  // movers can hold the arm back for seconds: arrivals after 10 s are arrivals (docs/results.md)
  s.tolerance = 0.01;
  s.rrt_time = 0.3;
  s.rrt_seed = seed == 0 ? 1U : seed;
  const kinematics::Model robot = kinematics::j2n6s200(s.hand, s.fingers);
  kinematics::Data kin;
  if (family == SweepFamily::kFoldedStart) {
    // Folded: joint 2 and 3 bent back towards the base, the wrist anywhere, until the tool is
    // within 30 cm of the base's axis (sweep_scene_valid refuses a start touching itself).
    for (int tries = 0; tries < 200; ++tries) {
      for (int i : {0, 3, 4, 5}) s.start_q[i] = rng.uniform(0.0, 2.0 * kPi);
      for (int i : {1, 2}) {
        const auto& lim = robot.limits[static_cast<std::size_t>(i)];
        s.start_q[i] = rng.uniform(lim.lower + 0.1, lim.upper - 0.1);
      }
      kinematics::forward_kinematics(robot, s.start_q, kin);
      const Vec3 p = kinematics::tool_pose(kin).translation();
      if (std::hypot(p.x(), p.y()) < 0.30 && p.z() > 0.1) break;
    }
  }
  if (family == SweepFamily::kRandomStart) {
    // Joints 1, 4, 5, 6 anywhere; joints 2 and 3 within 60 degrees of home, inside their limits.
    for (int i : {0, 3, 4, 5}) {
      s.start_q[i] = rng.uniform(0.0, 2.0 * kPi);
    }
    for (int i : {1, 2}) {
      const auto& lim = robot.limits[static_cast<std::size_t>(i)];
      s.start_q[i] = std::clamp(s.start_q[i] + rng.uniform(-60.0, 60.0) * kDeg, lim.lower + 0.1, lim.upper - 0.1);
    }
  }
  kinematics::forward_kinematics(robot, s.start_q, kin);
  const Vec3 ee = kinematics::tool_pose(kin).translation();
  // Target: in front of the arm, 0.35-0.65 m out, within +-40 deg, 0.2-0.6 m high.
  const double reach = rng.uniform(0.35, 0.65);
  const double bearing = rng.uniform(-0.7, 0.7);
  s.target.position = Vec3(reach * std::cos(bearing), reach * std::sin(bearing), rng.uniform(0.2, 0.6));
  const Vec3 target = s.target.position;
  const Vec3 d = (target - ee).normalized();
  switch (family) {
    case SweepFamily::kApproachingSphere: {
      // Aimed at a point on the arm's way (between the tool and the target), arriving there in
      // 1-3 s, from a random direction; starts at least 0.25 m from that point.
      const Vec3 aim = along(ee, target, rng.uniform(0.2, 0.8));
      const double speed = rng.uniform(0.05, 0.3);
      const double t_hit = rng.uniform(1.0, 3.0);
      const Vec3 dir = rng.unit_vector();
      const double dist = std::max(0.25, speed * t_hit);
      ScenarioObstacle o = sphere("A", 1, aim + dist * dir, rng.uniform(0.06, 0.10));
      pass_through(o, -speed * dir, dist / speed);
      s.obstacles.push_back(o);
      break;
    }
    case SweepFamily::kWall:
      // 20-36 cm square, across the line tool -> target at 40-70 % of the way.
      s.obstacles.push_back(wall(along(ee, target, rng.uniform(0.4, 0.7)), d, rng.uniform(0.20, 0.36)));
      break;
    case SweepFamily::kClutter: {
      const int n = rng.integer(3, 8);
      for (int k = 0; k < n; ++k) {
        // Around the straight line tool -> target, kept away from the start tool point and from
        // the target (an obstacle on the target makes the scene impossible, not hard).
        for (int tries = 0; tries < 50; ++tries) {
          const Vec3 c = along(ee, target, rng.uniform(0.1, 0.9)) + rng.uniform(0.05, 0.25) * rng.unit_vector();
          const double r = rng.uniform(0.04, 0.08);
          if ((c - ee).norm() > r + 0.12 && (c - target).norm() > r + 0.12 && c.z() - r > 0.02) {
            s.obstacles.push_back(sphere(letter_name(k), k + 1, c, r));
            break;
          }
        }
      }
      break;
    }
    case SweepFamily::kWallBehind: {
      // The wall at 35-55 % of the way; behind it (towards the target), 8-20 cm past the wall
      // and 10-22 cm off the line, 1-2 spheres or boxes where the arm goes round the wall.
      const double u = rng.uniform(0.35, 0.55);
      const Vec3 c = along(ee, target, u);
      const double side = rng.uniform(0.20, 0.32);
      s.obstacles.push_back(wall(c, d, side));
      const int n = rng.integer(1, 2);
      const Vec3 e1 = perpendicular(d);
      const Vec3 e2 = d.cross(e1);
      for (int k = 0; k < n; ++k) {
        const double phi = rng.uniform(0.0, 2.0 * kPi);
        const Vec3 p = c + rng.uniform(0.08, 0.20) * d +
                       rng.uniform(0.10, 0.22) * (std::cos(phi) * e1 + std::sin(phi) * e2);
        if (rng.integer(0, 1) == 0) {
          s.obstacles.push_back(sphere(letter_name(k), k + 2, p, rng.uniform(0.04, 0.07)));
        } else {
          const double a = rng.uniform(0.06, 0.12);
          s.obstacles.push_back(box(letter_name(k), k + 2, p, Vec3(a, a, a), rng.rotation()));
        }
      }
      break;
    }
    case SweepFamily::kBetween: {
      // 2-4 obstacles around the target, in the plane across the approach direction, their
      // surfaces 6-10 cm from the target.
      const int n = rng.integer(2, 4);
      const Vec3 e1 = perpendicular(d);
      const Vec3 e2 = d.cross(e1);
      const double phi0 = rng.uniform(0.0, 2.0 * kPi);
      for (int k = 0; k < n; ++k) {
        const double phi = phi0 + 2.0 * kPi * k / n + rng.uniform(-0.3, 0.3);
        const Vec3 dir = std::cos(phi) * e1 + std::sin(phi) * e2;
        const double gap = rng.uniform(0.06, 0.10);
        if (rng.integer(0, 1) == 0) {
          const double r = rng.uniform(0.04, 0.08);
          s.obstacles.push_back(sphere(letter_name(k), k + 1, target + (gap + r) * dir, r));
        } else {
          // A cube with a face towards the target.
          const double a = rng.uniform(0.06, 0.12);
          s.obstacles.push_back(box(letter_name(k), k + 1, target + (gap + 0.5 * a) * dir, Vec3(a, a, a),
                                    Quat::FromTwoVectors(Vec3::UnitX(), dir)));
        }
      }
      break;
    }
    case SweepFamily::kRotatedBoxes: {
      const int n = rng.integer(2, 4);
      for (int k = 0; k < n; ++k) {
        const Vec3 c = along(ee, target, rng.uniform(0.2, 0.8)) + rng.uniform(0.05, 0.20) * rng.unit_vector();
        const Vec3 size(rng.uniform(0.04, 0.20), rng.uniform(0.04, 0.20), rng.uniform(0.04, 0.20));
        s.obstacles.push_back(box(letter_name(k), k + 1, c, size, rng.rotation()));
      }
      break;
    }
    case SweepFamily::kMovingBoxCapsule: {
      const Vec3 aim = along(ee, target, rng.uniform(0.3, 0.8));
      const double speed = rng.uniform(0.05, 0.29);
      const double t_hit = rng.uniform(1.0, 4.0);
      s.obstacles.push_back(mover(rng, "A", 1, aim, speed, t_hit, rng.integer(1, 2)));
      break;
    }
    case SweepFamily::kSeveralMovers: {
      const int n = rng.integer(2, 4);
      for (int k = 0; k < n; ++k) {
        const Vec3 aim = along(ee, target, rng.uniform(0.2, 0.9));
        const double speed = rng.uniform(0.05, 0.29);
        const double t_hit = rng.uniform(1.0, 5.0);
        s.obstacles.push_back(mover(rng, letter_name(k), k + 1, aim, speed, t_hit, rng.integer(0, 2)));
      }
      break;
    }
    case SweepFamily::kFastObstacle: {
      // The JACO2's tool moves at most about 0.4 m/s (36-48 deg/s joints); this sphere crosses
      // the way at 0.6-1.2 m/s, reaching its aim point after 0.8-2.5 s.
      const Vec3 aim = along(ee, target, rng.uniform(0.2, 0.8));
      const double speed = rng.uniform(0.6, 1.2);
      const double t_hit = rng.uniform(0.8, 2.5);
      s.obstacles.push_back(mover(rng, "A", 1, aim, speed, t_hit, 0));
      break;
    }
    case SweepFamily::kTableTarget: {
      // The table the arm stands on is the cell's mounting plane (z = 0, on in every scene). The
      // target is 4-12 cm above it; 0-2 blocks stand on the table 10-20 cm from the target.
      s.target.position.z() = rng.uniform(0.04, 0.12);
      const int n = rng.integer(0, 2);
      for (int k = 0; k < n; ++k) {
        const double a = rng.uniform(0.04, 0.10);
        const double phi = rng.uniform(0.0, 2.0 * kPi);
        const double r = rng.uniform(0.10, 0.20);
        const Vec3 c(s.target.position.x() + r * std::cos(phi), s.target.position.y() + r * std::sin(phi), 0.5 * a);
        s.obstacles.push_back(box(letter_name(k), k + 2, c, Vec3(a, a, a),
                                  Quat(Eigen::AngleAxisd(rng.uniform(0.0, kPi), Vec3::UnitZ()))));
      }
      break;
    }
    case SweepFamily::kPickPlace: {
      // A pick-and-place task on the table (the mounting plane): 2-4 blocks 4-10 cm on it, 2-4
      // goals 8-25 cm above it in front of the arm (0.2 s dwell at each), then home (the start's
      // tool point).
      s.duration = 40.0;
      const int blocks = rng.integer(2, 4);
      for (int k = 0; k < blocks; ++k) {
        const double a = rng.uniform(0.04, 0.10);
        const double r = rng.uniform(0.30, 0.65);
        const double phi = rng.uniform(-0.8, 0.8);
        s.obstacles.push_back(box(letter_name(k), k + 1, Vec3(r * std::cos(phi), r * std::sin(phi), 0.5 * a),
                                  Vec3(a, a, a), Quat(Eigen::AngleAxisd(rng.uniform(0.0, kPi), Vec3::UnitZ()))));
      }
      const int goals = rng.integer(2, 4);
      for (int k = 0; k < goals; ++k) {
        ScenarioGoal g;
        const double r = rng.uniform(0.35, 0.60);
        const double phi = rng.uniform(-0.7, 0.7);
        g.target.position = Vec3(r * std::cos(phi), r * std::sin(phi), rng.uniform(0.08, 0.25));
        g.dwell_s = 0.2;
        s.targets.push_back(g);
      }
      ScenarioGoal home_goal;
      home_goal.target.position = ee;
      s.targets.push_back(home_goal);
      s.target = s.targets.front().target;
      break;
    }
    case SweepFamily::kFollow: {
      // A goal that moves (a conveyor, a hand-guided target): from the drawn target along a random
      // direction at 2-10 cm/s for 2-4 s, then held; 0-2 static spheres 12-25 cm off its line.
      ScenarioGoal g;
      const Vec3 dir = rng.unit_vector();
      const double speed = rng.uniform(0.02, 0.10);
      const double t_end = rng.uniform(2.0, 4.0);
      g.waypoints = {Waypoint{0.0, target}, Waypoint{t_end, target + speed * t_end * dir}};
      g.target.position = target;
      s.targets.push_back(g);
      const int n = rng.integer(0, 2);
      for (int k = 0; k < n; ++k) {
        const Vec3 mid = target + rng.uniform(0.0, 1.0) * speed * t_end * dir;
        const Vec3 off = perpendicular(dir);
        const Vec3 c = mid + rng.uniform(0.12, 0.25) * (Eigen::AngleAxisd(rng.uniform(0.0, 2.0 * kPi), dir) * off);
        s.obstacles.push_back(sphere(letter_name(k), k + 1, c, rng.uniform(0.04, 0.06)));
      }
      break;
    }
    case SweepFamily::kNearBase: {
      const double r = rng.uniform(0.12, 0.30);
      const double phi = rng.uniform(-kPi, kPi);
      s.target.position = Vec3(r * std::cos(phi), r * std::sin(phi), rng.uniform(0.02, 0.25));
      break;
    }
    case SweepFamily::kLowTarget: {
      const double r = rng.uniform(0.35, 0.65);
      const double phi = rng.uniform(-0.5 * kPi, 0.5 * kPi);
      s.target.position = Vec3(r * std::cos(phi), r * std::sin(phi), rng.uniform(0.02, 0.08));
      break;
    }
    case SweepFamily::kBehindBase: {
      const double r = rng.uniform(0.30, 0.60);
      const double phi = kPi + rng.uniform(-50.0, 50.0) * kDeg;
      s.target.position = Vec3(r * std::cos(phi), r * std::sin(phi), rng.uniform(0.10, 0.50));
      break;
    }
    case SweepFamily::kFoldedStart:
      break;  // the start above, the target of every family
    case SweepFamily::kCellShapes: {
      // A wall (cell shape) across the straight way, a post beside it and a keep-out zone on the
      // other side of the way; nothing sensed.
      const Vec3 mid = along(ee, target, rng.uniform(0.35, 0.65));
      const Vec3 side = d.cross(Vec3::UnitZ()).normalized();
      ivpf::world::Cell& cell = s.cell;
      cell.num_shapes = 2;
      ivpf::world::set_name(cell.shapes[0].name, "wall");
      const double yaw = std::atan2(d.y(), d.x());
      cell.shapes[0].shape = ivpf::geometry::Box{mid, Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix(),
                                                 Vec3(0.01, rng.uniform(0.06, 0.12), rng.uniform(0.06, 0.12))};
      ivpf::world::set_name(cell.shapes[1].name, "post");
      const Vec3 foot = mid + rng.uniform(0.15, 0.25) * side;
      cell.shapes[1].shape = ivpf::geometry::Capsule{Vec3(foot.x(), foot.y(), 0.0), Vec3(foot.x(), foot.y(), rng.uniform(0.3, 0.7)),
                                                     rng.uniform(0.02, 0.05)};
      cell.num_zones = 1;
      ivpf::world::set_name(cell.zones[0].name, "keep out");
      const Vec3 zc = mid - rng.uniform(0.18, 0.28) * side;
      cell.zones[0].box = ivpf::geometry::Box{zc, Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix(),
                                              Vec3(rng.uniform(0.05, 0.12), rng.uniform(0.05, 0.1), rng.uniform(0.1, 0.3))};
      cell.zones[0].tool_only = rng.integer(0, 1) == 1;
      break;
    }
    case SweepFamily::kRandomStart: {
      const int n = rng.integer(1, 3);
      for (int k = 0; k < n; ++k) {
        const Vec3 c = along(ee, target, rng.uniform(0.25, 0.75)) + rng.uniform(0.0, 0.15) * rng.unit_vector();
        if (rng.integer(0, 1) == 0) {
          s.obstacles.push_back(sphere(letter_name(k), k + 1, c, rng.uniform(0.04, 0.08)));
        } else {
          s.obstacles.push_back(
              box(letter_name(k), k + 1, c,
                  Vec3(rng.uniform(0.04, 0.15), rng.uniform(0.04, 0.15), rng.uniform(0.04, 0.15)), rng.rotation()));
        }
      }
      break;
    }
  }
  if (!s.obstacles.empty()) {
    s.obstacle_a = s.obstacles[0].name;
  }
  if (s.obstacles.size() > 1) {
    s.obstacle_b = s.obstacles[1].name;
  }
  return s;
}

}  // namespace

namespace {
constexpr hal::EnumNames<SweepFamily::kCellShapes> kFamilyNames{
    "approaching_sphere", "wall",          "clutter",      "wall_behind",        "between",       "rotated_boxes",
    "moving_box_capsule", "several_movers", "fast_obstacle", "table_target", "random_start", "pick_place",
    "follow",             "near_base",     "low_target",   "behind_base",        "folded_start",  "cell_shapes"};
static_assert(decltype(kFamilyNames)::kCount == kSweepAllFamilies);
constexpr hal::EnumNames<SweepSuite::kArm> kSuiteNames{"standard", "arm"};
}  // namespace

const char* to_string(SweepFamily f) noexcept { return kFamilyNames.name(f, "unknown"); }

const char* to_string(SweepSuite s) noexcept { return kSuiteNames.name(s, "unknown"); }

bool parse_sweep_suite(const std::string& s, SweepSuite& out) noexcept { return kSuiteNames.parse(s, out); }

bool parse_sweep_family(const std::string& s, SweepFamily& out) noexcept { return kFamilyNames.parse(s, out); }

bool sweep_family_moving(SweepFamily f) noexcept {
  return f == SweepFamily::kApproachingSphere || f == SweepFamily::kMovingBoxCapsule ||
         f == SweepFamily::kSeveralMovers || f == SweepFamily::kFastObstacle;
}  // (follow's goal moves, its obstacles do not)

SweepFamily sweep_family(int index) noexcept {
  return static_cast<SweepFamily>(((index % kSweepFamilies) + kSweepFamilies) % kSweepFamilies);
}

std::vector<SweepFamily> sweep_suite_families(SweepSuite s) {
  if (s == SweepSuite::kArm) {
    return {SweepFamily::kNearBase, SweepFamily::kLowTarget, SweepFamily::kBehindBase, SweepFamily::kFoldedStart,
            SweepFamily::kCellShapes};
  }
  return {};
}

bool sweep_scene_valid(const Scenario& s, std::string& why) {
  const kinematics::Model robot = kinematics::j2n6s200(s.hand, s.fingers);
  if (!kinematics::within_limits(robot, s.start_q, 0.05)) {
    why = "start pose within 0.05 rad of a joint limit";
    return false;
  }
  kinematics::Data kin;
  kinematics::forward_kinematics(robot, s.start_q, kin);
  for (int f = 2; f <= kinematics::kToolFrame; ++f) {
    if (kin.frames[static_cast<std::size_t>(f)].translation().z() < 0.08) {
      why = "start pose reaches below the table";
      return false;
    }
  }
  if ((kinematics::tool_pose(kin).translation() - s.target.position).norm() < 0.15) {
    why = "start within 15 cm of the target";
    return false;
  }
  const std::vector<sitl::StartOverlap> near = sitl::start_overlaps(s, kSweepStartClearance);
  if (!near.empty()) {
    why = "obstacle '" + near.front().obstacle + "' within " + std::to_string(kSweepStartClearance) +
          " m of link " + std::to_string(near.front().link) + " at the start";
    return false;
  }
  // A start pose touching (or nearly) itself or the cell (mounting plane, shapes, zones).
  const ivpf::world::SelfDistance self =
      ivpf::world::nearest_self(robot, s.cell, ivpf::world::bodies_at(robot, s.start_q));
  if (self.result.distance < kSweepStartClearance) {
    why = "start pose within " + std::to_string(kSweepStartClearance) + " m of itself or the cell";
    return false;
  }
  // A mover that runs into a part of the arm no joint can move (the base): no motion
  // avoids it, so the scene tests nothing but the generator (docs/results.md).
  if (sitl::mover_hits_fixed_body(s, 0.0, sitl::kMoverSampleStep, why)) return false;
  const ivpf::geometry::Shape point = ivpf::geometry::Sphere{s.target.position, 0.0};
  for (const ScenarioObstacle& o : s.obstacles) {
    if (ivpf::geometry::distance(point, obstacle_shape_at(o, 0.0)).distance < kSweepTargetClearance) {
      why = "target inside or within " + std::to_string(kSweepTargetClearance) + " m of obstacle '" + o.name + "'";
      return false;
    }
  }
  if (sitl::target_distance_from_shoulder(s) > sitl::arm_reach_m(robot)) {
    why = "target out of reach";
    return false;
  }
  // A task: every later goal (a moving one along its path, every 0.25 s) passes the goal checks
  // against the obstacles at t = 0, at least kSweepTargetClearance from each.
  std::vector<ivpf::geometry::Shape> shapes;
  for (const ScenarioObstacle& o : s.obstacles) shapes.push_back(obstacle_shape_at(o, 0.0));
  for (std::size_t i = 0; i < s.targets.size(); ++i) {
    const ScenarioGoal& g = s.targets[i];
    const double t_end = g.waypoints.empty() ? 0.0 : g.waypoints.back().t;
    for (double t = 0.0; t <= t_end + 1e-9; t += 0.25) {
      ivpf::world::GoalPose pose;
      pose.position = goal_position_at(g, t);
      pose.orientation = g.target.orientation;
      pose.has_orientation = g.target.has_orientation;
      pose.tolerance = std::max(g.tolerance, kSweepTargetClearance);
      const ivpf::world::GoalCheck c = ivpf::world::check_goal(robot, s.start_q, pose, ivpf::world::GoalScene{shapes, {}});
      if (!c.accepted()) {
        why = "targets[" + std::to_string(i) + "]: " + ivpf::world::to_string(c.rejection);
        return false;
      }
      if (pose.position.z() < 0.05) {
        why = "targets[" + std::to_string(i) + "]: within 5 cm of the table";
        return false;
      }
    }
  }
  kinematics::JointVector goal;
  double error_m = 0.0;
  // Few IK seeds first (most targets are found from the start pose or the next two), more
  // only when those fail.
  const bool found = (baselines::solve_goal_ik(s, 3, goal, error_m).ok() && error_m <= 0.5 * s.tolerance) ||
                     (baselines::solve_goal_ik(s, 16, goal, error_m).ok() && error_m <= 0.5 * s.tolerance);
  if (!found) {
    why = "no collision-free goal configuration";
    return false;
  }
  return true;
}

SweepScene make_sweep_scene(unsigned seed, int index) { return make_sweep_scene(seed, index, sweep_family(index)); }

SweepScene make_sweep_scene(unsigned seed, int index, SweepFamily family) {
  SweepScene out;
  out.family = family;
  for (int attempt = 0; attempt < kSweepMaxAttempts; ++attempt) {
    out.scenario = draw(seed, index, attempt, out.family);
    out.attempts = attempt + 1;
    std::string why;
    if (sweep_scene_valid(out.scenario, why)) {
      out.valid = true;
      out.invalid_reason.clear();
      return out;
    }
    out.valid = false;
    out.invalid_reason = why;
  }
  return out;
}

Scenario make_sweep_scenario(unsigned seed, int index) { return make_sweep_scene(seed, index).scenario; }

Distribution distribution(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
               values.end());
  Distribution d;
  d.count = static_cast<int>(values.size());
  if (values.empty()) {
    return d;
  }
  std::sort(values.begin(), values.end());
  const auto rank = [&](double p) {
    const auto n = static_cast<double>(values.size());
    const auto k = static_cast<std::size_t>(std::max(1.0, std::ceil(p * n))) - 1;
    return values[std::min(k, values.size() - 1)];
  };
  d.min = values.front();
  d.median = rank(0.5);
  d.p90 = rank(0.9);
  d.max = values.back();
  return d;
}

}  // namespace sim::experiments
