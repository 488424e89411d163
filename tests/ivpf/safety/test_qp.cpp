// The dual active-set QP (ivpf/qp.hpp): KKT conditions on seeded random problems, a brute-force
// oracle over every active set for small problems, infeasibility, invalid input, degenerate active
// sets, allocation count and iteration counts.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "alloc_counter.hpp"
#include "ivpf/safety/qp.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

namespace qp = ivpf::safety::qp;
using qp::Mat;
using qp::Vec;

namespace {

// Debug + ASan is about 100 times slower: the random sets are cut to a tenth there.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kCut = 10;
#else
constexpr int kCut = 1;
#endif
constexpr int trials(int n) { return n / kCut; }

// --- random problems ------------------------------------------------------------------------

class Gen {
 public:
  explicit Gen(std::uint64_t seed) : rng_(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(rng_); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }

  Vec vec(double scale = 1.0) {
    Vec v;
    for (int k = 0; k < qp::kN; ++k) {
      v[k] = scale * normal();
    }
    return v;
  }

  // Q diag(eig) Q^T, eigenvalues log-uniform over [1, cond] times a random overall scale.
  Mat spd(double cond) {
    Mat a;
    for (int i = 0; i < qp::kN; ++i) {
      for (int j = 0; j < qp::kN; ++j) {
        a(i, j) = normal();
      }
    }
    const Mat q = Eigen::HouseholderQR<Mat>(a).householderQ();
    Vec eig;
    const double scale = std::pow(10.0, uniform(-2.0, 2.0));
    for (int k = 0; k < qp::kN; ++k) {
      eig[k] = scale * std::pow(cond, uniform(0.0, 1.0));
    }
    Mat g = q * eig.asDiagonal() * q.transpose();
    return 0.5 * (g + g.transpose());
  }

  // m random constraints with a known feasible point x_f; `slack_scale` = 0 makes x_f a vertex
  // where every constraint is active. The unconstrained optimum is pushed out of the feasible set
  // unless `loose`, which moves every bound far away.
  qp::Problem feasible(int m, bool loose = false, double cond = 1e4) {
    qp::Problem p;
    p.G = spd(cond);
    const Vec xf = vec();
    const Vec target = xf + vec(3.0);
    p.a = -(p.G * target);
    for (int i = 0; i < m; ++i) {
      const Vec c = vec(std::pow(10.0, uniform(-1.0, 1.0)));
      double slack = c.norm() * (integer(0, 9) == 0 ? 0.0 : uniform(0.0, 1.0));
      if (loose) {
        slack = c.norm() * (100.0 + 10.0 * target.norm());
      }
      p.add(c, c.dot(xf) + slack);
    }
    return p;
  }

  // Small problems that may be infeasible: near-opposite pairs of rows with random bounds.
  qp::Problem maybe_infeasible(int m) {
    qp::Problem p;
    p.G = spd(1e3);
    p.a = vec(3.0);
    for (int i = 0; i < m; ++i) {
      Vec c = vec();
      if (i % 2 == 1) {
        c = -p.c[static_cast<std::size_t>(i - 1)] + vec(0.3);
      }
      p.add(c, uniform(-1.5, 1.0));
    }
    return p;
  }

