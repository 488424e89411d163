#pragma once
// Seeded random joint configurations inside the J2N6S200's position limits.
#include <cstdint>
#include <numbers>
#include <random>

#include "kinematics/model.hpp"

namespace kinematics::test {

class RandomConfigs {
 public:
  explicit RandomConfigs(const Model& model, std::uint64_t seed = 20260513) : model_(model), rng_(seed) {}

  // Limited joints uniformly within [lower, upper]; continuous joints over two full turns
  // (-2 pi, 2 pi), so angle wrapping is exercised too.
  JointVector next() {
    JointVector q;
    for (int i = 0; i < kDof; ++i) {
      const JointLimit& lim = model_.limits[static_cast<std::size_t>(i)];
      const double lo = lim.continuous ? -2.0 * std::numbers::pi : lim.lower;
      const double hi = lim.continuous ? 2.0 * std::numbers::pi : lim.upper;
      q[i] = std::uniform_real_distribution<double>(lo, hi)(rng_);
    }
    return q;
  }

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }

  Vec3 unit_vector() {
    std::normal_distribution<double> n(0.0, 1.0);
    Vec3 v(n(rng_), n(rng_), n(rng_));
    return v.normalized();
  }

 private:
  const Model& model_;
  std::mt19937_64 rng_;
};

}  // namespace kinematics::test
