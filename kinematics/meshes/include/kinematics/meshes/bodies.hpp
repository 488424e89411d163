#pragma once
// Collision bodies as the fitting and the enclosure measure see them: the two primitives of
// kinematics::LinkBody (capsule, oriented box) and a convex hull of a few points swept by a radius
// (ivpf::geometry::ConvexHull, up to 32 vertices, which the distance engine handles by GJK).
// Exact signed distances, so that "inside by 2 mm" is a statement about the real surfaces.
#include <array>
#include <string>
#include <vector>

#include "kinematics/model.hpp"
#include "kinematics/types.hpp"

namespace kinematics::meshes {

inline constexpr int kMaxHullVertices = 32;  // ivpf::geometry::kMaxHullVertices

enum class Kind { kCapsule, kBox, kHull };

// Which frame the body's coordinates are in: its DH link frame (the model's LinkBody convention),
// or a finger's proximal phalanx (URDF link_finger_1 / _2), for bodies that follow the opening.
enum class Attach { kLink, kFinger1, kFinger2 };

struct Body {
  std::string name;
  int link = 0;  // DH link 0 (base, fixed) .. 6
  Attach attach = Attach::kLink;
  Kind kind = Kind::kCapsule;
  Vec3 a = Vec3::Zero();  // capsule end / box centre
  Vec3 b = Vec3::Zero();  // capsule end
  double radius = 0.0;    // capsule radius / hull sweep radius
  Mat3 rotation = Mat3::Identity();  // box axes (columns)
  Vec3 half_extents = Vec3::Zero();
  std::vector<Vec3> vertices;  // hull
};

Body capsule_body(std::string name, int link, const Vec3& a, const Vec3& b, double radius);
Body box_body(std::string name, int link, const Vec3& centre, const Mat3& rotation, const Vec3& half);
Body hull_body(std::string name, int link, std::vector<Vec3> vertices, double radius);

// The body carried by a rigid transform (coordinates in the frame `pose` maps into).
Body moved(const Body& body, const Iso3& pose);

// The model's bodies (kinematics::Model::bodies) in this form.
std::vector<Body> from_model(const Model& model);

// A convex polytope's facets, for exact signed distances: every plane through three vertices with
// all the vertices on its inner side (brute force: meant for the <= 32 vertices of a body; coplanar
// vertices give several overlapping triangles of one face, which changes nothing below).
struct Facets {
  std::vector<Vec3> normal;  // outward, unit
  std::vector<double> offset;  // n . x <= offset inside
  std::vector<std::array<int, 3>> triangle;
};
Facets hull_facets(const std::vector<Vec3>& vertices);

// A body ready for distance queries (hull facets computed once).
class Solid {
 public:
  explicit Solid(Body body);
  const Body& body() const { return body_; }
  // Signed distance from p (in the body's frame) to the body's surface: > 0 outside, < 0 inside,
  // exact for all three kinds (a hull: Euclidean distance to the polytope outside, minus the
  // depth inside, minus the sweep radius). Convex in p for every kind.
  double signed_distance(const Vec3& p) const;
  // signed_distance(p) <= 0, faster for a hull (the face planes decide most points).
  bool contains(const Vec3& p) const;
  // Axis-aligned bounds in the body's frame.
  Vec3 lower() const { return lower_; }
  Vec3 upper() const { return upper_; }

 private:
  Body body_;
  Facets facets_;
  Vec3 lower_, upper_;
};

// Distance from p to the triangle abc (closest point by regions).
double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// Signed distance of p from a convex polytope given by its facets and vertices.
double polytope_signed_distance(const Facets& f, const std::vector<Vec3>& vertices, const Vec3& p);

}  // namespace kinematics::meshes
