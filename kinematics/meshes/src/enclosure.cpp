#include "kinematics/meshes/enclosure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace kinematics::meshes {

hal::Result<ArmMeshes> load_arm_meshes(const std::string& folder) {
  ArmMeshes arm;
  for (std::size_t i = 0; i < kMeshParts.size(); ++i) {
    // The same file on several links is read again: cheap, and each part stays self-contained.
    hal::Result<Mesh> m = read_stl(folder + "/" + kMeshParts[i].file);
    if (!m) return m.error();
    arm.part[i] = std::move(m).value();
  }
  return arm;
}

std::vector<Triangle> piece_triangles(const ArmMeshes& meshes, int link, Piece piece, double opening,
                                      bool in_finger_frame) {
  std::vector<Triangle> out;
  for (std::size_t i = 0; i < kMeshParts.size(); ++i) {
    const UrdfLink l = kMeshParts[i].link;
    if (dh_link_of(l) != link) continue;
    const bool f1 = l == UrdfLink::kFinger1 || l == UrdfLink::kFingerTip1;
    const bool f2 = l == UrdfLink::kFinger2 || l == UrdfLink::kFingerTip2;
    Iso3 pose;
    if (piece == Piece::kRigid) {
      if (f1 || f2) continue;
      pose = urdf_link_in_dh(link);
    } else {
      if ((piece == Piece::kFinger1 && !f1) || (piece == Piece::kFinger2 && !f2)) continue;
      const UrdfLink proximal = f1 ? UrdfLink::kFinger1 : UrdfLink::kFinger2;
      const Iso3 in_dh6 = finger_in_dh6(l, opening);
      pose = in_finger_frame ? finger_in_dh6(proximal, opening).inverse() * in_dh6 : in_dh6;
    }
    const Mesh moved = transformed(meshes.part[i], pose);
    out.insert(out.end(), moved.triangles.begin(), moved.triangles.end());
  }
  return out;
}

double union_signed_distance(const std::vector<Solid>& solids, const Vec3& p) {
  double d = std::numeric_limits<double>::infinity();
  for (const Solid& s : solids) d = std::min(d, s.signed_distance(p));
  return d;
}

namespace {

struct Bracket {
  const std::vector<Solid>& solids;
  double tolerance;
  int max_depth;
  Stickout result;
  std::vector<double> scratch;  // per solid: max over the current triangle's vertices

  // One triangle's bounds from its vertices' distances dv[vertex][solid].
  void bounds(const std::array<Vec3, 3>& t, double& upper, double& lower, Vec3& arg) {
    const std::size_t n = solids.size();
    scratch.assign(n, -std::numeric_limits<double>::infinity());
    lower = -std::numeric_limits<double>::infinity();
    for (const Vec3& v : t) {
      double m = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < n; ++i) {
        const double d = solids[i].signed_distance(v);
        scratch[i] = std::max(scratch[i], d);
        m = std::min(m, d);
      }
      if (m > lower) {
        lower = m;
        arg = v;
      }
    }
    upper = *std::min_element(scratch.begin(), scratch.end());
  }

  void refine(const std::array<Vec3, 3>& t, double upper, int depth) {
    if (upper <= result.lower + tolerance || depth >= max_depth) {
      result.upper = std::max(result.upper, upper);
      return;
    }
    const Vec3 m01 = 0.5 * (t[0] + t[1]);
    const Vec3 m12 = 0.5 * (t[1] + t[2]);
    const Vec3 m20 = 0.5 * (t[2] + t[0]);
    const std::array<std::array<Vec3, 3>, 4> kids = {{
        {t[0], m01, m20}, {m01, t[1], m12}, {m20, m12, t[2]}, {m01, m12, m20}}};
    std::array<double, 4> up{};
    for (std::size_t k = 0; k < 4; ++k) {
      double lo = 0.0;
      Vec3 arg;
      bounds(kids[k], up[k], lo, arg);
      if (lo > result.lower) {
        result.lower = lo;
        result.where = arg;
      }
    }
    for (std::size_t k = 0; k < 4; ++k) refine(kids[k], up[k], depth + 1);
  }
};

}  // namespace

Stickout max_stickout(const std::vector<Solid>& solids, const std::vector<Triangle>& triangles,
                      double tolerance, int max_depth) {
  Bracket br{solids, tolerance, max_depth, Stickout{}, {}};
  br.result.lower = -std::numeric_limits<double>::infinity();
  br.result.upper = -std::numeric_limits<double>::infinity();
  br.result.triangles = triangles.size();
  if (solids.empty()) {
    br.result.lower = br.result.upper = std::numeric_limits<double>::infinity();
    return br.result;
  }
  std::vector<double> upper(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    double lo = 0.0;
    Vec3 arg;
    br.bounds(triangles[t].v, upper[t], lo, arg);
    if (lo > br.result.lower) {
      br.result.lower = lo;
      br.result.where = arg;
    }
  }
  for (std::size_t t = 0; t < triangles.size(); ++t) br.refine(triangles[t].v, upper[t], 0);
  return br.result;
}

double union_volume(const std::vector<Solid>& solids, double cell) {
  if (solids.empty()) return 0.0;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const Solid& s : solids) {
    lo = lo.cwiseMin(s.lower());
    hi = hi.cwiseMax(s.upper());
  }
  const Eigen::Array3d span = ((hi - lo) / cell).array().ceil();
  const auto nx = static_cast<long>(span[0]);
  const auto ny = static_cast<long>(span[1]);
  const auto nz = static_cast<long>(span[2]);
  long inside = 0;
  for (long i = 0; i < nx; ++i) {
    for (long j = 0; j < ny; ++j) {
      for (long k = 0; k < nz; ++k) {
        const Vec3 p = lo + cell * Vec3(static_cast<double>(i) + 0.5, static_cast<double>(j) + 0.5,
                                        static_cast<double>(k) + 0.5);
        for (const Solid& s : solids) {
          if (s.contains(p)) {
            ++inside;
            break;
          }
        }
      }
    }
  }
  return static_cast<double>(inside) * cell * cell * cell;
}

Slack slack(const std::vector<Solid>& solids, const std::vector<Triangle>& triangles, double cell) {
  Mesh m;
  m.triangles = triangles;
  Slack s;
  s.bodies_volume = union_volume(solids, cell);
  s.mesh_volume = enclosed_volume(m);
  s.mesh_area = surface_area(m);
  s.mean_gap = s.mesh_area > 0.0 ? (s.bodies_volume - s.mesh_volume) / s.mesh_area : 0.0;
  s.volume_ratio = s.mesh_volume > 0.0 ? s.bodies_volume / s.mesh_volume : 0.0;
  return s;
}

}  // namespace kinematics::meshes
