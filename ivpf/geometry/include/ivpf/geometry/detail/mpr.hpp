#pragma once
// libccd's Minkowski portal refinement (ccdMPRPenetration), which allocates nothing, wrapped for
// our support mappings. Kept as the measured alternative to our EPA (see docs/distance.md): MPR
// measures the depth along the centre-to-centre ray, not the minimum translation.
#include <ccd/ccd.h>

#include "ivpf/geometry/detail/epa.hpp"

namespace ivpf::geometry::detail {

template <class S>
struct CcdAdapter {
  static void support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
    const Vec3 p = static_cast<const S*>(obj)->support(Vec3(dir->v[0], dir->v[1], dir->v[2]));
    out->v[0] = p.x();
    out->v[1] = p.y();
    out->v[2] = p.z();
  }
  static void centre(const void* obj, ccd_vec3_t* out) {
    const Vec3 p = static_cast<const S*>(obj)->centre();
    out->v[0] = p.x();
    out->v[1] = p.y();
    out->v[2] = p.z();
  }
};

template <class A, class B>
void ccd_setup(ccd_t& ccd, unsigned long max_iterations, double tolerance) noexcept {
  ccd.first_dir = ccdFirstDirDefault;
  ccd.support1 = &CcdAdapter<A>::support;
  ccd.support2 = &CcdAdapter<B>::support;
  ccd.center1 = &CcdAdapter<A>::centre;
  ccd.center2 = &CcdAdapter<B>::centre;
  ccd.max_iterations = max_iterations;  // libccd's default is unbounded
  ccd.epa_tolerance = tolerance;
  ccd.mpr_tolerance = tolerance;
  ccd.dist_tolerance = tolerance;
}

template <class A, class B>
Penetration mpr_penetration(const A& sa, const B& sb, unsigned long max_iterations = 100,
                            double tolerance = 1e-10) noexcept {
  ccd_t ccd;
  ccd_setup<A, B>(ccd, max_iterations, tolerance);
  Penetration r;
  ccd_real_t depth = 0.0;
  ccd_vec3_t dir;
  ccd_vec3_t pos;
  if (ccdMPRPenetration(&sa, &sb, &ccd, &depth, &dir, &pos) != 0) {
    return r;
  }
  r.depth = depth;
  r.normal = Vec3(dir.v[0], dir.v[1], dir.v[2]);
  const Vec3 mid(pos.v[0], pos.v[1], pos.v[2]);
  r.pa = mid + 0.5 * depth * r.normal;
  r.pb = mid - 0.5 * depth * r.normal;
  r.ok = true;
  return r;
}

}  // namespace ivpf::geometry::detail
