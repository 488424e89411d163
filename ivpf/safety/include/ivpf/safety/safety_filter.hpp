#pragma once
// ivpf::safety::SafetyFilter: the safety layer under the potential field (docs/safety.md). It can only make
// the field's command safer. Every cycle it projects the field's joint velocities onto the set
// of commands that keep every link-obstacle pair able to stop before contact:
//
//   minimise   (qdot - qdot_field)^T W (qdot - qdot_field)
//   subject to n_i^T J_i(O_i) qdot - n_i^T v_obs,i <= xi (d_i - d_s) / (d_in - d_s)   for every
//              (body, obstacle) pair with d_i < d_in      (velocity damper, Faverjon & Tournassoud)
//              n_k^T (J_a(A_k) - J_b(B_k)) qdot <= xi_s (d_k - d_s) / (d_in,s - d_s)  for every self
//              pair (bodies a, b of the arm, kinematics::Model::self_pairs) and every moving body
//              against the mounting plane (b: the plane, J_b = 0) with d_k < d_in,s
//              joint position, speed and acceleration limits (boxes on qdot)
//
// n_i: unit normal from the arm's closest point O_i towards the obstacle; d_i the pair's signed
// distance; d_in the influence distance; d_s the stopping distance; xi the damper's gain (the
// approach speed allowed at d_in); W = J_v^T J_v + l^2 J_w^T J_w + mu I weighs the deviation as
// the tool's twist would (J the tool Jacobian). Solved by safety::qp (dual active set), fixed size,
// bounded iterations, no heap. When the limits leave no command, it is solved again without the
// acceleration limits (the drives ramp anyway); when even that set is empty, the layer brings the
// arm to a controlled stop: each joint's previous command ramped to zero at the braking limit.
#include <array>
#include <cstdint>

#include "ivpf/controller.hpp"
#include "ivpf/safety/qp.hpp"

namespace ivpf::safety {

struct SafetyParameters {
  double influence_distance = 0.15;  // d_in [m]: pairs closer than this are constrained
  double stopping_distance = 0.005;  // d_s [m]: where the allowed approach speed reaches zero
  double gain = 0.30;                // xi [m/s]: approach speed allowed at d_in
  double reaction_time_s = 0.012;    // T_r: cycle + bus + drive latency (3 periods at 250 Hz)
  double point_decel = 1.0;          // a_s [m/s^2]: braking of the arm's closest point
  // The arm against itself and the mounting plane: the same damper with its own influence
  // distance d_in,s and gain xi_s (the same d_s, T_r and a_s, and validate()'s same two rules).
  double self_influence_distance = 0.06;  // d_in,s [m]
  double self_gain = 0.12;                // xi_s [m/s]
  // validate() requires d_in - d_s >= xi T_r + xi^2 / (2 a_s) and xi^2 / (d_in - d_s) <= a_s:
  // a pair obeying its damper anywhere in [d_s, d_in] can be stopped before it comes closer
  // than d_s, and following the damper never asks for more than a_s (docs/safety.md).
  double joint_accel = 4.0;          // [rad/s^2] the drives' acceleration limit (0: none)
  double brake_decel = 4.0;          // [rad/s^2] joint deceleration of the controlled stop
  double angular_length = 0.10;      // l [m] in W
  double joint_weight = 0.01;        // mu [m^2] in W
  int max_iterations = 256;          // QP iteration bound
  bool enabled = true;               // (last: the struct packs without padding holes)
  bool evade = true;                 // no command meets every row: weakened rows (true) or stop (false)
};

// The one table of the safety layer's parameter names (as config and scenario files spell them,
// without the "safety." prefix): sets `name` to `value` (flags: 0 or 1; max_iterations rounded).
// Returns false for an unknown name or a non-finite value.
bool set_safety_parameter(SafetyParameters& p, const char* name, double value) noexcept;
// Reads `name` back (flags as 0/1). Returns false for an unknown name.
bool get_safety_parameter(const SafetyParameters& p, const char* name, double& value) noexcept;
// The names set_safety_parameter() takes, nullptr-terminated.
const char* const* safety_parameter_names() noexcept;

// nullptr when usable, else what is wrong (naming the field as the config files spell it).
const char* validate(const SafetyParameters& p) noexcept;

enum class SafetyOutcome : std::uint8_t {
  kPassed = 0,     // the field's command was already safe
  kProjected,      // the command was changed to the nearest safe one
  kAccelRelaxed,   // ... found only without the acceleration limits
  kEvade,          // no command meets every row: the rows weakened by the largest shares of the
                   // movers' approach (alpha) and of the retreat from pairs inside d_s (beta)
                   // that leave one (docs/safety.md)
  kStop,           // no safe command and evade off: controlled stop
  kSolverFailure,  // the solver failed (iteration bound, bad numbers): controlled stop
};
const char* to_string(SafetyOutcome o) noexcept;

struct SafetyResult {
  SafetyOutcome outcome = SafetyOutcome::kPassed;
  int pairs = 0;             // (body, obstacle) pairs constrained
  int self_pairs = 0;        // self and mounting-plane pairs constrained (of `pairs`)
  int active = 0;            // constraints active at the solution
  int iterations = 0;
  double min_slack = 0.0;    // smallest b_i - c_i^T qdot over the pair rows (m/s), after filtering
  double evade_share = 1.0;   // kEvade: the share alpha of the movers' approach speeds matched (else 1)
  double retreat_share = 1.0; // kEvade: the share beta of the retreat asked by pairs inside d_s (else 1)
  int limiting_obstacle = -1;  // index into StepInput::obstacles of the most active pair (-1: none,
                               // or a self or mounting-plane pair)
};

class SafetyFilter {
 public:
  // Filters `nominal` (the field's command) into `qdot`. data.kin and data.bodies must hold the
  // configuration in.q (ivpf::step leaves them there); `previous` is the command sent last cycle
  // (the acceleration limits and the controlled stop start from it); dt the cycle period [s].
  SafetyResult filter(const SafetyParameters& sp, const Model& model, const Data& data, const StepInput& in,
                      const kinematics::JointVector& nominal, const kinematics::JointVector& previous, double dt,
                      kinematics::JointVector& qdot) noexcept;

