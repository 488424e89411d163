#pragma once
// The point solve of eqs. (24)-(26) (damped_least_squares.hpp's dls_point family), inline: the
// repulsion stage solves one per (link, obstacle) pair in range and calls it here without a
// function boundary (its Jacobian, system and result stay in registers; docs/performance.md).
// Internal to the library.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "ivpf/damped_least_squares.hpp"

namespace ivpf::point_solve {

// The point solves, on plain arrays: J is the 3 x link linear part of the point Jacobian (its
// columns beyond `link` are zero). What they compute is what the Eigen expressions they replace
// computed (J J^T or J^T J by Eigen's lazy product, Eigen 3.4's pivoting LDLT and its solve),
// operation for operation and in the same order, so the results are the same to the bit
// (tests/ivpf/field/test_dls.cpp checks them against the Eigen expressions); they only leave out what
// cost the time: the 6 x 6 factorisation of the padded system for links 1 and 2, J J^T formed
// twice, the LDLT's L1 norm and its general loops.
using Lin = Eigen::Matrix<double, 3, 6>;

// Eigen's lazy product J J^T (3 x 6 times 6 x 3), coefficient (i, j): rows 0 and 1 of the
// result are summed left to right (packets down the columns), row 2 as a pairwise tree.
[[gnu::always_inline]] inline double jjt_seq(const Lin& jv, int i, int j) noexcept {
  double s = jv(i, 0) * jv(j, 0);
  for (int k = 1; k < 6; ++k) {
    s += jv(i, k) * jv(j, k);
  }
  return s;
}
[[gnu::always_inline]] inline double jjt_tree(const Lin& jv, int i, int j) noexcept {
  const auto x = [&](int k) { return jv(i, k) * jv(j, k); };
  return (x(0) + (x(1) + x(2))) + (x(3) + (x(4) + x(5)));
}

// Eigen 3.4's LDLT<Matrix<double, N, N>, Lower> of the symmetric matrix whose lower triangle is
// in `a` (overwritten with the factors), then its solve of a x = b, step for step: the largest
// remaining diagonal as pivot, the same products and quotients, d_i below DBL_MIN read as zero.
template <int N>
inline void ldlt_solve(Eigen::Matrix<double, N, N>& a, const Eigen::Matrix<double, N, 1>& b,
                Eigen::Matrix<double, N, 1>& x) noexcept {
  std::array<int, static_cast<std::size_t>(N)> tr{};
  bool factored = true;
  for (int k = 0; k < N && factored; ++k) {
    int big = k;
    double big_abs = std::abs(a(k, k));
    for (int i = k + 1; i < N; ++i) {
      if (std::abs(a(i, i)) > big_abs) {
        big_abs = std::abs(a(i, i));
        big = i;
      }
    }
    tr[static_cast<std::size_t>(k)] = big;
    if (big != k) {
      for (int j = 0; j < k; ++j) {
        std::swap(a(k, j), a(big, j));
      }
      for (int i = big + 1; i < N; ++i) {
        std::swap(a(i, k), a(i, big));
      }
      std::swap(a(k, k), a(big, big));
      for (int i = k + 1; i < big; ++i) {
        std::swap(a(i, k), a(big, i));
      }
    }
    if (k > 0) {
      Eigen::Matrix<double, N, 1> t;
      for (int j = 0; j < k; ++j) {
        t(j) = a(j, j) * a(k, j);
      }
      double dot = a(k, 0) * t(0);
      for (int j = 1; j < k; ++j) {
        dot += a(k, j) * t(j);
      }
      a(k, k) -= dot;
      for (int i = k + 1; i < N; ++i) {
        double s = a(i, 0) * t(0);
        for (int j = 1; j < k; ++j) {
          s += a(i, j) * t(j);
        }
        a(i, k) -= s;
      }
    }
    const double akk = a(k, k);
    if (std::abs(akk) > 0.0) {
      for (int i = k + 1; i < N; ++i) {
        a(i, k) /= akk;
      }
    } else if (k == 0) {
      for (int j = 0; j < N; ++j) {
        tr[static_cast<std::size_t>(j)] = j;  // an all-zero diagonal: Eigen stops here, the matrix left as it is
      }
      factored = false;
    }
  }
  for (int i = 0; i < N; ++i) {
    x(i) = b(i);
  }
  for (int k = 0; k < N; ++k) {
    std::swap(x(k), x(tr[static_cast<std::size_t>(k)]));
  }
  for (int i = 1; i < N; ++i) {
    double s = a(i, 0) * x(0);
    for (int j = 1; j < i; ++j) {
      s += a(i, j) * x(j);
    }
    x(i) -= s;
  }
  for (int i = 0; i < N; ++i) {
    if (std::abs(a(i, i)) > std::numeric_limits<double>::min()) {
      x(i) /= a(i, i);
    } else {
      x(i) = 0.0;
    }
  }
  for (int i = N - 2; i >= 0; --i) {
    double s = a(i + 1, i) * x(i + 1);
    for (int j = i + 2; j < N; ++j) {
      s += a(j, i) * x(j);
    }
    x(i) -= s;
  }
  for (int k = N - 1; k >= 0; --k) {
    std::swap(x(k), x(tr[static_cast<std::size_t>(k)]));
  }
}

// D^-1 as Eigen's LDLT solve applies it: a pivot not above DBL_MIN is read as zero.
[[gnu::always_inline]] inline double over_pivot(double y, double d) noexcept {
  return std::abs(d) > std::numeric_limits<double>::min() ? y / d : 0.0;
}

// The same two solves unrolled, on registers: Eigen compares the diagonal as it was before the
// elimination (its factorisation updates a diagonal entry only when it reaches it), so the pivot
// order is fixed up front and the factorisation runs on the symmetrically permuted matrix
// B(i, j) = A(pos_i, pos_j). A zero pivot (not reached for J J^T + lambda^2 I of a real arm) takes
// the general loop above, which follows Eigen there too.
// The pivot order is kept in three ints, not an array swapped by index: the array went through
// memory, and reading an element back after the indexed store stalled (perf annotate).
[[gnu::always_inline]] inline void ldlt_solve3(const Eigen::Matrix3d& a, const Eigen::Vector3d& b, Eigen::Vector3d& x) noexcept {
  int big = std::abs(a(1, 1)) > std::abs(a(0, 0)) ? 1 : 0;
  if (std::abs(a(2, 2)) > std::abs(a(big, big))) {
    big = 2;
  }
  // pos = {0, 1, 2} with pos[0] and pos[big] swapped, then pos[1] and pos[2] if the latter is larger.
  const int q0 = big;
  int q1 = big == 1 ? 0 : 1;
  int q2 = big == 2 ? 0 : 2;
  if (std::abs(a(q2, q2)) > std::abs(a(q1, q1))) {
    std::swap(q1, q2);
  }
  const std::array<int, 3> pos{q0, q1, q2};
  const auto low = [&](int i, int j) { return i >= j ? a(i, j) : a(j, i); };
  const double d0 = a(pos[0], pos[0]);
  if (!(std::abs(d0) > 0.0)) {
    Eigen::Matrix3d m = a;
    ldlt_solve<3>(m, b, x);
    return;
  }
  const double l10 = low(pos[1], pos[0]) / d0;
  const double l20 = low(pos[2], pos[0]) / d0;
  const double t0 = d0 * l10;
  const double d1 = a(pos[1], pos[1]) - l10 * t0;
  if (!(std::abs(d1) > 0.0)) {
    Eigen::Matrix3d m = a;
    ldlt_solve<3>(m, b, x);
    return;
  }
  const double l21 = (low(pos[2], pos[1]) - l20 * t0) / d1;
  const double u0 = d0 * l20;
  const double u1 = d1 * l21;
  const double d2 = a(pos[2], pos[2]) - (l20 * u0 + l21 * u1);
  double y0 = b[pos[0]];
  double y1 = b[pos[1]];
  double y2 = b[pos[2]];
  y1 -= l10 * y0;
  y2 -= l20 * y0 + l21 * y1;
  y0 = over_pivot(y0, d0);
  y1 = over_pivot(y1, d1);
  y2 = over_pivot(y2, d2);
  y1 -= l21 * y2;
  y0 -= l10 * y1 + l20 * y2;
  x[pos[0]] = y0;
  x[pos[1]] = y1;
  x[pos[2]] = y2;
}

[[gnu::always_inline]] inline void ldlt_solve2(const Eigen::Matrix2d& a, const Eigen::Vector2d& b, Eigen::Vector2d& x) noexcept {
  const int p0 = std::abs(a(1, 1)) > std::abs(a(0, 0)) ? 1 : 0;
  const int p1 = 1 - p0;
  const double d0 = a(p0, p0);
  if (!(std::abs(d0) > 0.0)) {
    Eigen::Matrix2d m = a;
    ldlt_solve<2>(m, b, x);
    return;
  }
  const double l10 = a(1, 0) / d0;
  const double d1 = a(p1, p1) - l10 * (d0 * l10);
  double y0 = b[p0];
  double y1 = b[p1];
  y1 -= l10 * y0;
  y0 = over_pivot(y0, d0);
  y1 = over_pivot(y1, d1);
  y0 -= l10 * y1;
  x[p0] = y0;
  x[p1] = y1;
}

// Column j of J, dotted with column i (J^T J), or with v (J^T v): Eigen's 6 x 3 times 3 x n
// products, summed x, y, z in order.
[[gnu::always_inline]] inline double col_dot(const Lin& jv, int i, int j) noexcept {
  return (jv(0, i) * jv(0, j) + jv(1, i) * jv(1, j)) + jv(2, i) * jv(2, j);
}
[[gnu::always_inline]] inline double col_dot(const Lin& jv, int i, const Eigen::Vector3d& v) noexcept {
  return (jv(0, i) * v[0] + jv(1, i) * v[1]) + jv(2, i) * v[2];
}

// The Gram matrix of the point solve and c of eq. (26): for link >= 3, J J^T and
// sqrt(det(J J^T)); for links 1 and 2, the link x link block of J^T J and sqrt(det(J^T J))
// (the volume spanned by J's columns).
struct PointSystem {
  std::array<std::array<double, 3>, 3> g{};  // [row][col], both triangles as Eigen formed them
  double c = 0.0;
};

[[gnu::always_inline]] inline PointSystem point_system(const Lin& jv, int link) noexcept {
  PointSystem s;
  if (link >= 3) {
    s.g[0][0] = jjt_seq(jv, 0, 0);
    s.g[0][1] = s.g[1][0] = jjt_seq(jv, 0, 1);
    s.g[1][1] = jjt_seq(jv, 1, 1);
    s.g[0][2] = jjt_seq(jv, 0, 2);
    s.g[1][2] = jjt_seq(jv, 1, 2);
    s.g[2][0] = jjt_tree(jv, 2, 0);
    s.g[2][1] = jjt_tree(jv, 2, 1);
    s.g[2][2] = jjt_tree(jv, 2, 2);
    const auto& m = s.g;
    // Eigen's 3 x 3 determinant: expansion along the first row's cofactors as it writes them.
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    s.c = std::sqrt(std::max(0.0, det));
  } else if (link == 2) {
    s.g[0][0] = col_dot(jv, 0, 0);
    s.g[0][1] = s.g[1][0] = col_dot(jv, 0, 1);
    s.g[1][1] = col_dot(jv, 1, 1);
    s.c = std::sqrt(std::max(0.0, s.g[0][0] * s.g[1][1] - s.g[1][0] * s.g[0][1]));
  } else if (link == 1) {
    s.g[0][0] = col_dot(jv, 0, 0);
    s.c = std::sqrt(s.g[0][0]);
  }
  return s;
}

[[gnu::always_inline]] inline DlsResult solve_point(const Lin& jv, int link, const Eigen::Vector3d& v, const PointSystem& sys,
                      double lambda) noexcept {
  DlsResult r;
  r.c = sys.c;
  r.lambda = lambda;
  if (link <= 0) {
    return r;
  }
  const double l2 = lambda * lambda;
  if (link >= 3) {
    // J^T (J J^T + lambda^2 I)^-1 v: the same as eq. (24) (push-through identity), and well posed
    // at lambda = 0 whenever J has full row rank.
    Eigen::Matrix3d a;
    a << sys.g[0][0] + l2, 0.0, 0.0,  //
        sys.g[1][0], sys.g[1][1] + l2, 0.0,  //
        sys.g[2][0], sys.g[2][1], sys.g[2][2] + l2;
    Eigen::Vector3d x;
    ldlt_solve3(a, v, x);
    for (int k = 0; k < link; ++k) {
      r.qdot[k] = col_dot(jv, k, x);
    }
  } else if (link == 2) {
    // Fewer columns than rows: eq. (24) in the space of the first `link` joints. (The former
    // 6 x 6 system padded the unused joints with a unit diagonal, decoupled: its factorisation
    // did exactly this one.)
    Eigen::Matrix2d a;
    a << sys.g[0][0] + l2, 0.0,  //
        sys.g[1][0], sys.g[1][1] + l2;
    const Eigen::Vector2d b(col_dot(jv, 0, v), col_dot(jv, 1, v));
    Eigen::Vector2d x;
    ldlt_solve2(a, b, x);
    r.qdot[0] = x[0];
    r.qdot[1] = x[1];
  } else {
    const double d = sys.g[0][0] + l2;
    const double b = col_dot(jv, 0, v);
    r.qdot[0] = std::abs(d) > std::numeric_limits<double>::min() ? b / d : 0.0;
  }
  return r;
}

// damping_factor(), eq. (25), inline: out of line it was a call per pair in range.
[[gnu::always_inline]] inline double damping(double k_const, double d_threshold, double c) noexcept {
  const double x = d_threshold + (c > 0.0 ? c : 0.0);
  if (!(x < std::numbers::pi / 2.0)) {
    return 0.0;  // tan(d + c) has reached +infinity: no damping (eq. 24 becomes eq. 23)
  }
  return k_const / (std::tan(x) + k_const);  // eq. (25)
}

// dls_point_linear() and dls_point_linear_fixed().
[[gnu::always_inline]] inline DlsResult adaptive(const Parameters& p, const PointJacobian& jv, int link,
                                                 const Eigen::Vector3d& v) noexcept {
  const PointSystem sys = point_system(jv, link);
  return solve_point(jv, link, v, sys, damping(p.k_const, p.d_threshold_point, sys.c));
}
[[gnu::always_inline]] inline DlsResult fixed(const PointJacobian& jv, int link, const Eigen::Vector3d& v,
                                              double lambda) noexcept {
  return solve_point(jv, link, v, point_system(jv, link), lambda);
}

}  // namespace ivpf::point_solve
