#pragma once
// The measurements ivpf-fit-bodies prints and tests/kinematics/meshes asserts: per piece of the
// arm (a link's rigid meshes, or one finger), the certified stick-out of a set of bodies and its
// slack, including the fingers over their whole travel.
#include <string>
#include <vector>

#include "kinematics/meshes/enclosure.hpp"

namespace kinematics::meshes {

struct PieceSpec {
  std::string label;  // "link 2", "finger 1"
  int link;
  Piece piece;
};
// link 0 .. 6 (rigid), finger 1, finger 2.
std::vector<PieceSpec> arm_pieces();

// The bodies that may contain a piece: the link's bodies attached to the link, and for a finger
// also those attached to that finger (placed at `opening`), all in the DH link frame.
std::vector<Solid> solids_for(const std::vector<Body>& bodies, const PieceSpec& piece, double opening);

// Stick-out of a piece. A rigid piece: one evaluation. A finger over openings [lo, hi] in `steps`
// equal intervals: the maximum over the sampled openings, plus rho * step / 2 for the motion
// between samples (rho: the farthest finger point from its joint axis; a signed distance is
// 1-Lipschitz and no point moves farther than that from the nearest sample).
struct PieceStickout {
  double upper = 0.0;  // certified
  double lower = 0.0;  // attained
  double at_opening = 0.0;
};
PieceStickout piece_stickout(const ArmMeshes& meshes, const std::vector<Body>& bodies, const PieceSpec& piece,
                             double opening_lo, double opening_hi, int steps);

// A finger's farthest point from its joint axis (m).
double finger_reach(const ArmMeshes& meshes);

}  // namespace kinematics::meshes
