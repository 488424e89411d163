#pragma once
// Convex shapes for link-obstacle distances. All fixed-size, all in world (base) coordinates.
#include <array>
#include <cstdint>
#include <variant>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ivpf::geometry {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// A point swept by a radius.
struct Sphere {
  Vec3 center = Vec3::Zero();
  double radius = 0.0;
};

// The segment a-b swept by a radius (a == b is a sphere).
struct Capsule {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  double radius = 0.0;
};

// Oriented box: centre, rotation (columns are the box axes in world coordinates), half extents.
struct Box {
  Vec3 center = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  Vec3 half_extents = Vec3::Zero();
};

// Convex hull of up to kMaxHullVertices points (e.g. a decimated obstacle mesh), optionally
// swept by a radius.
inline constexpr int kMaxHullVertices = 32;
namespace detail {
// Eigen's default constructor leaves coefficients uninitialised; unused hull slots are zero so that
// copying a hull never reads indeterminate values.
inline std::array<Vec3, kMaxHullVertices> zero_vertices() noexcept {
  std::array<Vec3, kMaxHullVertices> v;
  v.fill(Vec3::Zero());
  return v;
}
}  // namespace detail
struct ConvexHull {
  std::array<Vec3, kMaxHullVertices> vertices = detail::zero_vertices();
  int count = 0;
  double radius = 0.0;
};

using Shape = std::variant<Sphere, Capsule, Box, ConvexHull>;

enum class ShapeType : std::uint8_t { kSphere = 0, kCapsule = 1, kBox = 2, kHull = 3 };
inline ShapeType type_of(const Shape& s) noexcept { return static_cast<ShapeType>(s.index()); }

}  // namespace ivpf::geometry
