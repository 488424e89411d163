#include "kinematics/meshes/report.hpp"

#include <algorithm>
#include <limits>

namespace kinematics::meshes {

std::vector<PieceSpec> arm_pieces() {
  std::vector<PieceSpec> out;
  for (int k = 0; k <= 6; ++k) out.push_back({"link " + std::to_string(k), k, Piece::kRigid});
  out.push_back({"finger 1", 6, Piece::kFinger1});
  out.push_back({"finger 2", 6, Piece::kFinger2});
  return out;
}

std::vector<Solid> solids_for(const std::vector<Body>& bodies, const PieceSpec& piece, double opening) {
  std::vector<Solid> out;
  for (const Body& b : bodies) {
    if (b.link != piece.link) continue;
    if (b.attach == Attach::kLink) {
      out.emplace_back(b);
    } else {
      const UrdfLink proximal = b.attach == Attach::kFinger1 ? UrdfLink::kFinger1 : UrdfLink::kFinger2;
      out.emplace_back(moved(b, finger_in_dh6(proximal, opening)));
    }
  }
  return out;
}

double finger_reach(const ArmMeshes& meshes) {
  double rho = 0.0;
  for (const Triangle& t : piece_triangles(meshes, 6, Piece::kFinger1, 0.0, true)) {
    for (const Vec3& v : t.v) rho = std::max(rho, std::hypot(v.x(), v.y()));  // joint axis = z
  }
  return rho;
}

PieceStickout piece_stickout(const ArmMeshes& meshes, const std::vector<Body>& bodies, const PieceSpec& piece,
                             double opening_lo, double opening_hi, int steps) {
  PieceStickout r;
  r.upper = r.lower = -std::numeric_limits<double>::infinity();
  if (piece.piece == Piece::kRigid) {
    const Stickout s = max_stickout(solids_for(bodies, piece, 0.0), piece_triangles(meshes, piece.link, piece.piece, 0.0));
    r.upper = s.upper;
    r.lower = s.lower;
    return r;
  }
  const int n = std::max(steps, 0);
  const double step = n > 0 ? (opening_hi - opening_lo) / n : 0.0;
  for (int i = 0; i <= n; ++i) {
    const double opening = opening_lo + step * i;
    const Stickout s = max_stickout(solids_for(bodies, piece, opening), piece_triangles(meshes, 6, piece.piece, opening));
    if (s.upper > r.upper) {
      r.upper = s.upper;
      r.at_opening = opening;
    }
    r.lower = std::max(r.lower, s.lower);
  }
  r.upper += finger_reach(meshes) * step / 2.0;
  return r;
}

}  // namespace kinematics::meshes
