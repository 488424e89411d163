#pragma once
// Independent oracles for the distance tests: written from the definitions (projections and
// convex 1-D minimisation), sharing no code with the engine.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>

#include "ivpf/geometry/shapes.hpp"

namespace oracle {

using ivpf::geometry::Box;
using ivpf::geometry::Capsule;
using ivpf::geometry::Sphere;
using ivpf::geometry::Vec3;

// Distance from p to segment a-b: the perpendicular distance |u x (p - a)| / |u| when the foot of
// the perpendicular falls inside, otherwise the nearer endpoint.
inline double point_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 u = b - a;
  const double L2 = u.dot(u);
  const double da = (p - a).norm();
  const double db = (p - b).norm();
  if (L2 == 0.0) {
    return da;
  }
  const double along = (p - a).dot(u);
  if (along <= 0.0 || along >= L2) {
    return std::min(da, db);
  }
  return std::min({u.cross(p - a).norm() / std::sqrt(L2), da, db});
}

// Distance from p to an oriented box: clamp in the box frame.
inline double point_box(const Vec3& p, const Box& b) {
  const Vec3 l = b.rotation.transpose() * (p - b.center);
  Vec3 e;
  for (int i = 0; i < 3; ++i) {
    e[i] = std::max(0.0, std::fabs(l[i]) - b.half_extents[i]);
  }
  return e.norm();
}

// Golden-section minimisation of a convex function on [0, 1]; returns the minimum value.
template <class F>
double minimise_convex(F f, int iterations = 90) {
  constexpr double g = 0.6180339887498949;
  double lo = 0.0;
  double hi = 1.0;
  double x1 = hi - g * (hi - lo);
  double x2 = lo + g * (hi - lo);
  double f1 = f(x1);
  double f2 = f(x2);
  for (int i = 0; i < iterations; ++i) {
    if (f1 <= f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
  }
  return std::min({f1, f2, f(0.0), f(1.0)});
}

// Segment-segment: the distance to segment q is convex along segment p.
inline double segment_segment(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  return minimise_convex([&](double s) { return point_segment(p0 + s * (p1 - p0), q0, q1); });
}

// Segment-box: the distance to a convex set is convex along a segment.
inline double segment_box(const Vec3& p0, const Vec3& p1, const Box& b) {
  return minimise_convex([&](double s) { return point_box(p0 + s * (p1 - p0), b); });
}

inline std::array<Vec3, 8> corners(const Box& b) {
  std::array<Vec3, 8> c;
  for (int i = 0; i < 8; ++i) {
    const Vec3 s((i & 1) != 0 ? 1.0 : -1.0, (i & 2) != 0 ? 1.0 : -1.0, (i & 4) != 0 ? 1.0 : -1.0);
    c[static_cast<std::size_t>(i)] = b.center + b.rotation * s.cwiseProduct(b.half_extents);
  }
  return c;
}

// Box-box (separated): the closest pair always has a point on an edge of one of the boxes
// (vertex-face, edge-edge, edge-face, and face-face whose common region is bounded by edges).
inline double box_box(const Box& a, const Box& b) {
  static constexpr int kEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                        {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  const auto ca = corners(a);
  const auto cb = corners(b);
  double best = INFINITY;
  for (const auto& e : kEdges) {
    best = std::min(best, segment_box(ca[static_cast<std::size_t>(e[0])], ca[static_cast<std::size_t>(e[1])], b));
    best = std::min(best, segment_box(cb[static_cast<std::size_t>(e[0])], cb[static_cast<std::size_t>(e[1])], a));
  }
  return best;
}

// Signed distance of a point to a box surface (negative inside).
inline double point_box_signed(const Vec3& p, const Box& b) {
  const Vec3 l = b.rotation.transpose() * (p - b.center);
  const Vec3 q = l.cwiseAbs() - b.half_extents;
  if (q.maxCoeff() <= 0.0) {
    return q.maxCoeff();
  }
  return q.cwiseMax(0.0).norm();
}

// Random scene generation (seeded, reproducible).
struct Rng {
  std::mt19937_64 gen;
  explicit Rng(std::uint64_t seed) : gen(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
  Vec3 point(double half) { return {uniform(-half, half), uniform(-half, half), uniform(-half, half)}; }
  Eigen::Quaterniond quaternion() {
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Quaterniond q(n(gen), n(gen), n(gen), n(gen));
    q.normalize();
    return q;
  }
  Sphere sphere(double half) { return {point(half), uniform(0.01, 0.3)}; }
  Capsule capsule(double half) {
    const Vec3 c = point(half);
    const Vec3 d = quaternion() * Vec3::UnitX() * uniform(0.0, 0.5);
    return {c - d, c + d, uniform(0.01, 0.3)};
  }
  Box box(double half) {
    Box b;
    b.center = point(half);
    b.rotation = quaternion().toRotationMatrix();
    b.half_extents = {uniform(0.02, 0.5), uniform(0.02, 0.5), uniform(0.02, 0.5)};
    return b;
  }
};

}  // namespace oracle