 private:
  std::mt19937_64 rng_;
};

// --- KKT residuals ---------------------------------------------------------------------------

struct Kkt {
  double stationarity = 0.0;  // |G x + a + sum lambda_i c_i| / (|G x| + |a| + sum |lambda_i c_i|)
  double primal = 0.0;        // max (c_i^T x - b_i) / (|b_i| + |c_i| (|x| + |x0|))
  double dual = 0.0;          // -min lambda_i (0 when all >= 0)
  double complementarity = 0.0;  // max lambda_i |c_i| |c_i^T x - b_i| / (|c_i| (|x| + |x0|) + |b_i|) ...
  void worst_of(const Kkt& o) {
    stationarity = std::max(stationarity, o.stationarity);
    primal = std::max(primal, o.primal);
    dual = std::max(dual, o.dual);
    complementarity = std::max(complementarity, o.complementarity);
  }
};

Kkt kkt(const qp::Problem& p, const qp::Result& r) {
  Kkt k;
  const Vec x0 = -p.G.llt().solve(p.a);
  Vec grad = p.G * r.x + p.a;
  double scale = (p.G * r.x).norm() + p.a.norm();
  double lambda_scale = 0.0;
  for (int i = 0; i < p.m; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const double l = r.lambda[ui];
    grad += l * p.c[ui];
    scale += std::abs(l) * p.c[ui].norm();
    lambda_scale = std::max(lambda_scale, std::abs(l) * p.c[ui].norm());
  }
  k.stationarity = grad.norm() / std::max(scale, std::numeric_limits<double>::min());
  for (int i = 0; i < p.m; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const double term = std::abs(p.b[ui]) + p.c[ui].norm() * (r.x.norm() + x0.norm());
    const double viol = p.c[ui].dot(r.x) - p.b[ui];
    if (term > 0.0) {
      k.primal = std::max(k.primal, viol / term);
      // lambda_i * slack_i, relative to the largest multiplier term and the size of the row.
      if (lambda_scale > 0.0) {
        k.complementarity = std::max(k.complementarity, r.lambda[ui] * p.c[ui].norm() / lambda_scale *
                                                            std::abs(viol) / term);
      }
    }
    k.dual = std::max(k.dual, -r.lambda[ui]);
  }
  return k;
}

// Stated tolerances of the KKT tests (docs/safety.md).
constexpr double kStationarityTol = 1e-10;
constexpr double kPrimalTol = 1e-9;  // 10 x the solver's kFeasibilityTol
constexpr double kComplementarityTol = 1e-10;

void check_kkt(const qp::Problem& p, const qp::Result& r, Kkt* worst = nullptr) {
  const Kkt k = kkt(p, r);
  if (worst != nullptr) {
    worst->worst_of(k);
  }
  CHECK(r.x.allFinite());
  CHECK(k.stationarity <= kStationarityTol);
  CHECK(k.primal <= kPrimalTol);
  CHECK(k.dual <= 0.0);
  CHECK(k.complementarity <= kComplementarityTol);
  // active_count consistent with the multipliers: only active rows carry lambda.
  int nonzero = 0;
  for (int i = 0; i < p.m; ++i) {
    nonzero += r.lambda[static_cast<std::size_t>(i)] != 0.0 ? 1 : 0;
  }
  CHECK(nonzero <= r.active_count);
  CHECK(r.active_count <= qp::kN);
  DOUBLES_EQUAL(0.5 * r.x.dot(p.G * r.x) + p.a.dot(r.x), r.objective,
                1e-12 * (1.0 + std::abs(r.objective)));
}

// --- brute force over active sets ----------------------------------------------------------

struct Oracle {
  bool found = false;
  Vec x = Vec::Zero();
  double objective = std::numeric_limits<double>::infinity();
  int candidates = 0;  // KKT points found (all the same x for a strictly convex QP)
  double spread = 0.0;  // largest distance between KKT points found
};

Oracle brute_force(const qp::Problem& p) {
  using Kmat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 12, 12>;
  using Kvec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1>;
  Oracle o;
  const Vec x0 = -p.G.llt().solve(p.a);
  for (unsigned mask = 0; mask < (1U << static_cast<unsigned>(p.m)); ++mask) {
    const int k = __builtin_popcount(mask);
    if (k > qp::kN) {
      continue;
    }
    std::array<int, qp::kN> idx{};
    int j = 0;
    for (int i = 0; i < p.m; ++i) {
      if ((mask >> static_cast<unsigned>(i)) & 1U) {
        idx[static_cast<std::size_t>(j++)] = i;
      }
    }
    Kmat kkt_m = Kmat::Zero(qp::kN + k, qp::kN + k);
    Kvec rhs(qp::kN + k);
    kkt_m.topLeftCorner(qp::kN, qp::kN) = p.G;
    rhs.head(qp::kN) = -p.a;
    for (int l = 0; l < k; ++l) {
      const auto ci = static_cast<std::size_t>(idx[static_cast<std::size_t>(l)]);
      kkt_m.block(0, qp::kN + l, qp::kN, 1) = p.c[ci];
      kkt_m.block(qp::kN + l, 0, 1, qp::kN) = p.c[ci].transpose();
      rhs[qp::kN + l] = p.b[ci];
    }
    const Eigen::FullPivLU<Kmat> lu(kkt_m);
    if (lu.rank() < qp::kN + k) {
      continue;  // dependent rows: not a vertex the oracle needs (another subset gives the same x)
    }
    Kvec sol = lu.solve(rhs);
    for (int refine = 0; refine < 2; ++refine) {  // iterative refinement: far vertices are ill-conditioned
      const Kvec res = rhs - kkt_m * sol;
      sol += lu.solve(res);
    }
    const Vec x = sol.head(qp::kN);
    bool ok = true;
    for (int l = 0; l < k && ok; ++l) {
      ok = sol[qp::kN + l] >= -1e-9 * (1.0 + sol.tail(k).cwiseAbs().maxCoeff());
    }
    for (int i = 0; i < p.m && ok; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      ok = p.c[ui].dot(x) - p.b[ui] <= 1e-9 * (std::abs(p.b[ui]) + p.c[ui].norm() * (x.norm() + x0.norm()));
    }
    if (!ok) {
      continue;
    }
    const double f = 0.5 * x.dot(p.G * x) + p.a.dot(x);
    if (o.found) {
      o.spread = std::max(o.spread, (x - o.x).norm());
    }
    ++o.candidates;
    if (f < o.objective) {
      o.objective = f;
      o.x = x;
      o.found = true;
    }
  }
  return o;
}

std::vector<qp::Problem> problems(std::uint64_t seed, int count, int m, bool loose = false) {
  Gen g(seed);
  std::vector<qp::Problem> v;
  v.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    v.push_back(g.feasible(m, loose));
  }
  return v;
}

}  // namespace

