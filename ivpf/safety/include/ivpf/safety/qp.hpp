#pragma once
// A small real-time strictly convex QP solver for the safety layer:
//
//     minimise 1/2 x^T G x + a^T x   subject to   c_i^T x <= b_i,  i = 0..m-1,   x in R^6,
//
// by the dual active-set method of Goldfarb & Idnani (1983), "A numerically stable dual method for
// solving strictly convex quadratic programs", Math. Programming 27, 1-33. It starts at the
// unconstrained minimiser, adds the most violated constraint at each outer step and keeps the
// factorisation J = L^-T Q, J^T N_A = [R; 0] (G = L L^T, N_A the active normals) up to date with
// Givens rotations. Fixed size, no heap, noexcept. docs/safety.md, "The QP solver", is the
// specification (tolerances, iteration bound, what x is when it fails).
#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace ivpf::safety::qp {

inline constexpr int kN = 6;
inline constexpr int kMaxConstraints = 128;
inline constexpr int kDefaultMaxIterations = 4 * kMaxConstraints;

// A constraint i is taken as satisfied when c_i^T x - b_i <= kFeasibilityTol * (|b_i| +
// |c_i|_2 (|x|_inf + |x0|_inf)), x0 the unconstrained minimiser: relative to the size of the
// terms compared, so the test is invariant to scaling a row, the problem or the units of x.
inline constexpr double kFeasibilityTol = 1e-10;
// A new normal n is taken as linearly dependent on the active ones when the part of G^-1/2 n
// orthogonal to them is shorter than kDependenceTol * |G^-1/2 n|.
inline constexpr double kDependenceTol = 1e-12;
// G is rejected (kInvalidInput) when it is not symmetric to kSymmetryTol * max|G_ij|, or when a
// Cholesky pivot L_jj^2 is not above kPositiveDefiniteTol * max_j G_jj (condition number beyond
// about 1e12).
inline constexpr double kSymmetryTol = 1e-9;
inline constexpr double kPositiveDefiniteTol = 1e-12;

using Vec = Eigen::Matrix<double, kN, 1>;
using Mat = Eigen::Matrix<double, kN, kN>;

struct Problem {
  Mat G = Mat::Identity();  // symmetric positive definite
  Vec a = Vec::Zero();
  std::array<Vec, kMaxConstraints> c{};  // rows: c[i]^T x <= b[i]
  std::array<double, kMaxConstraints> b{};
  int m = 0;

  // Appends c_i^T x <= b_i; false (and nothing changed) when all kMaxConstraints are in use.
  bool add(const Vec& ci, double bi) noexcept;
};

enum class Status : std::uint8_t {
  kOptimal,
  kInfeasible,     // no x satisfies the constraints (r.violated names the one that cannot be added)
  kMaxIterations,  // the iteration budget ran out before the optimum was reached
  kInvalidInput    // NaN/inf, m outside [0, kMaxConstraints], G not symmetric positive definite
};
const char* to_string(Status s) noexcept;

struct Result {
  // kOptimal: the minimiser. kInfeasible / kMaxIterations: the last iterate of the dual method,
  // i.e. the minimiser of the objective with the constraints in `active` held as equalities
  // (a partial step may have moved it part of the way towards the constraint being added); always
  // finite, feasible for `active`, possibly violating others. kInvalidInput: zero.
  Vec x = Vec::Zero();
  Status status = Status::kInvalidInput;
  int iterations = 0;    // steps taken (each adds or drops one constraint)
  int active_count = 0;  // <= kN: the active constraints are linearly independent
  std::array<int, kN> active{};                  // indices of the active constraints, -1 past active_count
  std::array<double, kMaxConstraints> lambda{};  // multipliers, >= 0, 0 for inactive
  double objective = 0.0;                        // 1/2 x^T G x + a^T x at x
  int violated = -1;                             // kInfeasible: the constraint that could not be added
};

// All scratch of solve(), sized once. Contents on return are of no use to the caller.
struct Workspace {
  Mat L = Mat::Zero();  // G = L L^T
  Mat J = Mat::Zero();  // L^-T Q: J J^T = G^-1, J^T N_A = [R; 0]
  Mat R = Mat::Zero();  // upper triangular, active_count x active_count used
  Vec x0 = Vec::Zero();  // unconstrained minimiser -G^-1 a
  Vec d = Vec::Zero();   // J^T n_p
  Vec z = Vec::Zero();   // primal step direction
  Vec r = Vec::Zero();   // R^-1 d_1: change of the active multipliers per unit step
  std::array<double, kN + 1> u{};  // multipliers of the active set (+ the one being added), normalised rows
  std::array<int, kN> active{};
  using Column = Eigen::Matrix<double, kMaxConstraints, 1>;
  Eigen::Matrix<double, kN, kMaxConstraints> N = decltype(N)::Zero();  // columns n_i = -c_i / |c_i|
  Column e = Column::Zero();        // -b_i / |c_i|: rows in the n_i^T x >= e_i form
  Column e_tol = Column::Zero();    // kFeasibilityTol |e_i|
  Column skip = Column::Zero();     // +inf for active and ignored rows, else 0
  Column slack = Column::Zero();    // n_i^T x - e_i + tolerance + skip: violated when < 0
  std::array<double, kMaxConstraints> norm{};  // |c_i|, 0 for a row that is ignored (always satisfied)
};

// Solves p into r using w as scratch. max_iterations bounds the number of add/drop steps (the
// work is O(max_iterations * (m + kN^2)) flops); max_iterations < 0 is invalid input. Nothing
// allocates, nothing throws.
Status solve(const Problem& p, Workspace& w, Result& r,
             int max_iterations = kDefaultMaxIterations) noexcept;

}  // namespace ivpf::safety::qp
