#pragma once
// Every parameter of the IVPF controller (and of the plain VPF baseline), with the equation of
// the paper it belongs to. Table 1 of the paper is one named set; see docs/ivpf.md for what each
// set does in the paper's experiments.

namespace ivpf {

// How the attractive angular velocity (eq. 11) chooses the direction B the hand turns to.
enum class OrientationMode {
  kNone,             // no angular attraction (plain VPF, eq. 5 with w_att = 0: hold orientation)
  kPointAtTarget,    // A = hand approach axis z6, B = joint-6 actuator -> target direction
  kFullOrientation,  // the target carries an orientation; the error rotation is R_t * R^T
};

// How the error rotation becomes an angular velocity.
enum class AngularLaw {
  kEulerXyz,        // the paper: Euler XYZ angles of the error rotation (eq. 11)
  kRotationVector,  // axis * angle (log map), identical to first order, exact for large errors
};

// Which point the vector to the target starts from in theta_rob_tar (eq. 13; docs/ivpf.md,
// "The angles"). Both measure the angle from n_hat (obstacle -> arm); they differ in the second
// vector. The paper prints "the angle between O_jP_j and O_jT" with O_j on the arm; read with
// the labels swapped (O_j the obstacle's point), both printed angle definitions agree with the text.
enum class TargetAngleOrigin {
  kArmPoint,       // n_hat and O_j -> T (O_j on the arm)
  kObstaclePoint,  // n_hat and P_j -> T (P_j on the obstacle: the labels swapped)
};

// The defaults are the "tuned" set: found by a seeded random search over the paper's five
// experiments in simulation (scenarios/paper_*.yaml), scored on arrival, collisions, clearance
// and time; docs/ivpf.md ("Parameter sets") gives the search and what each set does.
struct Parameters {
  // --- Attraction, eqs. (9)-(10) -----------------------------------------------------------
  double zeta = 3.5;    // zeta [1/s]: attractive gain (linear region)
  double rho_g0 = 0.049;  // rho_g0 [m]: switch from linear to constant speed
  // s [m]: the constant-speed region gives |v| = zeta * s; s = rho_g0 makes v continuous at
  // rho_g0. A negative value means "use rho_g0" (the default).
  double s = -1.0;
  // --- Attractive angular velocity, eq. (11) ------------------------------------------------
  OrientationMode orientation = OrientationMode::kPointAtTarget;
  AngularLaw angular_law = AngularLaw::kEulerXyz;
  double zeta_a = 3.0;  // zeta_a [1/s]
  double max_angular_speed = 1.0;  // [rad/s] saturation of w_att (0 = none)

  // --- Repulsion, eqs. (12)-(21) ------------------------------------------------------------
  double k = 5.75e-9;    // k: repulsive gain
  TargetAngleOrigin theta_rob_tar_origin = TargetAngleOrigin::kArmPoint;  // eq. (13)
  double m = 2.0;     // m: order of the exponential factor
  double n = 10.0;    // n: exponent of eq. (13)
  double a = 0.19;     // a: weight of theta_rob_tar, eq. (13)
  double b = 12.0;     // b: weight of V_obs * theta_rob_Vobs, eq. (14)
  double r = 200.0;   // r = 1 / V_ref [s/m], eq. (13)
  double rho_01 = 0.13;  // rho_01 [m]: range of action of a static obstacle, eq. (21)
  double rho_02 = 0.35;  // rho_02 [m]: range of action of a fast obstacle
  double v_obs0 = 0.1;   // V_obs0 [m/s]: speed at which the range reaches rho_02
  // Numerical safety: the exponent m * (sigma_s + sigma_d) is clamped to this value (the
  // gradient of the clamped part is then zero). Table 1 literally reaches 31.4 (e^31 = 4e13).
  double max_exponent = 30.0;
  // Distances at or below this are treated as this (eq. 12 is singular at rho_b = 0).
  double rho_min = 0.002;
  // Upper bound of the repulsive linear speed of one (link, obstacle) pair [m/s] (0 = none).
  double max_repulsive_speed = 0.0;
  // Below this V_obs [m/s] an obstacle is static for eq. (21) (V_obs = 0 branch).
  double v_static_epsilon = 1e-9;

