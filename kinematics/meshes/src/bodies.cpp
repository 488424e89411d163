#include "kinematics/meshes/bodies.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace kinematics::meshes {

Body capsule_body(std::string name, int link, const Vec3& a, const Vec3& b, double radius) {
  Body s;
  s.name = std::move(name);
  s.link = link;
  s.kind = Kind::kCapsule;
  s.a = a;
  s.b = b;
  s.radius = radius;
  return s;
}

Body box_body(std::string name, int link, const Vec3& centre, const Mat3& rotation, const Vec3& half) {
  Body s;
  s.name = std::move(name);
  s.link = link;
  s.kind = Kind::kBox;
  s.a = centre;
  s.b = centre;
  s.rotation = rotation;
  s.half_extents = half;
  return s;
}

Body hull_body(std::string name, int link, std::vector<Vec3> vertices, double radius) {
  Body s;
  s.name = std::move(name);
  s.link = link;
  s.kind = Kind::kHull;
  s.vertices = std::move(vertices);
  s.radius = radius;
  return s;
}

Body moved(const Body& body, const Iso3& pose) {
  Body out = body;
  out.a = pose * body.a;
  out.b = pose * body.b;
  out.rotation = pose.linear() * body.rotation;
  for (Vec3& v : out.vertices) v = pose * v;
  return out;
}

std::vector<Body> from_model(const Model& model) {
  std::vector<Body> out;
  for (int i = 0; i < model.num_bodies; ++i) {
    const LinkBody& lb = model.bodies[static_cast<std::size_t>(i)];
    if (lb.shape == BodyShape::kCapsule) {
      out.push_back(capsule_body(lb.name, lb.link, lb.a, lb.b, lb.radius));
    } else {
      out.push_back(box_body(lb.name, lb.link, lb.a, lb.rotation, lb.half_extents));
    }
  }
  return out;
}

Facets hull_facets(const std::vector<Vec3>& v) {
  Facets f;
  const int n = static_cast<int>(v.size());
  double scale = 0.0;
  for (const Vec3& p : v) scale = std::max(scale, (p - v.front()).norm());
  const double tol = 1e-9 * std::max(scale, 1e-3);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      for (int k = j + 1; k < n; ++k) {
        const auto si = static_cast<std::size_t>(i);
        const auto sj = static_cast<std::size_t>(j);
        const auto sk = static_cast<std::size_t>(k);
        Vec3 nrm = (v[sj] - v[si]).cross(v[sk] - v[si]);
        const double len = nrm.norm();
        if (len < 1e-12 * std::max(scale * scale, 1e-6)) continue;  // collinear
        nrm /= len;
        const double off = nrm.dot(v[si]);
        bool pos = false;
        bool neg = false;
        for (const Vec3& p : v) {
          const double s = nrm.dot(p) - off;
          pos = pos || s > tol;
          neg = neg || s < -tol;
        }
        if (pos && neg) continue;
        if (pos) {  // all on the positive side: flip so that the inside is n . x <= offset
          nrm = -nrm;
        }
        f.normal.push_back(nrm);
        f.offset.push_back(nrm.dot(v[si]));
        f.triangle.push_back({i, j, k});
      }
    }
  }
  return f;
}

double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Closest point on a triangle by its Voronoi regions (vertices, edges, face).
  const Vec3 ab = b - a;
  const Vec3 ac = c - a;
  const Vec3 ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double t = d1 / (d1 - d3);
    return (p - (a + t * ab)).norm();
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double t = d2 / (d2 - d6);
    return (p - (a + t * ac)).norm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (p - (b + t * (c - b))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom;
  const double w = vc * denom;
  return (p - (a + v * ab + w * ac)).norm();
}

double polytope_signed_distance(const Facets& f, const std::vector<Vec3>& vertices, const Vec3& p) {
  double worst = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < f.normal.size(); ++i) worst = std::max(worst, f.normal[i].dot(p) - f.offset[i]);
  if (worst <= 0.0) return worst;  // inside: minus the distance to the nearest face plane
  // Outside, the closest point lies on a facet that faces p (n . p > offset): only those count.
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < f.triangle.size(); ++i) {
    if (f.normal[i].dot(p) - f.offset[i] <= 0.0) continue;
    const auto& t = f.triangle[i];
    best = std::min(best, point_triangle_distance(p, vertices[static_cast<std::size_t>(t[0])],
                                                  vertices[static_cast<std::size_t>(t[1])],
                                                  vertices[static_cast<std::size_t>(t[2])]));
  }
  return best;
}

Solid::Solid(Body body) : body_(std::move(body)) {
  const Vec3 r = Vec3::Constant(body_.radius);
  switch (body_.kind) {
    case Kind::kCapsule:
      lower_ = body_.a.cwiseMin(body_.b) - r;
      upper_ = body_.a.cwiseMax(body_.b) + r;
      break;
    case Kind::kBox: {
      const Vec3 ext = body_.rotation.cwiseAbs() * body_.half_extents;
      lower_ = body_.a - ext;
      upper_ = body_.a + ext;
      break;
    }
    case Kind::kHull:
      facets_ = hull_facets(body_.vertices);
      lower_ = Vec3::Constant(std::numeric_limits<double>::infinity());
      upper_ = -lower_;
      for (const Vec3& v : body_.vertices) {
        lower_ = lower_.cwiseMin(v);
        upper_ = upper_.cwiseMax(v);
      }
      lower_ -= r;
      upper_ += r;
      break;
  }
}

bool Solid::contains(const Vec3& p) const {
  if ((p.array() < lower_.array()).any() || (p.array() > upper_.array()).any()) return false;
  if (body_.kind == Kind::kHull) {
    double worst = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < facets_.normal.size(); ++i) {
      worst = std::max(worst, facets_.normal[i].dot(p) - facets_.offset[i]);
      if (worst > body_.radius) return false;  // a plane's value is a lower bound of the distance
    }
    if (worst <= 0.0) return true;
  }
  return signed_distance(p) <= 0.0;
}

double Solid::signed_distance(const Vec3& p) const {
  switch (body_.kind) {
    case Kind::kCapsule: {
      const Vec3 ab = body_.b - body_.a;
      const double len2 = ab.squaredNorm();
      const double t = len2 > 0.0 ? std::clamp((p - body_.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      return (p - (body_.a + t * ab)).norm() - body_.radius;
    }
    case Kind::kBox: {
      const Vec3 local = body_.rotation.transpose() * (p - body_.a);
      const Vec3 q = local.cwiseAbs() - body_.half_extents;
      const double outside = q.cwiseMax(0.0).norm();
      const double inside = std::min(q.maxCoeff(), 0.0);
      return outside + inside;
    }
    case Kind::kHull:
      return polytope_signed_distance(facets_, body_.vertices, p) - body_.radius;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace kinematics::meshes
