#pragma once
// Witness-point checks shared by the geometry suites.
#include <cmath>

#include "ivpf/geometry/distance.hpp"
#include "oracles.hpp"

#include <CppUTest/TestHarness.h>  // last: its new/malloc macros break standard headers

namespace surface {

using namespace ivpf::geometry;

// Signed distance from p to the surface of a shape (negative inside).
inline double signed_to(const Vec3& p, const Sphere& s) { return (p - s.center).norm() - s.radius; }
inline double signed_to(const Vec3& p, const Capsule& c) {
  return oracle::point_segment(p, c.a, c.b) - c.radius;
}
inline double signed_to(const Vec3& p, const Box& b) { return oracle::point_box_signed(p, b); }

// Witness points on their surfaces, |p_b - p_a| = |d|, p_b - p_a = d * n, |n| = 1.
template <class A, class B>
void check_witnesses(const DistanceResult& r, const A& a, const B& b, double tol = 1e-9) {
  CHECK_EQUAL(static_cast<int>(DistanceStatus::kOk), static_cast<int>(r.status));
  DOUBLES_EQUAL(1.0, r.normal.norm(), 1e-12);
  DOUBLES_EQUAL(0.0, signed_to(r.point_a, a), tol);
  DOUBLES_EQUAL(0.0, signed_to(r.point_b, b), tol);
  DOUBLES_EQUAL(std::fabs(r.distance), (r.point_b - r.point_a).norm(), tol);
  CHECK((r.point_b - r.point_a - r.distance * r.normal).norm() <= tol);
}

}  // namespace surface