// =============================================================================================

TEST_GROUP(QpKkt){};

TEST(QpKkt, RandomFeasibleProblemsMeetTheKktConditions) {
  Kkt worst;
  int worst_iterations = 0;
  int worst_m = 0;
  int solved = 0;
  int max_active = 0;
  qp::Workspace w;
  qp::Result r;
  Gen g(20261215);
  const int n = trials(4000);
  for (int trial = 0; trial < n; ++trial) {
    const int quarter = 4 * trial / n;
    const int m = quarter == 0 ? g.integer(1, 16) : (quarter == 1 ? 32 : (quarter == 2 ? 64 : 128));
    const qp::Problem p = g.feasible(m, false, trial % 4 == 0 ? 1e8 : 1e4);
    const qp::Status s = qp::solve(p, w, r);
    CHECK_EQUAL(static_cast<int>(qp::Status::kOptimal), static_cast<int>(s));
    if (s != qp::Status::kOptimal) {
      std::printf("\n  trial %d m %d: %s after %d iterations\n", trial, m, qp::to_string(s), r.iterations);
      continue;
    }
    ++solved;
    check_kkt(p, r, &worst);
    if (r.iterations > worst_iterations) {
      worst_iterations = r.iterations;
      worst_m = m;
    }
    max_active = std::max(max_active, r.active_count);
  }
  std::printf("\n  KKT, %d random feasible problems (m 1..128, cond(G) up to 1e8): stationarity %.1e, "
              "primal %.1e, dual %.1e, complementarity %.1e; worst iterations %d (m = %d); "
              "largest active set %d\n",
              solved, worst.stationarity, worst.primal, worst.dual, worst.complementarity,
              worst_iterations, worst_m, max_active);
  CHECK_EQUAL(n, solved);
  CHECK(max_active == qp::kN);  // the generator does reach full active sets
}

TEST(QpKkt, WhenTheUnconstrainedOptimumIsFeasibleItIsTheAnswer) {
  qp::Workspace w;
  qp::Result r;
  double worst = 0.0;
  int count = 0;
  for (const qp::Problem& p : problems(7, trials(500), 40, true)) {
    CHECK(qp::solve(p, w, r) == qp::Status::kOptimal);
    check_kkt(p, r);
    const Vec x0 = -p.G.llt().solve(p.a);
    worst = std::max(worst, (r.x - x0).norm() / (1.0 + x0.norm()));
    CHECK_EQUAL(0, r.iterations);
    CHECK_EQUAL(0, r.active_count);
    ++count;
  }
  std::printf("\n  %d problems with a feasible unconstrained optimum: |x - x0| / (1 + |x0|) <= %.1e\n", count,
              worst);
  CHECK(worst <= 1e-12);
}

TEST(QpKkt, NoRowsGiveTheUnconstrainedMinimiser) {
  Gen g(1);
  qp::Problem p;
  p.G = g.spd(1e6);
  p.a = g.vec(5.0);
  qp::Workspace w;
  qp::Result r;
  r.lambda.fill(3.0);  // stale values from an earlier solve are cleared
  CHECK(qp::solve(p, w, r) == qp::Status::kOptimal);
  const Vec x0 = -p.G.llt().solve(p.a);
  CHECK((r.x - x0).norm() <= 1e-9 * (1.0 + x0.norm()));
  CHECK_EQUAL(0, r.iterations);
  CHECK_EQUAL(0, r.active_count);
  DOUBLES_EQUAL(0.0, r.lambda[0], 0.0);
  DOUBLES_EQUAL(0.5 * p.a.dot(x0), r.objective, 1e-9 * (1.0 + std::abs(r.objective)));
}

