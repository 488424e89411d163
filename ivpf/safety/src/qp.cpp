// Dual active-set QP of Goldfarb & Idnani (1983), written from the paper's algorithm
// (section 3, "the basic algorithm", and section 4, the J = L^-T Q, R factorisation updated by
// Givens rotations, in qp_factor.cpp). Internally every row is normalised and turned round into
// the paper's form n_i^T x >= e_i, with n_i = -c_i / |c_i|, e_i = -b_i / |c_i|, so that the slack
// s_i(x) = n_i^T x - e_i is the Euclidean distance of x to the i-th half-space (negative when
// violated) and the multipliers u_i of the normalised rows relate to the caller's by
// lambda_i = u_i / |c_i|.
#include "ivpf/safety/qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hal/base/enum_names.hpp"
#include "qp_factor.hpp"

namespace ivpf::safety::qp {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double objective_at(const Problem& p, const Vec& x) noexcept {
  return 0.5 * x.dot(p.G * x) + p.a.dot(x);
}

void finish(const Problem& p, const Workspace& w, int q, Status s, Result& r) noexcept {
  r.status = s;
  r.active_count = q;
  for (int k = 0; k < q; ++k) {
    const int i = w.active[static_cast<std::size_t>(k)];
    r.active[static_cast<std::size_t>(k)] = i;
    const double norm = w.norm[static_cast<std::size_t>(i)];
    const double u = w.u[static_cast<std::size_t>(k)];
    r.lambda[static_cast<std::size_t>(i)] = (norm > 0.0 && u > 0.0) ? u / norm : 0.0;
  }
  r.objective = objective_at(p, r.x);
}

}  // namespace

bool Problem::add(const Vec& ci, double bi) noexcept {
  if (m < 0 || m >= kMaxConstraints) {
    return false;
  }
  c[static_cast<std::size_t>(m)] = ci;
  b[static_cast<std::size_t>(m)] = bi;
  ++m;
  return true;
}

const char* to_string(Status s) noexcept {
  static constexpr hal::EnumNames<Status::kInvalidInput> kNames{"optimal", "infeasible", "max_iterations",
                                                                "invalid_input"};
  return kNames.name(s, "unknown");
}

