#pragma once
// Convex shapes for link-obstacle distances. All fixed-size, all in world (base) coordinates.
#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <variant>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hal/obstacle_feed.hpp"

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

// The kind of a shape: hal::ObstacleShape, whose enumerators follow Shape's alternatives.
using ShapeKind = hal::ObstacleShape;
static_assert(std::variant_size_v<Shape> == static_cast<std::size_t>(ShapeKind::kHull) + 1 &&
                  std::is_same_v<std::variant_alternative_t<static_cast<std::size_t>(ShapeKind::kSphere), Shape>, Sphere> &&
                  std::is_same_v<std::variant_alternative_t<static_cast<std::size_t>(ShapeKind::kCapsule), Shape>, Capsule> &&
                  std::is_same_v<std::variant_alternative_t<static_cast<std::size_t>(ShapeKind::kBox), Shape>, Box>,
              "ShapeKind follows Shape's alternatives");
inline ShapeKind kind_of(const Shape& s) noexcept { return static_cast<ShapeKind>(s.index()); }

// An obstacle's shape from its kind, centre, orientation (used as given: the caller normalises)
// and size: sphere {radius, -, -}; capsule {radius, half length along the orientation's z axis,
// -}; box: the half extents along the orientation's axes (hal::Obstacle::size_m's convention).
// A hull has no such description: the sphere of size[0] (as an unknown kind).
inline Shape shape_of(ShapeKind kind, const Vec3& center, const Eigen::Quaterniond& orientation,
                      const Vec3& size) noexcept {
  switch (kind) {
    case ShapeKind::kCapsule: {
      const Vec3 axis = orientation.toRotationMatrix().col(2) * size[1];
      return Capsule{center - axis, center + axis, size[0]};
    }
    case ShapeKind::kBox:
      return Box{center, orientation.toRotationMatrix(), size};
    case ShapeKind::kSphere:
    case ShapeKind::kHull:
      break;
  }
  return Sphere{center, size[0]};
}

}  // namespace ivpf::geometry
