#pragma once
// The distance engine's input checks and the pieces its two sources share (distance.cpp: the
// entry points, the dispatch and the closed forms; general_path.cpp: GJK with SAT or EPA for the
// pairs with a box or a hull). Private to the engine.
#include <cmath>
#include <limits>

#include "ivpf/geometry/distance.hpp"

namespace ivpf::geometry::detail {

constexpr double kRotationTolerance = 1e-6;

// Coordinates and sizes beyond this (m) are out of range: finite, but squared distances of such
// values overflow (a fuzzer found a sphere at z = -5e303 giving an infinite distance).
constexpr double kMaxMagnitude = 1e6;

inline bool in_range(const Vec3& v) noexcept {
  return v.allFinite() && v.cwiseAbs().maxCoeff() <= kMaxMagnitude;
}

inline DistanceStatus check_radius(double r) noexcept {
  if (!std::isfinite(r) || r > kMaxMagnitude) {
    return DistanceStatus::kInvalidInput;
  }
  return r < 0.0 ? DistanceStatus::kDegenerateInput : DistanceStatus::kOk;
}

inline DistanceStatus check(const Sphere& s) noexcept {
  if (!in_range(s.center)) {
    return DistanceStatus::kInvalidInput;
  }
  return check_radius(s.radius);
}

inline DistanceStatus check(const Capsule& c) noexcept {
  if (!in_range(c.a) || !in_range(c.b)) {
    return DistanceStatus::kInvalidInput;
  }
  return check_radius(c.radius);
}

inline DistanceStatus check(const Box& b) noexcept {
  if (!in_range(b.center) || !b.rotation.allFinite() || !in_range(b.half_extents)) {
    return DistanceStatus::kInvalidInput;
  }
  if (b.half_extents.minCoeff() < 0.0) {
    return DistanceStatus::kDegenerateInput;
  }
  const Mat3 e = b.rotation.transpose() * b.rotation - Mat3::Identity();
  if (e.cwiseAbs().maxCoeff() > kRotationTolerance) {
    return DistanceStatus::kDegenerateInput;
  }
  return DistanceStatus::kOk;
}

inline DistanceStatus check(const ConvexHull& h) noexcept {
  if (h.count < 1 || h.count > kMaxHullVertices) {
    return DistanceStatus::kDegenerateInput;
  }
  for (int i = 0; i < h.count; ++i) {
    if (!in_range(h.vertices[static_cast<std::size_t>(i)])) {
      return DistanceStatus::kInvalidInput;
    }
  }
  return check_radius(h.radius);
}

// The worse of two statuses (invalid beats degenerate beats ok).
inline DistanceStatus worst(DistanceStatus a, DistanceStatus b) noexcept {
  if (a == DistanceStatus::kInvalidInput || b == DistanceStatus::kInvalidInput) {
    return DistanceStatus::kInvalidInput;
  }
  if (a == DistanceStatus::kDegenerateInput || b == DistanceStatus::kDegenerateInput) {
    return DistanceStatus::kDegenerateInput;
  }
  return DistanceStatus::kOk;
}

inline DistanceResult rejected(DistanceStatus s) noexcept {
  DistanceResult r;
  r.distance = std::numeric_limits<double>::quiet_NaN();
  r.status = s;
  return r;
}

// A typed entry point: both shapes checked, then `work` (the pair's work on checked inputs).
template <class A, class B, class Work>
DistanceResult checked(const A& a, const B& b, const Work& work) noexcept {
  const DistanceStatus st = worst(check(a), check(b));
  if (st != DistanceStatus::kOk) {
    return rejected(st);
  }
  return work(a, b);
}

// The work of the typed entry points of the general path on inputs already checked
// (general_path.cpp), for the dispatch of distance.cpp.
DistanceResult unchecked(const Box& a, const Box& b) noexcept;
DistanceResult unchecked(const Sphere& a, const ConvexHull& b) noexcept;
DistanceResult unchecked(const Capsule& a, const ConvexHull& b) noexcept;
DistanceResult unchecked(const Box& a, const ConvexHull& b) noexcept;
DistanceResult unchecked(const ConvexHull& a, const ConvexHull& b) noexcept;

}  // namespace ivpf::geometry::detail