TEST_GROUP(QpBruteForce){};

TEST(QpBruteForce, EveryActiveSetEnumeratedAgreesWithTheSolver) {
  Gen g(424242);
  qp::Workspace w;
  qp::Result r;
  int agree = 0;
  int total = 0;
  double worst_x = 0.0;
  double worst_f = 0.0;
  double worst_spread = 0.0;
  for (int trial = 0; trial < trials(2000); ++trial) {
    const int m = g.integer(1, 10);
    const qp::Problem p = g.feasible(m);
    const Oracle o = brute_force(p);
    ++total;
    CHECK(o.found);
    CHECK(qp::solve(p, w, r) == qp::Status::kOptimal);
    if (!o.found) {
      continue;
    }
    const double dx = (r.x - o.x).norm() / (1.0 + o.x.norm());
    const double df = std::abs(r.objective - o.objective) / (1.0 + std::abs(o.objective));
    worst_x = std::max(worst_x, dx);
    worst_f = std::max(worst_f, df);
    worst_spread = std::max(worst_spread, o.spread / (1.0 + o.x.norm()));
    CHECK(dx <= 1e-8);
    CHECK(df <= 1e-10);
    agree += (dx <= 1e-8 && df <= 1e-10) ? 1 : 0;
  }
  std::printf("\n  brute force (every active set of <= 6 of m <= 10 rows): %d / %d agree, "
              "|dx| %.1e, |df| %.1e (relative), KKT points of one problem differ by %.1e\n",
              agree, total, worst_x, worst_f, worst_spread);
  CHECK_EQUAL(total, agree);
}

TEST(QpBruteForce, FeasibilityAgreesWithTheEnumerationOnProblemsThatMayBeInfeasible) {
  // A strictly convex QP with a non-empty feasible set has a KKT point with linearly independent
  // active rows, so "the enumeration finds none" is "infeasible".
  Gen g(99);
  qp::Workspace w;
  qp::Result r;
  int infeasible = 0;
  int feasible = 0;
  int agree = 0;
  double worst_dx = 0.0;
  for (int trial = 0; trial < trials(2000); ++trial) {
    const qp::Problem p = g.maybe_infeasible(g.integer(2, 10));
    const Oracle o = brute_force(p);
    const qp::Status s = qp::solve(p, w, r);
    CHECK(r.x.allFinite());
    if (o.found) {
      ++feasible;
      CHECK(s == qp::Status::kOptimal);
      if (s == qp::Status::kOptimal) {
        const double dx = (r.x - o.x).norm() / (1.0 + o.x.norm());
        worst_dx = std::max(worst_dx, dx);
        if (dx > 1e-8) {
          const Kkt k = kkt(p, r);
          std::printf("\n  trial %d m %d dx %g cand %d spread %g fs %.17g fo %.17g it %d act %d st %g pr %g co %g |x| %g\n",
                      trial, p.m, dx, o.candidates, o.spread, r.objective, o.objective, r.iterations,
                      r.active_count, k.stationarity, k.primal, k.complementarity, r.x.norm());
        }
        CHECK(dx <= 1e-8);
        agree += dx <= 1e-8 ? 1 : 0;
      }
    } else {
      ++infeasible;
      CHECK(s == qp::Status::kInfeasible);
      CHECK(r.violated >= 0 && r.violated < p.m);
      agree += s == qp::Status::kInfeasible ? 1 : 0;
    }
  }
  std::printf("\n  %d random small problems: %d feasible, %d infeasible by enumeration; solver agrees on %d "
              "(feasible ones: |dx| %.1e)\n",
              feasible + infeasible, feasible, infeasible, agree, worst_dx);
  CHECK(infeasible >= trials(200));  // the generator does produce both kinds
  CHECK(feasible >= trials(200));
  CHECK_EQUAL(feasible + infeasible, agree);
}

// =============================================================================================

TEST_GROUP(QpInfeasible){};

