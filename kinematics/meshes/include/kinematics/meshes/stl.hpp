#pragma once
// Binary STL meshes (Kinova's link meshes in kinova_description are binary STL, in metres).
// Start-up and tool code only: reading allocates and reports problems as hal::Result errors.
#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "hal/base/result.hpp"
#include "kinematics/types.hpp"

namespace kinematics::meshes {

struct Triangle {
  std::array<Vec3, 3> v;
};

struct Mesh {
  std::string name;
  std::vector<Triangle> triangles;
};

// Largest |coordinate| accepted, in metres: a mesh in millimetres (a common export mistake) would
// exceed it for any arm link, and so would garbage that happens to be finite.
inline constexpr double kMaxCoordinate = 10.0;

// A binary STL held in memory: 80-byte header, little-endian uint32 triangle count, then per
// triangle 12 float32 (normal, 3 vertices) and a uint16 attribute. `name` is used in errors.
// Refused, each with its own reason: fewer than 84 bytes; a size that is not 84 + 50 * count
// (truncated, or trailing bytes; an ASCII STL is named as such); zero triangles; a vertex that is
// not finite or beyond kMaxCoordinate. The stored normals are ignored (they are often wrong).
hal::Result<Mesh> parse_stl(std::span<const std::byte> bytes, const std::string& name);

// The same from a file (the error carries the path).
hal::Result<Mesh> read_stl(const std::string& path);

// Vertices of all triangles, duplicates removed (exact bitwise equality, as STL repeats them).
std::vector<Vec3> unique_vertices(const Mesh& mesh);

// The mesh moved by a rigid transform.
Mesh transformed(const Mesh& mesh, const Iso3& pose);

// Area and enclosed volume (divergence theorem; meaningful for a closed, outward-wound mesh, and
// then positive).
double surface_area(const Mesh& mesh);
double enclosed_volume(const Mesh& mesh);

}  // namespace kinematics::meshes
