#pragma once
// FCL 0.7 as a second, external oracle (test-only dependency).
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>

#include "ivpf/geometry/shapes.hpp"

namespace fcl_oracle {

using ivpf::geometry::Box;
using ivpf::geometry::Capsule;
using ivpf::geometry::Sphere;
using ivpf::geometry::Vec3;

struct Placed {
  fcl::Sphered sphere{1.0};
  fcl::Capsuled capsule{1.0, 1.0};
  fcl::Boxd box{1.0, 1.0, 1.0};
  const fcl::CollisionGeometryd* geom = nullptr;
  fcl::Transform3d tf = fcl::Transform3d::Identity();
};

inline void place(Placed& p, const Sphere& s) {
  p.sphere = fcl::Sphered(s.radius);
  p.tf = fcl::Transform3d::Identity();
  p.tf.translation() = s.center;
  p.geom = &p.sphere;
}

// FCL's capsule is centred on its frame, along local z.
inline void place(Placed& p, const Capsule& c) {
  const Vec3 d = c.b - c.a;
  const double len = d.norm();
  p.capsule = fcl::Capsuled(c.radius, len);
  p.tf = fcl::Transform3d::Identity();
  p.tf.translation() = 0.5 * (c.a + c.b);
  if (len > 0.0) {
    p.tf.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), d / len).toRotationMatrix();
  }
  p.geom = &p.capsule;
}

inline void place(Placed& p, const Box& b) {
  p.box = fcl::Boxd(2.0 * b.half_extents);
  p.tf = fcl::Transform3d::Identity();
  p.tf.translation() = b.center;
  p.tf.linear() = b.rotation;
  p.geom = &p.box;
}

template <class A, class B>
double distance(const A& a, const B& b, fcl::GJKSolverType solver, double tolerance = 1e-12) {
  Placed pa;
  Placed pb;
  place(pa, a);
  place(pb, b);
  fcl::DistanceRequestd req;
  req.enable_nearest_points = true;
  req.enable_signed_distance = false;
  req.distance_tolerance = tolerance;
  req.gjk_solver_type = solver;
  fcl::DistanceResultd res;
  fcl::distance(pa.geom, pa.tf, pb.geom, pb.tf, req, res);
  return res.min_distance;
}

}  // namespace fcl_oracle