TEST(QpInfeasible, OpposingBoundsOnOneCoordinate) {
  qp::Problem p;
  p.add(Vec::Unit(0), -1.0);   // x1 <= -1
  p.add(-Vec::Unit(0), -1.0);  // x1 >= 1
  qp::Workspace w;
  qp::Result r;
  CHECK(qp::solve(p, w, r) == qp::Status::kInfeasible);
  CHECK(r.violated == 0 || r.violated == 1);
  CHECK(r.x.allFinite());
  // The last iterate satisfies the constraint that was active (the other one could not be added).
  CHECK_EQUAL(1, r.active_count);
  const int act = r.active[0];
  CHECK(act != r.violated);
  DOUBLES_EQUAL(p.b[static_cast<std::size_t>(act)], p.c[static_cast<std::size_t>(act)].dot(r.x), 1e-14);
  STRCMP_EQUAL("infeasible", qp::to_string(r.status));
}

TEST(QpInfeasible, ATriangleThatIsEmpty) {
  // x1 + x2 <= -1, x1 >= 0, x2 >= 0, with an objective that would like to stay at 0.
  qp::Problem p;
  p.a = Vec::Zero();
  Vec c = Vec::Zero();
  c << 1, 1, 0, 0, 0, 0;
  p.add(c, -1.0);
  p.add(-Vec::Unit(0), 0.0);
  p.add(-Vec::Unit(1), 0.0);
  p.add(Vec::Unit(2), 5.0);  // irrelevant
  qp::Workspace w;
  qp::Result r;
  CHECK(qp::solve(p, w, r) == qp::Status::kInfeasible);
  CHECK(r.x.allFinite());
  CHECK(r.violated >= 0 && r.violated <= 2);
}

TEST(QpInfeasible, AZeroRowWithANegativeBound) {
  qp::Problem p;
  p.add(Vec::Unit(0), 1.0);
  p.add(Vec::Zero(), -1e-300);  // 0 <= -1e-300
  qp::Workspace w;
  qp::Result r;
  CHECK(qp::solve(p, w, r) == qp::Status::kInfeasible);
  CHECK_EQUAL(1, r.violated);
  CHECK(r.x.allFinite());
}

TEST(QpInfeasible, ParallelRowsFarApartAfterOtherConstraintsAreActive) {
  Gen g(5);
  qp::Workspace w;
  qp::Result r;
  int detected = 0;
  for (int trial = 0; trial < trials(200); ++trial) {
    qp::Problem p = g.feasible(20);
    const Vec c = g.vec(g.uniform(0.1, 10.0));
    p.add(c, 1.0);
    p.add(-3.0 * c, -6.0);  // c^T x >= 2
    const qp::Status s = qp::solve(p, w, r);
    CHECK(s == qp::Status::kInfeasible);
    CHECK(r.x.allFinite());
    // The pair is recognised as dependent (no step to infinity): the last iterate stays in the
    // region of the feasible problem's solution and satisfies the rows it holds active.
    p.m -= 2;
    qp::Result feasible_part;
    CHECK(qp::solve(p, w, feasible_part) == qp::Status::kOptimal);
    if (!(r.x.norm() <= 1e4 * (1.0 + feasible_part.x.norm() + 2.0 / c.norm()))) {
      std::printf("\n  trial %d |x| %g |xf| %g |c| %g it %d act %d viol %d\n", trial, r.x.norm(),
                  feasible_part.x.norm(), c.norm(), r.iterations, r.active_count, r.violated);
    }
    CHECK(r.x.norm() <= 1e4 * (1.0 + feasible_part.x.norm() + 2.0 / c.norm()));
    for (int k = 0; k < r.active_count; ++k) {
      const auto i = static_cast<std::size_t>(r.active[static_cast<std::size_t>(k)]);
      CHECK(std::abs(p.c[i].dot(r.x) - p.b[i]) <= 1e-9 * (std::abs(p.b[i]) + p.c[i].norm() * (1.0 + r.x.norm())));
    }
    CHECK(r.violated >= 0 && r.violated < 22);
    detected += s == qp::Status::kInfeasible ? 1 : 0;
  }
  CHECK_EQUAL(trials(200), detected);
}

