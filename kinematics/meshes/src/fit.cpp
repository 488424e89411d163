#include "kinematics/meshes/fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "kinematics/meshes/enclosure.hpp"

namespace kinematics::meshes {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Principal axes of a point set (columns, largest spread first) and the centroid.
Mat3 principal_axes(const std::vector<Vec3>& pts, Vec3& centroid) {
  centroid = Vec3::Zero();
  for (const Vec3& p : pts) centroid += p;
  centroid /= static_cast<double>(std::max<std::size_t>(pts.size(), 1));
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : pts) cov += (p - centroid) * (p - centroid).transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
  Mat3 axes;
  for (int i = 0; i < 3; ++i) axes.col(i) = es.eigenvectors().col(2 - i);
  if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
  return axes;
}

Vec3 direction(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Two unit vectors orthogonal to d.
void basis(const Vec3& d, Vec3& e1, Vec3& e2) {
  const Vec3 helper = std::abs(d.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  e1 = d.cross(helper).normalized();
  e2 = d.cross(e1);
}

// For an axis (point c, unit d) and radius R: the shortest covering segment, its volume.
struct CapsuleOnAxis {
  double volume = kInf;
  double t0 = 0.0, t1 = 0.0, radius = 0.0;
};

CapsuleOnAxis capsule_on_axis(const std::vector<Vec3>& pts, const Vec3& c, const Vec3& d, double margin) {
  std::vector<double> t(pts.size());
  std::vector<double> rho2(pts.size());
  double rho_max = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec3 w = pts[i] - c;
    t[i] = w.dot(d);
    rho2[i] = std::max(0.0, w.squaredNorm() - t[i] * t[i]);
    rho_max = std::max(rho_max, rho2[i]);
  }
  rho_max = std::sqrt(rho_max);
  auto at = [&](double inner) {  // inner = R - margin >= rho_max
    CapsuleOnAxis r;
    double lo = kInf;
    double hi = -kInf;
    const double inner2 = inner * inner;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double h = std::sqrt(std::max(0.0, inner2 - rho2[i]));
      lo = std::min(lo, t[i] + h);
      hi = std::max(hi, t[i] - h);
    }
    if (hi < lo) lo = hi = 0.5 * (lo + hi);  // a sphere does
    r.t0 = lo;
    r.t1 = hi;
    r.radius = inner + margin;
    r.volume = kPi * r.radius * r.radius * (hi - lo) + 4.0 / 3.0 * kPi * r.radius * r.radius * r.radius;
    return r;
  };
  // Scan then golden-section on the radius.
  CapsuleOnAxis best = at(rho_max);
  double best_inner = rho_max;
  const double span = 0.06;
  for (int k = 1; k <= 15; ++k) {
    const double inner = rho_max + span * k / 15.0;
    const CapsuleOnAxis r = at(inner);
    if (r.volume < best.volume) {
      best = r;
      best_inner = inner;
    }
  }
  double a = std::max(rho_max, best_inner - span / 15.0);
  double b = best_inner + span / 15.0;
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int k = 0; k < 24; ++k) {
    const double x1 = b - g * (b - a);
    const double x2 = a + g * (b - a);
    if (at(x1).volume < at(x2).volume) {
      b = x2;
    } else {
      a = x1;
    }
  }
  const CapsuleOnAxis r = at(0.5 * (a + b));
  return r.volume < best.volume ? r : best;
}

// The points extreme in one of `directions` directions spread over the sphere (a Fibonacci
// lattice): vertices of the convex hull, spread over it, which is all a convex body's fit needs to
// see; the fits evaluate their final result on every point anyway.
std::vector<Vec3> subsample(const std::vector<Vec3>& pts, std::size_t directions) {
  if (pts.size() <= directions / 4) return pts;
  std::vector<std::size_t> keep;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (std::size_t k = 0; k < directions; ++k) {
    const double z = 1.0 - 2.0 * (static_cast<double>(k) + 0.5) / static_cast<double>(directions);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Vec3 d(r * std::cos(golden * static_cast<double>(k)), r * std::sin(golden * static_cast<double>(k)), z);
    std::size_t arg = 0;
    double best = -kInf;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double s = pts[i].dot(d);
      if (s > best) {
        best = s;
        arg = i;
      }
    }
    keep.push_back(arg);
  }
  std::sort(keep.begin(), keep.end());
  keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
  std::vector<Vec3> out;
  out.reserve(keep.size());
  for (std::size_t i : keep) out.push_back(pts[i]);
  return out;
}