Status solve(const Problem& p, Workspace& w, Result& r, int max_iterations) noexcept {
  r.x.setZero();
  r.status = Status::kInvalidInput;
  r.iterations = 0;
  r.active_count = 0;
  r.active.fill(-1);
  r.lambda.fill(0.0);
  r.objective = 0.0;
  r.violated = -1;

  // --- input checks ---------------------------------------------------------------------------
  if (max_iterations < 0 || p.m < 0 || p.m > kMaxConstraints) {
    return r.status;
  }
  if (!p.G.allFinite() || !p.a.allFinite()) {
    return r.status;
  }
  for (int i = 0; i < p.m; ++i) {
    const Vec& ci = p.c[static_cast<std::size_t>(i)];
    // A finite sum of squares and b_i: the row is finite (an inf or NaN entry makes the sum inf or
    // NaN); only a sum that overflows needs the entries looked at one by one.
    const double n2 = ci.squaredNorm() + std::abs(p.b[static_cast<std::size_t>(i)]);
    if (!std::isfinite(n2) && (!ci.allFinite() || !std::isfinite(p.b[static_cast<std::size_t>(i)]))) {
      return r.status;
    }
  }
  const double gmax = p.G.cwiseAbs().maxCoeff();
  if (!(gmax > 0.0) || (p.G - p.G.transpose()).cwiseAbs().maxCoeff() > kSymmetryTol * gmax) {
    return r.status;
  }
  if (!factor::cholesky(p.G, w.L)) {
    return r.status;
  }

  // --- step 0: unconstrained minimiser, J = L^-T, empty active set ----------------------------
  // J = L^-T: column by column back substitution on the upper triangle L^T (plain loops: Eigen's
  // matrix triangular solve goes through its blocked level-3 kernel, whose scratch is a dynamic
  // stack allocation that scripts/size-report refuses on the cycle path).
  // The pivots' reciprocals once (six divisions, not thirty-six).
  std::array<double, kN> inv_pivot{};
  for (int i = 0; i < kN; ++i) inv_pivot[static_cast<std::size_t>(i)] = 1.0 / w.L(i, i);
  for (int c = 0; c < kN; ++c) {
    for (int i = kN - 1; i >= 0; --i) {
      double v = i == c ? 1.0 : 0.0;
      for (int k = i + 1; k < kN; ++k) v -= w.L(k, i) * w.J(k, c);
      w.J(i, c) = v * inv_pivot[static_cast<std::size_t>(i)];
    }
  }
  w.x0 = -(w.J * (w.J.transpose() * p.a));
  if (!w.J.allFinite() || !w.x0.allFinite()) {
    return r.status;  // G^-1 or the unconstrained minimiser overflows
  }
  w.R.setZero();
  w.u.fill(0.0);
  w.active.fill(-1);
  r.x = w.x0;

  // Normalised rows. A zero row (or one so small against b_i that b_i / |c_i| overflows) is
  // always satisfied when b_i >= 0 and ignored, and makes the problem infeasible when b_i < 0.
  int zero_row_infeasible = -1;
  for (int i = 0; i < p.m; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    w.skip[i] = kInf;
    w.norm[ui] = 0.0;
    const Vec& ci = p.c[ui];
    const double bi = p.b[ui];
    // The common case: |c_i|^2 far from under- and overflow, normalised directly (one square
    // root, one division).
    const double n2 = ci.squaredNorm();
    if (n2 > 1e-280 && n2 < 1e280) {
      const double nrm = std::sqrt(n2);
      const double inv = 1.0 / nrm;
      const double e = -bi * inv;
      if (std::isfinite(e)) {
        w.N.col(i) = -ci * inv;
        w.e[i] = e;
        w.e_tol[i] = kFeasibilityTol * std::abs(e);
        w.skip[i] = 0.0;
        w.norm[ui] = nrm;
        continue;
      }
    }
    const double mx = ci.cwiseAbs().maxCoeff();
    if (mx > 0.0) {
      // Scaled first: |c_i| neither under- nor overflows. Multiplied by the reciprocals (two
      // divisions per row, not fourteen): 1 / mx is finite for any double mx > 0 but the
      // subnormals below 2^-1022 / 4, whose reciprocal overflows; those keep the quotients.
      const double inv_mx = 1.0 / mx;
      const Vec cs = std::isfinite(inv_mx) ? Vec(ci * inv_mx) : Vec(ci / mx);
      const double ns = cs.norm();
      const double inv_ns = 1.0 / ns;  // ns in [1, sqrt(6)]
      const double e = std::isfinite(inv_mx) ? -(bi * inv_mx) * inv_ns : -(bi / mx) * inv_ns;
      if (std::isfinite(e)) {
        w.N.col(i) = -cs * inv_ns;
        w.e[i] = e;
        w.e_tol[i] = kFeasibilityTol * std::abs(e);
        w.skip[i] = 0.0;
        w.norm[ui] = mx * ns;
        continue;
      }
    }
    if (bi < 0.0 && zero_row_infeasible < 0) {
      zero_row_infeasible = i;
    }
  }
  if (zero_row_infeasible >= 0) {
    r.violated = zero_row_infeasible;
    finish(p, w, 0, Status::kInfeasible, r);
    return r.status;
  }

  const double x0_norm = w.x0.cwiseAbs().maxCoeff();  // max-norms: no overflow of |x|^2
  Vec& x = r.x;
  int q = 0;
  int iterations = 0;
  Status status = Status::kOptimal;

  for (;;) {
    // --- step 1: the most violated constraint (normalised slack) -----------------------------
    // Vectorised: slack_i = n_i^T x - e_i + kFeasibilityTol (|e_i| + |x|_inf + |x0|_inf) (+inf when
    // skipped); the most negative one, if negative, is the constraint to add.
    if (p.m == 0) {
      break;
    }
    const double x_tol = kFeasibilityTol * (x.cwiseAbs().maxCoeff() + x0_norm);
    const int m = p.m;
    w.slack.head(m).noalias() = w.N.leftCols(m).transpose() * x;
    w.slack.head(m) += w.e_tol.head(m) - w.e.head(m) + w.skip.head(m);
    Eigen::Index imin = 0;
    const double smin = w.slack.head(m).minCoeff(&imin) + x_tol;
    const int pick = smin < 0.0 ? static_cast<int>(imin) : -1;
    if (pick < 0) {
      break;  // optimal
    }
    const auto np = w.N.col(pick);
    w.u[static_cast<std::size_t>(q)] = 0.0;

    // --- step 2: move towards satisfying constraint `pick`, dropping blocking ones ------------
    bool added = false;
    while (!added) {
      if (iterations >= max_iterations) {
        status = Status::kMaxIterations;
        break;
      }
      ++iterations;

      w.d.noalias() = w.J.transpose() * np;
      const double dd = w.d.squaredNorm();  // n^T G^-1 n > 0
      double d2 = 0.0;
      w.z.setZero();
      for (int k = q; k < kN; ++k) {
        d2 += w.d[k] * w.d[k];
        w.z += w.d[k] * w.J.col(k);
      }
      // r = R^-1 d_1 (back substitution), and the largest |r_k| for the sign test below.
      double rmax = 0.0;
      for (int k = q - 1; k >= 0; --k) {
        double t = w.d[k];
        for (int l = k + 1; l < q; ++l) {
          t -= w.R(k, l) * w.r[l];
        }
        w.r[k] = t / w.R(k, k);
        rmax = std::max(rmax, std::abs(w.r[k]));
      }
      // Partial step length t1: the first active multiplier to reach zero.
      double t1 = kInf;
      int drop = -1;
      for (int k = 0; k < q; ++k) {
        if (w.r[k] > kDependenceTol * rmax) {
          const double t = w.u[static_cast<std::size_t>(k)] / w.r[k];
          if (t < t1) {
            t1 = t;
            drop = k;
          }
        }
      }
      // Full step length t2: the step that makes constraint `pick` active (none if n_p is
      // dependent on the active normals: z = 0 to rounding).
      const bool dependent = d2 <= kDependenceTol * kDependenceTol * dd;
      double t2 = kInf;
      if (!dependent) {
        const double s = np.dot(x) - w.e[pick];
        t2 = std::max(0.0, -s / d2);
      }
      if (t1 == kInf && t2 == kInf) {
        status = Status::kInfeasible;
        r.violated = pick;
        break;
      }
      const double t = std::min(t1, t2);
      if (!dependent) {
        const Vec next = x + t * w.z;
        if (!next.allFinite()) {
          // A step beyond the range of double: numerically there is no feasible point. x stays the
          // last finite iterate.
          status = Status::kInfeasible;
          r.violated = pick;
          break;
        }
        x = next;
      }
      for (int k = 0; k < q; ++k) {
        auto& uk = w.u[static_cast<std::size_t>(k)];
        uk = std::max(0.0, uk - t * w.r[k]);
      }
      w.u[static_cast<std::size_t>(q)] += t;
      if (t2 <= t1) {
        factor::add_constraint(w, q);  // full step
        w.active[static_cast<std::size_t>(q)] = pick;
        w.skip[pick] = kInf;
        ++q;
        added = true;
      } else {
        w.u[static_cast<std::size_t>(drop)] = 0.0;  // partial step
        w.skip[w.active[static_cast<std::size_t>(drop)]] = 0.0;
        factor::drop_constraint(w, drop, q);
        --q;
      }
    }
    if (!added) {
      break;
    }
  }

  r.iterations = iterations;
  finish(p, w, q, status, r);
  return r.status;
}

}  // namespace ivpf::safety::qp
