#pragma once
// Points rigidly attached to a link, for Jacobian tests: the link's DH frame origin, the end
// points of its collision bodies and one arbitrary off-axis point, all in the link's DH frame.
#include <vector>

#include "kinematics/model.hpp"

namespace kinematics::test {

inline std::vector<Vec3> link_points_local(const Model& model, int link) {
  std::vector<Vec3> pts{Vec3::Zero(), Vec3(0.031, -0.047, 0.052)};
  for (int b = 0; b < model.num_bodies; ++b) {
    const LinkBody& body = model.bodies[static_cast<std::size_t>(b)];
    if (body.link == link) {
      pts.push_back(body.a);
      pts.push_back(body.b);
    }
  }
  return pts;
}

}  // namespace kinematics::test