Mat3 exp_so3(const Vec3& w) {
  const double a = w.norm();
  if (a < 1e-15) return Mat3::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

Body box_in_axes(const std::vector<Vec3>& pts, const Mat3& axes, double margin, std::string name, int link) {
  Vec3 lo = Vec3::Constant(kInf);
  Vec3 hi = -lo;
  for (const Vec3& p : pts) {
    const Vec3 l = axes.transpose() * p;
    lo = lo.cwiseMin(l);
    hi = hi.cwiseMax(l);
  }
  const Vec3 centre = axes * (0.5 * (lo + hi));
  const Vec3 half = 0.5 * (hi - lo) + Vec3::Constant(margin);
  return box_body(std::move(name), link, centre, axes, half);
}

double box_volume(const Body& b) { return 8.0 * b.half_extents.prod(); }

std::vector<Vec3> vertices_of(const std::vector<Triangle>& tris) {
  Mesh m;
  m.triangles = tris;
  return unique_vertices(m);
}

}  // namespace

std::vector<double> nelder_mead(const std::function<double(const std::vector<double>&)>& f,
                                const std::vector<double>& start, double step, int iterations) {
  const std::size_t n = start.size();
  std::vector<std::vector<double>> x(n + 1, start);
  for (std::size_t i = 0; i < n; ++i) x[i + 1][i] += step;
  std::vector<double> fx(n + 1);
  for (std::size_t i = 0; i <= n; ++i) fx[i] = f(x[i]);
  for (int it = 0; it < iterations; ++it) {
    std::vector<std::size_t> order(n + 1);
    for (std::size_t i = 0; i <= n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return fx[a] < fx[b]; });
    const std::size_t best = order.front();
    const std::size_t worst = order.back();
    const std::size_t second = order[n - 1];
    std::vector<double> centroid(n, 0.0);
    for (std::size_t i = 0; i <= n; ++i) {
      if (i == worst) continue;
      for (std::size_t k = 0; k < n; ++k) centroid[k] += x[i][k] / static_cast<double>(n);
    }
    auto along = [&](double s) {
      std::vector<double> p(n);
      for (std::size_t k = 0; k < n; ++k) p[k] = centroid[k] + s * (x[worst][k] - centroid[k]);
      return p;
    };
    const std::vector<double> r = along(-1.0);
    const double fr = f(r);
    if (fr < fx[best]) {
      const std::vector<double> e = along(-2.0);
      const double fe = f(e);
      if (fe < fr) {
        x[worst] = e;
        fx[worst] = fe;
      } else {
        x[worst] = r;
        fx[worst] = fr;
      }
    } else if (fr < fx[second]) {
      x[worst] = r;
      fx[worst] = fr;
    } else {
      const std::vector<double> c = along(0.5);
      const double fc = f(c);
      if (fc < fx[worst]) {
        x[worst] = c;
        fx[worst] = fc;
      } else {  // shrink towards the best
        for (std::size_t i = 0; i <= n; ++i) {
          if (i == best) continue;
          for (std::size_t k = 0; k < n; ++k) x[i][k] = x[best][k] + 0.5 * (x[i][k] - x[best][k]);
          fx[i] = f(x[i]);
        }
      }
    }
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i <= n; ++i) {
    if (fx[i] < fx[best]) best = i;
  }
  return x[best];
}

double body_volume(const Body& body) {
  switch (body.kind) {
    case Kind::kCapsule: {
      const double r = body.radius;
      return kPi * r * r * (body.b - body.a).norm() + 4.0 / 3.0 * kPi * r * r * r;
    }
    case Kind::kBox:
      return box_volume(body);
    case Kind::kHull: {
      std::vector<Solid> s;
      s.emplace_back(body);
      return union_volume(s, 2e-3);
    }
  }
  return kInf;
}