  // --- Tangential velocity, eq. (22) --------------------------------------------------------
  bool tangential = true;
  double mu = 0.9;             // mu [1/s]
  double delta = 0.045;         // delta [m/s]
  double wall_margin = 0.103;   // expansion of the box's side boundary [m]
  // P_tan: the apex of the expanded boundary on the end effector's side, moved towards the back
  // side by the expanded box's thickness plus this much (0: the back apex) [m].
  double tangent_advance = 0.05;
  // The mode starts when the wall separates the end effector from the target and the straight
  // segment between them meets the wall's plane within its extent grown by this [m] (about the
  // hand's half width plus clearance: the hand cannot slip past an edge closer than that).
  double trigger_margin = 0.07;
  double tangent_activation = 0.30;  // start only when the end effector is this close to the box
  double tangent_reach = 0.03;       // end when the end effector is this close to P_tan [m]
  double attraction_weight_tangential = 0.053;  // weight of v_att while tangential is active
  double min_tangent_height = 0.05;  // P_tan candidates below this z [m] are rejected (table)
  double tangent_max_reach = 0.85;   // ... and those farther than this from the shoulder point

  // --- Damped least squares, eqs. (24)-(26) --------------------------------------------------
  // lambda = k_const / (tan(d_threshold + c) + k_const) while d_threshold + c < pi/2, else 0.
  // c of the 6x6 tool Jacobian is |det J| (median 0.009 over the J2N6S200's workspace, 5th
  // percentile 0.0005); c of a 3 x i link-point Jacobian is a volume of another unit (median
  // 0.05), so the point solves have their own threshold (docs/ivpf.md, "damping").
  double k_const = 10.0;                  // k_const
  double d_threshold = 1.5668;            // d_threshold [rad], tool: damping ends at c = 0.004
  double d_threshold_point = 1.5628;      // link points: damping ends at c = 0.008
  // Plain VPF has no singularity strategy; this fixed damping only keeps eq. (7) finite.
  double vpf_damping = 1e-4;

  // --- Limits --------------------------------------------------------------------------------
  double joint_margin = 0.035;   // [rad] kept from every position limit
  double limit_gain = 4.0;       // [1/s] speed towards a limit <= gain * remaining distance
  double speed_scale = 1.0;      // fraction of the model's joint speed limits used
  double max_joint_speed = 0.0;  // [rad/s] extra cap on every joint (0 = none), e.g. 15 deg/s

  // --- Plain VPF baseline, eqs. (1)-(8) ------------------------------------------------------
  bool vpf = false;  // true: linear attraction, no w_att, fixed rho_0 = rho_01, no direction
                     // or velocity factors, no tangential velocity, fixed tiny damping
};

// The paper's Table 1 taken literally (zeta, k, m, n, a, b, r), other values as the defaults.
Parameters table1() noexcept;
// The set this project runs the paper's experiments with (docs/ivpf.md says why).
Parameters tuned() noexcept;
// Table 1 with only what must change for the J2N6S200 in metres (docs/ivpf.md, "The paper set"):
// s and rho_g0 (the cruise speed; neither is in Table 1), a (the scale of m * a) and k.
Parameters paper() noexcept;
// The named sets by name: "tuned", "table1", "paper", "vpf"; false for another name.
bool parameter_set(const char* name, Parameters& out) noexcept;
// Plain VPF with the same gains as tuned() (eqs. 1-8).
Parameters vpf_baseline() noexcept;

// Sets the numeric parameter called `name` (the field's name, e.g. "k", "rho_01",
// "max_joint_speed" in rad/s); false for an unknown name. The one table of names that scenario
// files, the firmware's configuration and the command lines share.
bool set_parameter(Parameters& p, const char* name, double value) noexcept;
// Reads the numeric parameter called `name`; false for an unknown name.
bool get_parameter(const Parameters& p, const char* name, double& value) noexcept;
// The names set_parameter() accepts, nullptr-terminated.
const char* const* parameter_names() noexcept;

// The choice (enum) parameters, by name and their one spelling each (index = enum value):
//   "orientation":          "none" | "point_at_target" | "full"        (OrientationMode)
//   "angular_law":          "euler_xyz" | "rotation_vector"            (AngularLaw)
//   "theta_rob_tar_origin": "arm_point" | "obstacle_point"             (TargetAngleOrigin)
// The one table that scenario files, the firmware's configuration and their writers share
// (firmware/parameter_yaml.hpp reads and writes them; docs/scenarios.md, docs/firmware.md).
// Sets the choice `name` to the spelling `value`; false for an unknown name or spelling.
bool set_choice_parameter(Parameters& p, const char* name, const char* value) noexcept;
// The spelling of the choice `name` in p; nullptr for an unknown name.
const char* get_choice_parameter(const Parameters& p, const char* name) noexcept;
// The spellings the choice `name` accepts, nullptr-terminated; nullptr for an unknown name.
const char* const* choice_parameter_values(const char* name) noexcept;
// The names set_choice_parameter() accepts, nullptr-terminated.
const char* const* choice_parameter_names() noexcept;

// Returns nullptr when every value is finite and in range, else a message naming the field.
const char* validate(const Parameters& p) noexcept;

}  // namespace ivpf