TEST(QpInfeasible, AStepBeyondTheRangeOfDoubleIsInfeasibleAndLeavesAFiniteIterate) {
  // x1 <= -1e300 and x1 + 1e-11 x2 >= 1e300: feasible only for x2 >= 2e311, beyond double.
  qp::Problem p;
  p.G = 1e-300 * Mat::Identity();
  p.add(Vec::Unit(0), -1e300);
  Vec c = Vec::Zero();
  c << -1.0, -1e-11, 0, 0, 0, 0;
  p.add(c, -1e300);
  qp::Workspace w;
  qp::Result r;
  CHECK(qp::solve(p, w, r) == qp::Status::kInfeasible);
  CHECK(r.x.allFinite());
  CHECK(r.violated == 0 || r.violated == 1);
  CHECK_EQUAL(1, r.active_count);
}

TEST_GROUP(QpInvalidInput){};

TEST(QpInvalidInput, NanInfRangeAndNonPositiveDefiniteG) {
  qp::Workspace w;
  qp::Result r;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  qp::Problem base;
  base.add(Vec::Unit(0), 1.0);
  base.a = Vec::Constant(-3.0);
  CHECK(qp::solve(base, w, r) == qp::Status::kOptimal);  // the unmodified problem is fine

  int cases = 0;
  const auto expect_invalid = [&](const qp::Problem& p, int max_it = qp::kDefaultMaxIterations) {
    r.x = Vec::Constant(nan);
    CHECK(qp::solve(p, w, r, max_it) == qp::Status::kInvalidInput);
    CHECK(r.x == Vec::Zero());
    STRCMP_EQUAL("invalid_input", qp::to_string(r.status));
    ++cases;
  };
  qp::Problem p = base;
  p.G(2, 3) = p.G(3, 2) = nan;
  expect_invalid(p);
  p = base;
  p.a[4] = inf;
  expect_invalid(p);
  p = base;
  p.c[0][1] = nan;
  expect_invalid(p);
  p = base;
  p.b[0] = -inf;
  expect_invalid(p);
  p = base;
  p.m = -1;
  expect_invalid(p);
  p = base;
  p.m = qp::kMaxConstraints + 1;
  expect_invalid(p);
  p = base;
  p.G(5, 5) = -1.0;  // indefinite
  expect_invalid(p);
  p = base;
  p.G(5, 5) = 0.0;  // singular
  expect_invalid(p);
  p = base;
  p.G(5, 5) = 1e-14;  // numerically singular (condition 1e14)
  expect_invalid(p);
  p = base;
  p.G.setZero();
  expect_invalid(p);
  p = base;
  p.G(0, 1) = 0.5;  // not symmetric
  expect_invalid(p);
  p = base;
  p.G.setOnes();  // rank one
  expect_invalid(p);
  expect_invalid(base, -1);
  CHECK_EQUAL(13, cases);

  // A NaN beyond m is not looked at.
  p = base;
  p.c[5][0] = nan;
  CHECK(qp::solve(p, w, r) == qp::Status::kOptimal);
  // Conditioned 1e10 is still accepted.
  p = base;
  p.G(5, 5) = 1e-10;
  CHECK(qp::solve(p, w, r) == qp::Status::kOptimal);
}

TEST(QpInvalidInput, AddRefusesTheRowAfterTheLast) {
  qp::Problem p;
  for (int i = 0; i < qp::kMaxConstraints; ++i) {
    CHECK(p.add(Vec::Unit(i % qp::kN), 1.0 + i));
  }
  CHECK_FALSE(p.add(Vec::Unit(0), -5.0));
  CHECK_EQUAL(qp::kMaxConstraints, p.m);
  DOUBLES_EQUAL(128.0, p.b[127], 0.0);
}

// =============================================================================================

TEST_GROUP(QpDegenerate){};

TEST(QpDegenerate, DuplicatedAndRescaledRowsGiveTheSameSolution) {
  Gen g(31);
  qp::Workspace w;
  qp::Result r0;
  qp::Result r;
  double worst = 0.0;
  for (int trial = 0; trial < trials(300); ++trial) {
    const qp::Problem p = g.feasible(g.integer(5, 30));
    CHECK(qp::solve(p, w, r0) == qp::Status::kOptimal);
    qp::Problem d;
    d.G = p.G;
    d.a = p.a;
    for (int i = 0; i < p.m; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      d.add(p.c[ui], p.b[ui]);
      d.add(2.5 * p.c[ui], 2.5 * p.b[ui]);
      d.add(0.1 * p.c[ui], 0.1 * p.b[ui]);
      d.add(p.c[ui], p.b[ui]);
    }
    CHECK(qp::solve(d, w, r) == qp::Status::kOptimal);
    check_kkt(d, r);
    const double dx = (r.x - r0.x).norm() / (1.0 + r0.x.norm());
    worst = std::max(worst, dx);
    CHECK(dx <= 1e-10);
  }
  std::printf("\n  every row 4 times (x1, x2.5, x0.1, x1): |dx| <= %.1e\n", worst);
}