Body fit_capsule(const std::vector<Vec3>& points, double margin, const std::string& name, int link) {
  const std::vector<Vec3> pts = subsample(points, 1500);
  Vec3 centroid;
  const Mat3 axes = principal_axes(pts, centroid);
  Body best;
  double best_volume = kInf;
  for (int start = 0; start < 4; ++start) {
    const Vec3 d0 = start == 0 ? Vec3(axes.col(0)) : Vec3(Mat3::Identity().col(start - 1));
    const double theta0 = std::acos(std::clamp(d0.z(), -1.0, 1.0));
    const double phi0 = std::atan2(d0.y(), d0.x());
    auto axis_of = [&](const std::vector<double>& x, Vec3& c, Vec3& d) {
      d = direction(x[0], x[1]);
      Vec3 e1, e2;
      basis(d, e1, e2);
      c = centroid + x[2] * e1 + x[3] * e2;
    };
    auto cost = [&](const std::vector<double>& x) {
      Vec3 c, d;
      axis_of(x, c, d);
      return capsule_on_axis(pts, c, d, margin).volume;
    };
    std::vector<double> x = nelder_mead(cost, {theta0, phi0, 0.0, 0.0}, 0.05, 250);
    x = nelder_mead(cost, x, 0.005, 150);
    Vec3 c, d;
    axis_of(x, c, d);
    const CapsuleOnAxis r = capsule_on_axis(points, c, d, margin);  // exact on every point
    if (r.volume < best_volume) {
      best_volume = r.volume;
      best = capsule_body(name, link, c + r.t0 * d, c + r.t1 * d, r.radius);
    }
  }
  return best;
}

Body fit_box(const std::vector<Vec3>& points, double margin, const std::string& name, int link) {
  const std::vector<Vec3> pts = subsample(points, 1500);
  Vec3 centroid;
  const Mat3 pca = principal_axes(pts, centroid);
  Body best;
  double best_volume = kInf;
  for (const Mat3& r0 : {Mat3(Mat3::Identity()), pca}) {
    auto cost = [&](const std::vector<double>& w) {
      return box_volume(box_in_axes(pts, r0 * exp_so3(Vec3(w[0], w[1], w[2])), margin, "", link));
    };
    std::vector<double> w = nelder_mead(cost, {0.0, 0.0, 0.0}, 0.1, 200);
    w = nelder_mead(cost, w, 0.01, 100);
    // Keep the frame's own axes when the search gains less than 1 % over them (a rotation that
    // buys nothing only makes the row harder to read).
    Body b = box_in_axes(points, r0 * exp_so3(Vec3(w[0], w[1], w[2])), margin, name, link);
    const Body plain = box_in_axes(points, r0, margin, name, link);
    if (box_volume(plain) <= 1.01 * box_volume(b)) b = plain;
    if (box_volume(b) < best_volume) {
      best_volume = box_volume(b);
      best = b;
    }
  }
  return best;
}

Body fit_hull(const std::vector<Vec3>& points, double margin, std::string name, int link, int max_vertices) {
  Vec3 centroid;
  const Mat3 axes = principal_axes(points, centroid);
  std::vector<Vec3> chosen;
  auto extreme = [&](const std::function<double(const Vec3&)>& score) {
    std::size_t arg = 0;
    double best = -kInf;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double s = score(points[i]);
      if (s > best) {
        best = s;
        arg = i;
      }
    }
    return points[arg];
  };
  // A first tetrahedron: both ends of the principal axis, the farthest from their line, the
  // farthest from their plane.
  chosen.push_back(extreme([&](const Vec3& p) { return p.dot(axes.col(0)); }));
  chosen.push_back(extreme([&](const Vec3& p) { return -p.dot(axes.col(0)); }));
  const Vec3 u = (chosen[1] - chosen[0]).normalized();
  chosen.push_back(extreme([&](const Vec3& p) {
    const Vec3 w = p - chosen[0];
    return (w - w.dot(u) * u).norm();
  }));
  const Vec3 n = u.cross(chosen[2] - chosen[0]).normalized();
  chosen.push_back(extreme([&](const Vec3& p) { return std::abs((p - chosen[0]).dot(n)); }));
  double worst = kInf;
  while (true) {
    const Facets f = hull_facets(chosen);
    std::size_t arg = 0;
    worst = -kInf;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double d = polytope_signed_distance(f, chosen, points[i]);
      if (d > worst) {
        worst = d;
        arg = i;
      }
    }
    if (worst <= 0.0 || static_cast<int>(chosen.size()) >= max_vertices) break;
    chosen.push_back(points[arg]);
  }
  return hull_body(std::move(name), link, chosen, std::max(worst, 0.0) + margin);
}

