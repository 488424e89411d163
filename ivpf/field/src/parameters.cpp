#include <cmath>
#include <cstring>

#include "ivpf/named_fields.hpp"
#include "ivpf/parameters.hpp"

namespace ivpf {

Parameters table1() noexcept {
  Parameters p;
  // Table 1 of the paper: zeta, k, m, n, a, b, r.
  p.zeta = 0.1;
  p.k = 0.01;
  p.m = 5.0;
  p.n = 10.0;
  p.a = 2.0;
  p.b = 5.0;
  p.r = 200.0;
  return p;
}

Parameters tuned() noexcept {
  Parameters p;  // the defaults in parameters.hpp are the tuned set
  return p;
}

Parameters paper() noexcept {
  Parameters p = table1();  // zeta 0.1, m 5, n 10, b 5, r 200 kept (docs/ivpf.md, "The paper set")
  // Eq. (10): cruise speed zeta * s = 0.17 m/s, the tuned set's (with s = rho_g0 = 0.049, zeta 0.1
  // gives 4.9 mm/s). The linear region shrinks to half the 1 cm arrival tolerance, where zeta = 0.1
  // moves the tool point at 0.5 mm/s at its edge: the last centimetre is covered at cruise speed.
  p.s = 1.7;
  p.rho_g0 = 0.005;
  // m a = 0.38 (the tuned set's) instead of 10: the far/near ratio e^(m a pi) of a static
  // obstacle's repulsion is 3.3 instead of 4.4e13. a, not m, is changed: m also weights sigma_d,
  // where Table 1's m b = 25 is already the tuned set's 24.
  p.a = 0.076;
  // k [m^4/s]: the tuned set's value; Table 1's 0.01 read in m, cm or mm is 0.01, 1e-10 or 1e-14.
  p.k = 5.75e-9;
  return p;
}

bool parameter_set(const char* name, Parameters& out) noexcept {
  if (name == nullptr) return false;
  if (std::strcmp(name, "tuned") == 0) out = tuned();
  else if (std::strcmp(name, "table1") == 0) out = table1();
  else if (std::strcmp(name, "paper") == 0) out = paper();
  else if (std::strcmp(name, "vpf") == 0) out = vpf_baseline();
  else return false;
  return true;
}

Parameters vpf_baseline() noexcept {
  Parameters p = tuned();
  // Eqs. (1)-(8) have no direction factor to strengthen the repulsion, so the VPF gets its own
  // gains: the smallest k (searched over 2e-8..2e-6) with which it touches no obstacle in the
  // paper's experiments, and zeta = 1 (eq. 3 is linear: 0.36 m/s at the start of experiment A).
  p.k = 2e-6;
  p.zeta = 1.0;
  p.vpf = true;
  p.orientation = OrientationMode::kNone;
  p.tangential = false;
  return p;
}


namespace {

constexpr NamedField<Parameters> kNamed[] = {
    {"zeta", &Parameters::zeta},
    {"rho_g0", &Parameters::rho_g0},
    {"s", &Parameters::s},
    {"zeta_a", &Parameters::zeta_a},
    {"max_angular_speed", &Parameters::max_angular_speed},
    {"k", &Parameters::k},
    {"m", &Parameters::m},
    {"n", &Parameters::n},
    {"a", &Parameters::a},
    {"b", &Parameters::b},
    {"r", &Parameters::r},
    {"rho_01", &Parameters::rho_01},
    {"rho_02", &Parameters::rho_02},
    {"v_obs0", &Parameters::v_obs0},
    {"max_exponent", &Parameters::max_exponent},
    {"rho_min", &Parameters::rho_min},
    {"max_repulsive_speed", &Parameters::max_repulsive_speed},
    {"v_static_epsilon", &Parameters::v_static_epsilon},
    {"mu", &Parameters::mu},
    {"delta", &Parameters::delta},
    {"wall_margin", &Parameters::wall_margin},
    {"tangent_advance", &Parameters::tangent_advance},
    {"trigger_margin", &Parameters::trigger_margin},
    {"tangent_activation", &Parameters::tangent_activation},
    {"tangent_reach", &Parameters::tangent_reach},
    {"attraction_weight_tangential", &Parameters::attraction_weight_tangential},
    {"min_tangent_height", &Parameters::min_tangent_height},
    {"tangent_max_reach", &Parameters::tangent_max_reach},
    {"k_const", &Parameters::k_const},
    {"d_threshold", &Parameters::d_threshold},
    {"d_threshold_point", &Parameters::d_threshold_point},
    {"vpf_damping", &Parameters::vpf_damping},
    {"joint_margin", &Parameters::joint_margin},
    {"limit_gain", &Parameters::limit_gain},
    {"speed_scale", &Parameters::speed_scale},
    {"max_joint_speed", &Parameters::max_joint_speed},
};

constexpr FieldNames kNameList{kNamed};

}  // namespace

// Any number is taken (validate() judges the set); the safety and route tables refuse non-finite ones.
bool set_parameter(Parameters& p, const char* name, double value) noexcept {
  if (name == nullptr) {
    return false;
  }
  for (const NamedField<Parameters>& f : kNamed) {
    if (std::strcmp(name, f.name) == 0) {
      p.*f.number = value;
      return true;
    }
  }
  return false;
}

bool get_parameter(const Parameters& p, const char* name, double& value) noexcept {
  return get_named(kNamed, p, name, value);
}

const char* const* parameter_names() noexcept { return kNameList.names; }

namespace {

// One choice parameter: its spellings, in the order of the enum's values.
struct ChoiceParameter {
  const char* name;
  const char* const* values;  // nullptr-terminated, index = enum value
  int (*get)(const Parameters&) noexcept;
  void (*set)(Parameters&, int) noexcept;
};

// The one spelling of each value (parameters.hpp lists them); the readers and writers of scenario
// files and of the firmware's configuration all go through these.
constexpr const char* kOrientationValues[] = {"none", "point_at_target", "full", nullptr};
constexpr const char* kAngularLawValues[] = {"euler_xyz", "rotation_vector", nullptr};
constexpr const char* kOriginValues[] = {"arm_point", "obstacle_point", nullptr};

constexpr ChoiceParameter kChoices[] = {
    {"orientation", kOrientationValues,
     [](const Parameters& p) noexcept { return static_cast<int>(p.orientation); },
     [](Parameters& p, int v) noexcept { p.orientation = static_cast<OrientationMode>(v); }},
    {"angular_law", kAngularLawValues,
     [](const Parameters& p) noexcept { return static_cast<int>(p.angular_law); },
     [](Parameters& p, int v) noexcept { p.angular_law = static_cast<AngularLaw>(v); }},
    {"theta_rob_tar_origin", kOriginValues,
     [](const Parameters& p) noexcept { return static_cast<int>(p.theta_rob_tar_origin); },
     [](Parameters& p, int v) noexcept { p.theta_rob_tar_origin = static_cast<TargetAngleOrigin>(v); }},
};

constexpr const char* kChoiceNames[] = {"orientation", "angular_law", "theta_rob_tar_origin", nullptr};
// A spelling's index is its enum value.
static_assert(static_cast<int>(OrientationMode::kPointAtTarget) == 1 &&
              static_cast<int>(OrientationMode::kFullOrientation) == 2 &&
              static_cast<int>(AngularLaw::kRotationVector) == 1 &&
              static_cast<int>(TargetAngleOrigin::kObstaclePoint) == 1);
static_assert(sizeof(kChoiceNames) / sizeof(kChoiceNames[0]) ==
              sizeof(kChoices) / sizeof(kChoices[0]) + 1);

const ChoiceParameter* find_choice(const char* name) noexcept {
  if (name == nullptr) {
    return nullptr;
  }
  for (const ChoiceParameter& c : kChoices) {
    if (std::strcmp(name, c.name) == 0) {
      return &c;
    }
  }
  return nullptr;
}

}  // namespace

bool set_choice_parameter(Parameters& p, const char* name, const char* value) noexcept {
  const ChoiceParameter* c = find_choice(name);
  if (c == nullptr || value == nullptr) {
    return false;
  }
  for (int i = 0; c->values[i] != nullptr; ++i) {
    if (std::strcmp(value, c->values[i]) == 0) {
      c->set(p, i);
      return true;
    }
  }
  return false;
}

const char* get_choice_parameter(const Parameters& p, const char* name) noexcept {
  const ChoiceParameter* c = find_choice(name);
  return c == nullptr ? nullptr : c->values[c->get(p)];
}

const char* const* choice_parameter_values(const char* name) noexcept {
  const ChoiceParameter* c = find_choice(name);
  return c == nullptr ? nullptr : c->values;
}

const char* const* choice_parameter_names() noexcept { return kChoiceNames; }

namespace {
bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0.0; }
bool finite_pos(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

const char* validate(const Parameters& p) noexcept {
  if (!finite_pos(p.zeta)) return "zeta must be finite and > 0";
  if (!finite_pos(p.rho_g0)) return "rho_g0 must be finite and > 0";
  if (!std::isfinite(p.s)) return "s must be finite (negative: use rho_g0)";
  if (!finite_nonneg(p.zeta_a)) return "zeta_a must be finite and >= 0";
  if (!finite_nonneg(p.max_angular_speed)) return "max_angular_speed must be >= 0";
  if (!finite_nonneg(p.k)) return "k must be finite and >= 0";
  if (p.theta_rob_tar_origin != TargetAngleOrigin::kArmPoint &&
      p.theta_rob_tar_origin != TargetAngleOrigin::kObstaclePoint)
    return "theta_rob_tar_origin must be arm_point or obstacle_point";
  if (!finite_nonneg(p.m)) return "m must be finite and >= 0";
  if (!finite_nonneg(p.n)) return "n must be finite and >= 0";
  if (!finite_nonneg(p.a)) return "a must be finite and >= 0";
  if (!finite_nonneg(p.b)) return "b must be finite and >= 0";
  if (!finite_nonneg(p.r)) return "r (1/V_ref) must be finite and >= 0";
  if (!finite_pos(p.rho_01)) return "rho_01 must be finite and > 0";
  if (!(std::isfinite(p.rho_02) && p.rho_02 >= p.rho_01)) return "rho_02 must be >= rho_01";
  if (!finite_pos(p.v_obs0)) return "v_obs0 must be finite and > 0";
  if (!finite_pos(p.max_exponent) || p.max_exponent > 700.0)
    return "max_exponent must be in (0, 700]";
  if (!finite_pos(p.rho_min) || p.rho_min >= p.rho_01) return "rho_min must be in (0, rho_01)";
  if (!finite_nonneg(p.max_repulsive_speed)) return "max_repulsive_speed must be >= 0";
  if (!finite_nonneg(p.v_static_epsilon)) return "v_static_epsilon must be >= 0";
  if (!finite_nonneg(p.mu)) return "mu must be finite and >= 0";
  if (!finite_nonneg(p.delta)) return "delta must be finite and >= 0";
  if (!finite_nonneg(p.wall_margin)) return "wall_margin must be finite and >= 0";
  if (!std::isfinite(p.tangent_advance)) return "tangent_advance must be finite";
  if (!finite_nonneg(p.trigger_margin)) return "trigger_margin must be finite and >= 0";
  if (!finite_nonneg(p.tangent_activation)) return "tangent_activation must be >= 0";
  if (!finite_pos(p.tangent_reach)) return "tangent_reach must be > 0";
  if (!(std::isfinite(p.attraction_weight_tangential) && p.attraction_weight_tangential >= 0.0 &&
        p.attraction_weight_tangential <= 1.0))
    return "attraction_weight_tangential must be in [0, 1]";
  if (!std::isfinite(p.min_tangent_height)) return "min_tangent_height must be finite";
  if (!finite_pos(p.tangent_max_reach)) return "tangent_max_reach must be > 0";
  if (!finite_pos(p.k_const)) return "k_const must be finite and > 0";
  if (!(std::isfinite(p.d_threshold) && p.d_threshold >= 0.0 && p.d_threshold < 1.5707963))
    return "d_threshold must be in [0, pi/2)";
  if (!(std::isfinite(p.d_threshold_point) && p.d_threshold_point >= 0.0 &&
        p.d_threshold_point < 1.5707963))
    return "d_threshold_point must be in [0, pi/2)";
  if (!finite_nonneg(p.vpf_damping)) return "vpf_damping must be >= 0";
  if (!finite_nonneg(p.joint_margin)) return "joint_margin must be >= 0";
  if (!finite_pos(p.limit_gain)) return "limit_gain must be > 0";
  if (!(std::isfinite(p.speed_scale) && p.speed_scale > 0.0 && p.speed_scale <= 1.0))
    return "speed_scale must be in (0, 1]";
  if (!finite_nonneg(p.max_joint_speed)) return "max_joint_speed must be >= 0";
  return nullptr;
}

}  // namespace ivpf