TEST(QpDegenerate, MoreThanSixConstraintsActiveAtTheOptimum) {
  // k rows through the vertex v, and an objective whose gradient at v is minus a strictly
  // positive combination of all of them: v is the optimum and all k rows are active there.
  Gen g(77);
  qp::Workspace w;
  qp::Result r;
  double worst = 0.0;
  int worst_iterations = 0;
  for (int trial = 0; trial < trials(500); ++trial) {
    const int k = g.integer(7, 40);
    qp::Problem p;
    p.G = g.spd(1e4);
    const Vec v = g.vec();
    Vec grad = Vec::Zero();
    for (int i = 0; i < k; ++i) {
      const Vec c = g.vec(std::pow(10.0, g.uniform(-1.0, 1.0)));
      p.add(c, c.dot(v));
      grad += g.uniform(0.1, 1.0) * c;
    }
    p.a = -(p.G * v) - grad;  // G v + a + sum mu_i c_i = 0
    for (int i = 0; i < 10; ++i) {  // and some inactive rows
      const Vec c = g.vec();
      p.add(c, c.dot(v) + g.uniform(0.1, 1.0));
    }
    const qp::Status s = qp::solve(p, w, r);
    CHECK(s == qp::Status::kOptimal);
    check_kkt(p, r);
    const double dx = (r.x - v).norm() / (1.0 + v.norm());
    worst = std::max(worst, dx);
    worst_iterations = std::max(worst_iterations, r.iterations);
    CHECK(dx <= 1e-9);
    CHECK(r.active_count <= qp::kN);
  }
  std::printf("\n  7..40 rows active at one vertex: |x - v| <= %.1e, worst iterations %d\n", worst,
              worst_iterations);
}

TEST(QpDegenerate, ZeroTinyAndHugeRows) {
  Gen g(3);
  qp::Workspace w;
  qp::Result r0;
  qp::Result r;
  double worst = 0.0;
  for (int trial = 0; trial < trials(200); ++trial) {
    const qp::Problem p = g.feasible(12);
    CHECK(qp::solve(p, w, r0) == qp::Status::kOptimal);
    qp::Problem d;
    d.G = p.G;
    d.a = p.a;
    d.add(Vec::Zero(), 0.0);  // 0 <= 0: always true
    std::array<double, qp::kMaxConstraints> scale{};
    for (int i = 0; i < p.m; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const double s = (i % 3 == 0) ? 1e-150 : (i % 3 == 1 ? 1e150 : 1e-300);
      scale[static_cast<std::size_t>(d.m)] = s;
      d.add(s * p.c[ui], s * p.b[ui]);
    }
    d.add(Vec::Zero(), 1.0);  // 0 <= 1
    d.add(1e-320 * Vec::Unit(2), 1.0);  // subnormal row: x3 <= 1e320, always true for finite x
    CHECK(qp::solve(d, w, r) == qp::Status::kOptimal);
    const double dx = (r.x - r0.x).norm() / (1.0 + r0.x.norm());
    worst = std::max(worst, dx);
    CHECK(dx <= 1e-10);
    // Multipliers scale inversely with the rows.
    for (int i = 0; i < p.m; ++i) {
      const double l0 = r0.lambda[static_cast<std::size_t>(i)];
      const double l = r.lambda[static_cast<std::size_t>(i + 1)] * scale[static_cast<std::size_t>(i + 1)];
      CHECK(std::abs(l - l0) <= 1e-8 * (1.0 + l0));
    }
    DOUBLES_EQUAL(0.0, r.lambda[0], 0.0);
  }
  std::printf("\n  rows scaled by 1e-150 / 1e150 / 1e-300, zero rows: |dx| <= %.1e\n", worst);
}

