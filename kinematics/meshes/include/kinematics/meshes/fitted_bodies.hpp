#pragma once
// The bodies ivpf-fit-bodies fitted to Kinova's meshes (its printed table rows, pasted), with the
// margin they were certified for. kinematics::j2n6s200() carries fit 1 (and fit 2's fingers when
// closed); tests/kinematics/meshes checks both against the meshes at random configurations.
#include <vector>

#include "kinematics/meshes/bodies.hpp"

namespace kinematics::meshes {

inline constexpr double kFittedMargin = 0.002;  // every mesh point inside by at least this (m)

enum class FittedVariant {
  kPrimitivesTravel,  // capsules and boxes; each finger's bodies cover its whole travel 0 .. 1.51
  kPrimitivesFollow,  // capsules and boxes; finger bodies in the finger's frame, placed by the opening
  kHullsTravel,       // one swept convex hull (<= 32 vertices) per piece; fingers over their travel
};

std::vector<Body> fitted_bodies(FittedVariant variant);

}  // namespace kinematics::meshes