 private:
  struct Pair {
    double distance = 0.0;
    int body = 0;
    int obstacle = 0;       // -1: a self or cell pair
    int other = world::kPlane;  // a self pair's second body (>= 0), or a cell element (world::cell_element)
    Vec3 point = Vec3::Zero();
    Vec3 point_other = Vec3::Zero();
    Vec3 normal = Vec3::UnitX();
  };
  static constexpr int kMaxPairs =
      kinematics::kMaxBodies * kMaxObstacles + kinematics::kMaxSelfPairs +
      kinematics::kMaxBodies * (1 + world::kMaxCellShapes + world::kMaxZones);
  static constexpr int kBoxRows = 2 * kinematics::kDof;
  static constexpr int kMaxPairRows = qp::kMaxConstraints - kBoxRows;
  static constexpr int kEvadeBisections = 10;  // the movers' share alpha to 1/1024

  // The stages of filter() (safety_filter.cpp), in order: the pairs, the objective, the joint
  // boxes, the damper rows, the projection (with the helpers below), the evasion.
  int collect_pairs(const SafetyParameters& sp, const Model& model, const Data& data, const StepInput& in) noexcept;
  int collect_self_pairs(const SafetyParameters& sp, const Model& model, const Data& data, int np) noexcept;
  void set_objective(const SafetyParameters& sp, const Data& data, const kinematics::JointVector& nominal) noexcept;
  bool joint_boxes(const SafetyParameters& sp, const Model& model, const StepInput& in,
                   const kinematics::JointVector& previous, double dt) noexcept;
  void damper_rows(const SafetyParameters& sp, const Model& model, const Data& data, const StepInput& in,
                   int np) noexcept;
  int add_pair_rows(int np, double alpha, double beta) noexcept;
  void add_boxes(int pair_rows, bool with_accel) noexcept;
  bool inside(const kinematics::JointVector& x) const noexcept;
  void report_slack(int np, const kinematics::JointVector& x, SafetyResult& r) const noexcept;
  bool solve_shares(const SafetyParameters& sp, int np, double alpha, double beta) noexcept;
  template <typename Solve>
  bool largest_share(Solve&& solve, kinematics::JointVector& qdot, SafetyResult& r, double& share) noexcept;
  bool evade(const SafetyParameters& sp, int np, kinematics::JointVector& qdot, SafetyResult& r) noexcept;

  std::array<Pair, kMaxPairs> pairs_{};
  std::array<qp::Vec, kMaxPairRows> rows_{};  // every pair's damper row, redundant ones included;
                                              // its bound is damper_ + closing_
  std::array<double, kMaxPairRows> damper_{};    // xi (d - d_s) / (d_in - d_s): the row's static part
  std::array<double, kMaxPairRows> closing_{};   // n^T v_obs: the obstacle's own part (< 0: it approaches)
  std::array<double, kMaxPairRows> reach_{};     // sum |c_k| max(|lo_k|, |hi_k|) over the speed boxes
  std::array<double, kinematics::kDof> lo_{};        // the joint boxes without ...
  std::array<double, kinematics::kDof> hi_{};
  std::array<double, kinematics::kDof> lo_accel_{};  // ... and with the acceleration limits
  std::array<double, kinematics::kDof> hi_accel_{};
  qp::Problem problem_;
  qp::Workspace work_;
  qp::Result result_;
};

}  // namespace ivpf::safety
