#pragma once
// A cluttered cell for the tests of the cell's elements and dampers: a wall (box), a post
// (capsule), a lamp (sphere), a keep-out zone for the whole arm and one for the tool only.
#include "ivpf/world/self.hpp"

namespace test_support {

inline ivpf::world::Cell cluttered_cell() {
  namespace geo = ivpf::geometry;
  namespace world = ivpf::world;
  using Vec3 = Eigen::Vector3d;
  world::Cell c;
  c.num_shapes = 3;
  world::set_name(c.shapes[0].name, "wall");
  c.shapes[0].shape = geo::Box{Vec3(0.45, 0.0, 0.4), Eigen::Matrix3d::Identity(), Vec3(0.02, 0.4, 0.4)};
  world::set_name(c.shapes[1].name, "post");
  c.shapes[1].shape = geo::Capsule{Vec3(-0.3, 0.3, 0.0), Vec3(-0.3, 0.3, 0.8), 0.05};
  world::set_name(c.shapes[2].name, "lamp");
  c.shapes[2].shape = geo::Sphere{Vec3(0.0, 0.0, 1.0), 0.08};
  c.num_zones = 2;
  world::set_name(c.zones[0].name, "operator");
  c.zones[0].box = geo::Box{Vec3(0.0, -0.55, 0.4), Eigen::Matrix3d::Identity(), Vec3(0.3, 0.1, 0.4)};
  world::set_name(c.zones[1].name, "fixture");
  c.zones[1].box = geo::Box{Vec3(-0.35, -0.3, 0.3), Eigen::Matrix3d::Identity(), Vec3(0.12, 0.12, 0.12)};
  c.zones[1].tool_only = true;
  return c;
}

}  // namespace test_support