TEST(QpDegenerate, OpposingRowsMakeAnEquality) {
  qp::Problem p;
  p.a = Vec::Constant(1.0);
  Vec c;
  c << 1, 2, 3, -1, 0, 0.5;
  p.add(c, 2.0);
  p.add(-c, -2.0);
  p.add(2.0 * c, 4.0);  // the same plane again
  qp::Workspace w;
  qp::Result r;
  CHECK(qp::solve(p, w, r) == qp::Status::kOptimal);
  DOUBLES_EQUAL(2.0, c.dot(r.x), 1e-13);
  check_kkt(p, r);
  CHECK_EQUAL(1, r.active_count);
  // min 1/2 |x|^2 + 1^T x on c^T x = 2: x = -1 + mu c, mu = (2 + sum c) / |c|^2.
  const Vec expect = -Vec::Ones() + (2.0 + c.sum()) / c.squaredNorm() * c;
  CHECK((r.x - expect).norm() <= 1e-13);
}

// =============================================================================================

TEST_GROUP(QpBudget){};

TEST(QpBudget, NoAllocationsAroundSolve) {
  const std::vector<qp::Problem> ps = problems(11, 300, 128);
  const std::vector<qp::Problem> small = problems(12, 300, 8);
  qp::Workspace w;
  qp::Result r;
  int optimal = 0;
  ivpf::test::AllocStats stats;
  {
    ivpf::test::AllocScope scope;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      optimal += qp::solve(ps[i], w, r) == qp::Status::kOptimal ? 1 : 0;
      optimal += qp::solve(small[i], w, r) == qp::Status::kOptimal ? 1 : 0;
    }
    qp::Problem bad = ps[0];
    bad.G(0, 0) = -1.0;
    optimal += qp::solve(bad, w, r) == qp::Status::kInvalidInput ? 1 : 0;
    stats = scope.stats();
  }
  std::printf("\n  600 solves (m = 128 and 8) + 1 invalid: %llu allocations\n",
              static_cast<unsigned long long>(stats.allocations));
  CHECK(ivpf::test::alloc_counting_available());
  CHECK_EQUAL(601, optimal);
  CHECK_EQUAL(0U, stats.allocations);
  CHECK_EQUAL(0U, stats.bytes);
}

TEST(QpBudget, IterationCountsStayFarBelowTheDefaultBound) {
  qp::Workspace w;
  qp::Result r;
  int worst = 0;
  for (int m : {8, 32, 128}) {
    int worst_m = 0;
    long total = 0;
    for (const qp::Problem& p : problems(static_cast<std::uint64_t>(1000 + m), trials(1000), m)) {
      CHECK(qp::solve(p, w, r) == qp::Status::kOptimal);
      worst_m = std::max(worst_m, r.iterations);
      total += r.iterations;
    }
    std::printf("\n  m = %3d: iterations mean %.2f, worst %d", m, static_cast<double>(total) / trials(1000), worst_m);
    worst = std::max(worst, worst_m);
  }
  std::printf("\n");
  // Observed: 42 for m = 128 (docs/safety.md). A regression bound, an eighth of the default budget.
  CHECK(worst <= 64);
  CHECK(worst <= qp::kDefaultMaxIterations / 8);
}

TEST(QpBudget, RunningOutOfIterationsLeavesAFiniteIterate) {
  Gen g(8);
  qp::Workspace w;
  qp::Result full;
  qp::Result r;
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const qp::Problem p = g.feasible(64);
    CHECK(qp::solve(p, w, full) == qp::Status::kOptimal);
    if (full.iterations < 2) {
      continue;
    }
    const int budget = full.iterations - 1;
    CHECK(qp::solve(p, w, r, budget) == qp::Status::kMaxIterations);
    CHECK_EQUAL(budget, r.iterations);
    CHECK(r.x.allFinite());
    // The iterate satisfies the constraints it holds active.
    for (int k = 0; k < r.active_count; ++k) {
      const auto i = static_cast<std::size_t>(r.active[static_cast<std::size_t>(k)]);
      CHECK(std::abs(p.c[i].dot(r.x) - p.b[i]) <= 1e-9 * (std::abs(p.b[i]) + p.c[i].norm() * (1.0 + r.x.norm())));
    }
    STRCMP_EQUAL("max_iterations", qp::to_string(r.status));
    ++checked;
  }
  CHECK(checked > 100);
  // Zero iterations: the unconstrained minimiser, if it is not feasible, is reported as such.
  const qp::Problem p = g.feasible(64);
  CHECK(qp::solve(p, w, r, 0) == qp::Status::kMaxIterations);
  CHECK((r.x + p.G.llt().solve(p.a)).norm() <= 1e-12 * (1.0 + r.x.norm()));
  STRCMP_EQUAL("optimal", qp::to_string(qp::Status::kOptimal));
}
