#pragma once
// Signed distance between two convex shapes, with witness points and normal.
// Nothing here allocates or throws.
#include "ivpf/geometry/shapes.hpp"

namespace ivpf::geometry {

enum class DistanceStatus : std::uint8_t {
  kOk = 0,
  kDegenerateInput,  // e.g. negative radius, empty hull, non-orthonormal box rotation
  kInvalidInput,     // NaN, infinite, or beyond 1e6 m (coordinates, radii, half extents)
  kIterationCap,     // GJK/EPA hit its iteration bound; the result is the best found so far
};

const char* to_string(DistanceStatus s) noexcept;

struct DistanceResult {
  // Signed distance: > 0 separated, 0 touching, < 0 overlapping (minus the penetration depth).
  double distance = 0.0;
  Vec3 point_a = Vec3::Zero();  // witness point on (the surface of) shape a
  Vec3 point_b = Vec3::Zero();  // witness point on (the surface of) shape b
  // Unit normal from a towards b: moving b along +normal by -distance separates an overlap; for a
  // separated pair normal = (point_b - point_a) / distance.
  Vec3 normal = Vec3::UnitX();
  // When status is kInvalidInput or kDegenerateInput: distance is NaN, the points are zero and the
  // normal is UnitX (never a usable number). kIterationCap still carries a usable estimate.
  DistanceStatus status = DistanceStatus::kOk;
  int iterations = 0;  // GJK/EPA iterations used (0 for closed forms)
};

// Generic entry point: dispatches to the closed forms (sphere/capsule pairs) or GJK (anything with
// a box or a hull), and to the penetration-depth solver when the pair overlaps.
DistanceResult distance(const Shape& a, const Shape& b) noexcept;

// The same for two shapes that validate() has already accepted (both kOk): the same result,
// without checking them again. For a caller that checks each shape once and then measures it
// against many (the controller's link bodies against every obstacle); any other shape gives an
// unspecified result.
DistanceResult distance_prevalidated(const Shape& a, const Shape& b) noexcept;

// Typed entry points (no dispatch), for the hot path.
DistanceResult distance(const Sphere& a, const Sphere& b) noexcept;
DistanceResult distance(const Capsule& a, const Sphere& b) noexcept;
DistanceResult distance(const Capsule& a, const Capsule& b) noexcept;
DistanceResult distance(const Capsule& a, const Box& b) noexcept;
DistanceResult distance(const Sphere& a, const Box& b) noexcept;
DistanceResult distance(const Box& a, const Box& b) noexcept;
DistanceResult distance(const Sphere& a, const ConvexHull& b) noexcept;
DistanceResult distance(const Capsule& a, const ConvexHull& b) noexcept;
DistanceResult distance(const Box& a, const ConvexHull& b) noexcept;
DistanceResult distance(const ConvexHull& a, const ConvexHull& b) noexcept;

// The general path (GJK on the cores, SAT penetration) for the pairs that have a closed form:
// the closed forms' reference in the tests and benchmarks, never used by the controller.
DistanceResult distance_gjk(const Capsule& a, const Box& b) noexcept;
DistanceResult distance_gjk(const Sphere& a, const Box& b) noexcept;

// Input checks used by every entry point (exposed for callers that validate scenes up front):
// kInvalidInput for NaN/Inf anywhere, kDegenerateInput for a negative radius or half extent, a box
// rotation that is not orthonormal to 1e-6, or a hull with count outside [1, kMaxHullVertices].
DistanceStatus validate(const Shape& s) noexcept;

}  // namespace ivpf::geometry