std::vector<Body> fit_piece(const std::vector<Triangle>& triangles, double margin, Family family,
                            const std::string& name, int link, double two_body_gain) {
  auto one = [&](const std::vector<Triangle>& tris, const std::string& nm) {
    const std::vector<Vec3> pts = vertices_of(tris);
    if (family == Family::kHull) return fit_hull(pts, margin, nm, link);
    Body c = fit_capsule(pts, margin, nm, link);
    Body b = fit_box(pts, margin, nm, link);
    return body_volume(c) <= body_volume(b) ? c : b;
  };
  const Body single = one(triangles, name);
  if (family == Family::kHull) return {single};  // 32 vertices follow a link well enough alone
  const double single_volume = body_volume(single);

  const std::vector<Vec3> all = vertices_of(triangles);
  Vec3 centroid;
  const Mat3 axes = principal_axes(all, centroid);
  const Vec3 axis = axes.col(0);
  double lo = kInf;
  double hi = -kInf;
  for (const Vec3& p : all) {
    lo = std::min(lo, p.dot(axis));
    hi = std::max(hi, p.dot(axis));
  }
  std::vector<Body> best{single};
  double best_volume = single_volume;
  for (int k = 1; k <= 6; ++k) {
    const double cut = lo + (hi - lo) * k / 7.0;
    std::vector<Triangle> left;
    std::vector<Triangle> right;
    for (const Triangle& t : triangles) {
      const double c = (t.v[0] + t.v[1] + t.v[2]).dot(axis) / 3.0;
      (c < cut ? left : right).push_back(t);
    }
    if (left.empty() || right.empty()) continue;
    const Body a = one(left, name + "_a");
    const Body b = one(right, name + "_b");
    const double v = body_volume(a) + body_volume(b);
    if (v < two_body_gain * single_volume && v < best_volume) {
      best_volume = v;
      best = {a, b};
    }
  }
  return best;
}

void grow(std::vector<Body>& bodies, double delta) {
  for (Body& b : bodies) {
    if (b.kind == Kind::kBox) {
      b.half_extents += Vec3::Constant(delta);
    } else {
      b.radius += delta;
    }
  }
}

Body rounded(const Body& body, double quantum) {
  auto q = [quantum](double x) { return std::round(x / quantum) * quantum; };
  auto up = [quantum](double x) { return std::ceil(x / quantum - 1e-9) * quantum; };
  Body r = body;
  double shift = 0.0;
  for (Vec3* v : {&r.a, &r.b}) {
    const Vec3 old = *v;
    *v = old.unaryExpr(q);
    shift = std::max(shift, (*v - old).norm());
  }
  for (Vec3& v : r.vertices) {
    const Vec3 old = v;
    v = old.unaryExpr(q);
    shift = std::max(shift, (v - old).norm());
  }
  // A box's rotation is kept as it is (printed to 1e-9); its half extents cover the centre's shift.
  if (r.kind == Kind::kBox) {
    r.half_extents = (r.half_extents + Vec3::Constant(shift)).unaryExpr(up);
  } else {
    r.radius = up(r.radius + shift);
  }
  return r;
}

}  // namespace kinematics::meshes
