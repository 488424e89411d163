// Randomized sweep scenarios (see sim/sweep.hpp).
#include "sim/sweep.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <numbers>
#include <random>

#include "ivpf/parameters.hpp"
#include "kinematics/forward_kinematics.hpp"

namespace sim {
namespace {

// A small portable generator (splitmix64): the same numbers on every platform and standard
// library, unlike std::uniform_real_distribution.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(next() >> 11) * 0x1.0p-53);
  }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  Vec3 unit_vector() {
    const double z = uniform(-1.0, 1.0);
    const double phi = uniform(0.0, 2.0 * std::numbers::pi);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return Vec3(r * std::cos(phi), r * std::sin(phi), z);
  }

 private:
  std::uint64_t state_;
};

kinematics::JointVector home() {
  constexpr double kDeg = std::numbers::pi / 180.0;
  kinematics::JointVector q;
  q << 275 * kDeg, 167.5 * kDeg, 57 * kDeg, 240 * kDeg, 82.5 * kDeg, 75 * kDeg;
  return q;
}

ScenarioObstacle sphere(const std::string& name, int id, const Vec3& c, double r) {
  ScenarioObstacle o;
  o.name = name;
  o.id = id;
  o.type = ObstacleType::kSphere;
  o.position = c;
  o.radius = r;
  return o;
}

}  // namespace

const char* to_string(SweepFamily f) noexcept {
  switch (f) {
    case SweepFamily::kApproachingSphere:
      return "approaching_sphere";
    case SweepFamily::kWall:
      return "wall";
    case SweepFamily::kClutter:
      break;
  }
  return "clutter";
}

Scenario make_sweep_scenario(unsigned seed, int index) {
  const std::uint64_t key = (std::uint64_t{seed} << 32U) |
                           std::uint64_t{static_cast<std::uint32_t>(index)};
  Rng rng(key ^ std::uint64_t{0x5EED});
  const auto family = static_cast<SweepFamily>(index % 3);
  Scenario s;
  s.name = std::string("sweep_") + std::to_string(index) + "_" + to_string(family);
  s.description = "randomized sweep scenario";
  s.start_q = home();
  s.hand = kinematics::HandModel::kFine;
  s.params = ivpf::tuned();
  s.vpf_params = ivpf::vpf_baseline();
  s.duration = 10.0;
  s.tolerance = 0.01;
  s.rrt_time = 0.3;
  s.rrt_seed = seed == 0 ? 1U : seed;
  kinematics::Data kin;
  kinematics::forward_kinematics(kinematics::j2n6s200(s.hand), s.start_q, kin);
  const Vec3 ee = kinematics::tool_pose(kin).translation();
  // Target: in front of the arm, 0.35-0.65 m out, within +-40 deg, 0.2-0.6 m high.
  const double reach = rng.uniform(0.35, 0.65);
  const double bearing = rng.uniform(-0.7, 0.7);
  s.target.position = Vec3(reach * std::cos(bearing), reach * std::sin(bearing), rng.uniform(0.2, 0.6));
  switch (family) {
    case SweepFamily::kApproachingSphere: {
      // Aimed at a point on the arm's way (between the tool and the target), arriving there in
      // 1-3 s, from a random direction; starts at least 0.25 m from that point.
      const Vec3 aim = ee + rng.uniform(0.2, 0.8) * (s.target.position - ee);
      const double speed = rng.uniform(0.05, 0.5);
      const double t_hit = rng.uniform(1.0, 3.0);
      Vec3 dir = rng.unit_vector();
      const double dist = std::max(0.25, speed * t_hit);
      ScenarioObstacle o = sphere("A", 1, aim + dist * dir, rng.uniform(0.06, 0.10));
      o.velocity = -speed * dir;
      s.obstacles.push_back(o);
      s.obstacle_a = "A";
      break;
    }
    case SweepFamily::kWall: {
      // A 1 cm thick wall, 20-36 cm square, across the line tool -> target at 40-70 % of the way,
      // facing along that line.
      const Vec3 d = (s.target.position - ee).normalized();
      const Vec3 c = ee + rng.uniform(0.4, 0.7) * (s.target.position - ee);
      ScenarioObstacle o;
      o.name = "wall";
      o.id = 1;
      o.type = ObstacleType::kBox;
      o.position = c;
      o.orientation = Quat::FromTwoVectors(Vec3::UnitX(), d);
      const double side = rng.uniform(0.20, 0.36);
      o.size = Vec3(0.01, side, side);
      s.obstacles.push_back(o);
      s.obstacle_a = "wall";
      break;
    }
    case SweepFamily::kClutter: {
      const int n = rng.integer(3, 8);
      for (int k = 0; k < n; ++k) {
        // Around the straight line tool -> target, kept away from the start tool point and from
        // the target (an obstacle on the target makes the scenario impossible, not hard).
        for (int attempt = 0; attempt < 50; ++attempt) {
          const Vec3 c = ee + rng.uniform(0.1, 0.9) * (s.target.position - ee) +
                         rng.uniform(0.05, 0.25) * rng.unit_vector();
          const double r = rng.uniform(0.04, 0.08);
          if ((c - ee).norm() > r + 0.12 && (c - s.target.position).norm() > r + 0.12 &&
              c.z() - r > 0.02) {
            s.obstacles.push_back(sphere(std::string(1, static_cast<char>('A' + k)), k + 1, c, r));
            break;
          }
        }
      }
      if (!s.obstacles.empty()) {
        s.obstacle_a = s.obstacles[0].name;
      }
      if (s.obstacles.size() > 1) {
        s.obstacle_b = s.obstacles[1].name;
      }
      break;
    }
  }
  return s;
}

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

}  // namespace sim
