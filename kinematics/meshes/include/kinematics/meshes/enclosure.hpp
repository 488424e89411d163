#pragma once
// How well a set of bodies encloses Kinova's meshes: the largest signed distance of any mesh
// surface point outside the union of a link's bodies (the "stick-out"; <= -margin means every
// point is inside by at least the margin), and the mean slack (how loose the bodies are).
#include <array>
#include <string>
#include <vector>

#include "hal/base/result.hpp"
#include "kinematics/meshes/bodies.hpp"
#include "kinematics/meshes/stl.hpp"
#include "kinematics/meshes/urdf.hpp"

namespace kinematics::meshes {

// Every mesh file of kMeshParts, read once from a folder.
struct ArmMeshes {
  std::array<Mesh, kMeshParts.size()> part;
};
hal::Result<ArmMeshes> load_arm_meshes(const std::string& folder);

// Which pieces of a link: everything rigid on the DH link (for link 6: the hand and its ring,
// without the fingers), or one finger (proximal + distal phalanx).
enum class Piece { kRigid, kFinger1, kFinger2 };

// The triangles of a piece, in DH link frame `link` (a finger: in DH frame 6 at `opening`; with
// in_finger_frame, in the finger's proximal frame instead, where it does not depend on the opening).
std::vector<Triangle> piece_triangles(const ArmMeshes& meshes, int link, Piece piece, double opening,
                                      bool in_finger_frame = false);

// The signed distance to a union of convex bodies, min_i d_i(p): exact outside the union, and an
// upper bound of the true (more negative) value inside, hence conservative for an enclosure.
double union_signed_distance(const std::vector<Solid>& solids, const Vec3& p);

// The largest signed distance over every point of every triangle (not only the vertices),
// bracketed. Each d_i is convex, so on a triangle max d_i is at a vertex, and
//   max over the triangle of min_i d_i  <=  min_i max over the vertices of d_i   (upper)
//   max over the triangle of min_i d_i  >=  max over the vertices of min_i d_i   (lower).
// The union's distance is not convex (a triangle can straddle two bodies with its middle outside
// both), so triangles whose upper bound exceeds the best lower bound by more than `tolerance` are
// split in four, recursively, until the bracket closes (or `max_depth`).
struct Stickout {
  double upper = 0.0;  // certified: no surface point sticks out further
  double lower = 0.0;  // attained at `where` (the link's frame)
  Vec3 where = Vec3::Zero();
  std::size_t triangles = 0;
};
Stickout max_stickout(const std::vector<Solid>& solids, const std::vector<Triangle>& triangles,
                      double tolerance = 2e-5, int max_depth = 10);

// Looseness. mean_gap = (V_bodies - V_mesh) / A_mesh: the thickness the empty layer between the
// real surface and the bodies' surface would have if it were spread evenly over the real surface
// (2 mm for a shell that follows the link at the 2 mm margin). V_bodies is the union's volume on a
// grid of cell^3 (cell centres inside), V_mesh and A_mesh come from the closed meshes exactly.
struct Slack {
  double bodies_volume = 0.0;
  double mesh_volume = 0.0;
  double mesh_area = 0.0;
  double mean_gap = 0.0;
  double volume_ratio = 0.0;
};
double union_volume(const std::vector<Solid>& solids, double cell);
Slack slack(const std::vector<Solid>& solids, const std::vector<Triangle>& triangles, double cell = 1e-3);

}  // namespace kinematics::meshes
