// The factorisation and its updates of the dual active-set QP (see qp_factor.hpp).
#include "qp_factor.hpp"

#include <cmath>

namespace ivpf::safety::qp::factor {

namespace {

// Plane rotation [c s; -s c] that maps (a, b) to (h, 0), h = hypot(a, b) >= 0.
struct Givens {
  double c = 1.0;
  double s = 0.0;
};

Givens givens(double a, double b) noexcept {
  // sqrt(a^2 + b^2) where the squares can neither overflow nor underflow; std::hypot (several
  // times slower) only outside that range.
  const double aa = std::abs(a);
  const double ab = std::abs(b);
  const double big = aa > ab ? aa : ab;
  const double h = big > 1e-150 && big < 1e150 ? std::sqrt(a * a + b * b) : std::hypot(a, b);
  const double inv = 1.0 / h;
  return Givens{a * inv, b * inv};
}

// Columns j and k of J, (J_j, J_k) <- (c J_j + s J_k, -s J_j + c J_k).
void rotate_columns(Mat& m, int j, int k, const Givens& g) noexcept {
  for (int i = 0; i < kN; ++i) {
    const double mj = m(i, j);
    const double mk = m(i, k);
    m(i, j) = g.c * mj + g.s * mk;
    m(i, k) = -g.s * mj + g.c * mk;
  }
}

}  // namespace

bool cholesky(const Mat& G, Mat& L) noexcept {
  L.setZero();
  const double dmax = G.diagonal().maxCoeff();
  if (!(dmax > 0.0)) {
    return false;
  }
  for (int j = 0; j < kN; ++j) {
    double s = G(j, j);
    for (int k = 0; k < j; ++k) {
      s -= L(j, k) * L(j, k);
    }
    if (!(s > kPositiveDefiniteTol * dmax) || !std::isfinite(s)) {
      return false;
    }
    L(j, j) = std::sqrt(s);
    for (int i = j + 1; i < kN; ++i) {
      double t = G(i, j);
      for (int k = 0; k < j; ++k) {
        t -= L(i, k) * L(j, k);
      }
      L(i, j) = t / L(j, j);
    }
  }
  return L.allFinite();
}

void add_constraint(Workspace& w, int q) noexcept {
  for (int j = kN - 1; j > q; --j) {
    if (w.d[j] == 0.0) {
      continue;
    }
    const Givens g = givens(w.d[j - 1], w.d[j]);
    w.d[j - 1] = g.c * w.d[j - 1] + g.s * w.d[j];
    w.d[j] = 0.0;
    rotate_columns(w.J, j - 1, j, g);
  }
  for (int k = 0; k <= q; ++k) {
    w.R(k, q) = w.d[k];
  }
}

void drop_constraint(Workspace& w, int k, int q) noexcept {
  for (int j = k; j < q - 1; ++j) {
    for (int i = 0; i <= j + 1; ++i) {
      w.R(i, j) = w.R(i, j + 1);
    }
  }
  for (int i = 0; i < kN; ++i) {
    w.R(i, q - 1) = 0.0;
  }
  for (int j = k; j < q - 1; ++j) {
    const double b = w.R(j + 1, j);
    if (b != 0.0) {
      const Givens g = givens(w.R(j, j), b);
      for (int l = j; l < q - 1; ++l) {
        const double rj = w.R(j, l);
        const double rk = w.R(j + 1, l);
        w.R(j, l) = g.c * rj + g.s * rk;
        w.R(j + 1, l) = -g.s * rj + g.c * rk;
      }
      w.R(j + 1, j) = 0.0;
      rotate_columns(w.J, j, j + 1, g);
    }
  }
  for (int j = k; j < q - 1; ++j) {
    w.active[static_cast<std::size_t>(j)] = w.active[static_cast<std::size_t>(j + 1)];
  }
  w.active[static_cast<std::size_t>(q - 1)] = -1;
  for (int j = k; j < q; ++j) {
    w.u[static_cast<std::size_t>(j)] = w.u[static_cast<std::size_t>(j + 1)];
  }
  w.u[static_cast<std::size_t>(q)] = 0.0;
}

}  // namespace ivpf::safety::qp::factor
