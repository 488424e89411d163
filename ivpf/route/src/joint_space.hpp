#pragma once
// What the route's sources share (route_planner.cpp, route_follower.cpp): the kinematics names
// they use unqualified, infinity, and an int joint or body index as the unsigned index of a
// std::array. Internal to the library.
#include <cstddef>
#include <limits>

#include "kinematics/model.hpp"

namespace ivpf::route {

using kinematics::JointVector;
using kinematics::kDof;

inline constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr std::size_t at(int i) noexcept { return static_cast<std::size_t>(i); }

}  // namespace ivpf::route
