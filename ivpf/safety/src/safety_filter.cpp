// The safety layer under the potential field (see safety_filter.hpp and docs/safety.md).
#include "ivpf/safety/safety_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "hal/base/enum_names.hpp"
#include "ivpf/named_fields.hpp"

namespace ivpf::safety {

using kinematics::JointVector;

namespace {

constexpr NamedField<SafetyParameters> kSafetyFields[] = {
    {"enabled", &SafetyParameters::enabled},
    {"influence_distance", &SafetyParameters::influence_distance},
    {"gain", &SafetyParameters::gain},
    {"stopping_distance", &SafetyParameters::stopping_distance},
    {"reaction_time_s", &SafetyParameters::reaction_time_s},
    {"point_decel", &SafetyParameters::point_decel},
    {"self_influence_distance", &SafetyParameters::self_influence_distance},
    {"self_gain", &SafetyParameters::self_gain},
    {"joint_accel", &SafetyParameters::joint_accel},
    {"brake_decel", &SafetyParameters::brake_decel},
    {"angular_length", &SafetyParameters::angular_length},
    {"joint_weight", &SafetyParameters::joint_weight},
    {"max_iterations", &SafetyParameters::max_iterations},
    {"evade", &SafetyParameters::evade},
};
constexpr FieldNames kSafetyNames{kSafetyFields};

}  // namespace

const char* const* safety_parameter_names() noexcept { return kSafetyNames.names; }

bool set_safety_parameter(SafetyParameters& p, const char* name, double value) noexcept {
  return set_named(kSafetyFields, p, name, value, 1e6);
}

bool get_safety_parameter(const SafetyParameters& p, const char* name, double& value) noexcept {
  return get_named(kSafetyFields, p, name, value);
}

namespace {

// What check_damper() says of each of its three rules.
struct DamperMessages {
  const char* span;   // influence distance not above d_s
  const char* stop;   // the stop from the damper's speed does not fit
  const char* decel;  // following the damper needs more than point_decel
};

constexpr DamperMessages kDamperMessages{
    "safety.stopping_distance: must be below influence_distance",
    "safety: influence_distance - stopping_distance must cover the stop from the damper's speed "
    "(gain * reaction_time_s + gain^2 / (2 point_decel))",
    "safety: following the damper would need more than point_decel (gain^2 / (influence_distance - "
    "stopping_distance) > point_decel)"};

constexpr DamperMessages kSelfDamperMessages{
    "safety.stopping_distance: must be below self_influence_distance",
    "safety: self_influence_distance - stopping_distance must cover the stop from the self damper's speed "
    "(self_gain * reaction_time_s + self_gain^2 / (2 point_decel))",
    "safety: following the self damper would need more than point_decel (self_gain^2 / "
    "(self_influence_distance - stopping_distance) > point_decel)"};

// The two rules of a damper with influence distance `influence` and gain `gain` (safety_filter.hpp):
// d_in - d_s >= xi T_r + xi^2 / (2 a_s) and xi^2 / (d_in - d_s) <= a_s. nullptr when both hold.
const char* check_damper(const SafetyParameters& p, double influence, double gain, const DamperMessages& m) noexcept {
  const double span = influence - p.stopping_distance;
  if (!(span > 0.0)) return m.span;
  if (span < gain * p.reaction_time_s + gain * gain / (2.0 * p.point_decel)) return m.stop;
  if (gain * gain / span > p.point_decel) return m.decel;
  return nullptr;
}

}  // namespace

const char* validate(const SafetyParameters& p) noexcept {
  if (!(p.influence_distance > 0.0 && p.influence_distance <= 1.0)) return "safety.influence_distance: must be in (0, 1] m";
  if (!(p.gain > 0.0 && p.gain <= 2.0)) return "safety.gain: must be in (0, 2] m/s";
  if (!(p.stopping_distance >= 0.0)) return "safety.stopping_distance: must be >= 0";
  if (!(p.reaction_time_s >= 0.0 && p.reaction_time_s <= 1.0)) return "safety.reaction_time_s: must be in [0, 1] s";
  if (!(p.point_decel > 0.0)) return "safety.point_decel: must be > 0";
  if (!(p.joint_accel >= 0.0)) return "safety.joint_accel: must be >= 0 (0: no acceleration limits)";
  if (!(p.brake_decel > 0.0)) return "safety.brake_decel: must be > 0";
  if (!(p.angular_length >= 0.0)) return "safety.angular_length: must be >= 0";
  if (!(p.joint_weight > 0.0)) return "safety.joint_weight: must be > 0 (keeps W positive definite)";
  if (p.max_iterations < 1 || p.max_iterations > 10000) return "safety.max_iterations: must be in [1, 10000]";
  if (!(p.self_influence_distance > 0.0 && p.self_influence_distance <= 1.0)) {
    return "safety.self_influence_distance: must be in (0, 1] m";
  }
  if (!(p.self_gain > 0.0 && p.self_gain <= 2.0)) return "safety.self_gain: must be in (0, 2] m/s";
  if (const char* why = check_damper(p, p.self_influence_distance, p.self_gain, kSelfDamperMessages)) return why;
  if (const char* why = check_damper(p, p.influence_distance, p.gain, kDamperMessages)) return why;
  return nullptr;
}

const char* to_string(SafetyOutcome o) noexcept {
  static constexpr hal::EnumNames<SafetyOutcome::kSolverFailure> kNames{
      "passed", "projected", "projected without acceleration limits",
      "evading (movers faster than the arm: static rows kept, movers matched in part)",
      "controlled stop (no safe command)", "controlled stop (solver failure)"};
  return kNames.name(o);
}

namespace {

// The controlled stop: each joint's previous command ramped towards zero at the braking limit.
void brake(const SafetyParameters& sp, const JointVector& previous, double dt, JointVector& qdot) noexcept {
  const double step = sp.brake_decel * dt;
  for (int j = 0; j < kinematics::kDof; ++j) {
    const double v = std::isfinite(previous[j]) ? previous[j] : 0.0;
    qdot[j] = v > step ? v - step : (v < -step ? v + step : 0.0);
  }
}

}  // namespace

// The stages of SafetyFilter::filter, in the order it runs them.

// Stage 1, the pairs: every (body, obstacle) pair within the influence distance, bounding spheres
// first, exact distances for the rest (the field's own results reused where it computed them). More
// pairs than rows: the closest are kept.
int SafetyFilter::collect_pairs(const SafetyParameters& sp, const Model& model, const Data& data,
                                const StepInput& in) noexcept {
  const double d_in = sp.influence_distance;
  int np = 0;
  const int nobs = std::clamp(in.num_obstacles, 0, kMaxObstacles);
  for (int j = 0; j < nobs; ++j) {
    const Obstacle& ob = in.obstacles[static_cast<std::size_t>(j)];
    const world::Bound ob_bound = world::bound_of(ob.shape);
    for (int b = 0; b < model.robot.num_bodies; ++b) {
      const world::Bound& bb = data.arm.bound[static_cast<std::size_t>(b)];
      // |c_b - c_o| - r_b - r_o >= d_in, compared squared (no square root per pair).
      const double reach = d_in + bb.radius + ob_bound.radius;
      if ((bb.center - ob_bound.center).squaredNorm() >= reach * reach) continue;
      // The field's step computed most of these pairs this cycle (Data::pairs): read in place.
      const geometry::DistanceResult* known = data.pairs.find(b, j, ob.shape);
      geometry::DistanceResult fresh;
      if (known == nullptr) {
        fresh = geometry::distance(data.arm.shape[static_cast<std::size_t>(b)], ob.shape);
      }
      const geometry::DistanceResult& d = known != nullptr ? *known : fresh;
      if (d.status == geometry::DistanceStatus::kInvalidInput || d.status == geometry::DistanceStatus::kDegenerateInput ||
          !std::isfinite(d.distance) || !d.normal.allFinite()) {
        continue;  // the field reports the broken obstacle (StepStatus::kDistanceFailure)
      }
      if (d.distance >= d_in) continue;
      Pair& pr = pairs_[static_cast<std::size_t>(np++)];
      pr.distance = d.distance;
      pr.body = b;
      pr.obstacle = j;
      pr.other = world::kPlane;
      pr.point = d.point_a;
      pr.normal = d.normal;
    }
  }
  return np;
}

// Stage 1b, the arm's own pairs: the model's self pairs and every moving body against the cell's
// elements (mounting plane, shapes, zones; world::cell_applies), within the self influence distance (bounding spheres first), after the np obstacle pairs.
// More pairs than rows, obstacles' and these together: the closest are kept.
int SafetyFilter::collect_self_pairs(const SafetyParameters& sp, const Model& model, const Data& data,
                                     int np) noexcept {
  const double d_in = sp.self_influence_distance;
  auto keep = [&](int a, int b, const geometry::DistanceResult& d) {
    if (!std::isfinite(d.distance) || !d.normal.allFinite() || d.distance >= d_in ||
        d.status == geometry::DistanceStatus::kInvalidInput || d.status == geometry::DistanceStatus::kDegenerateInput) {
      return;
    }
    Pair& pr = pairs_[static_cast<std::size_t>(np++)];
    pr.distance = d.distance;
    pr.body = a;
    pr.obstacle = -1;
    pr.other = b;
    pr.point = d.point_a;
    pr.point_other = d.point_b;
    pr.normal = d.normal;
  };
  const kinematics::Model& robot = model.robot;
  for (int i = 0; i < robot.num_self_pairs; ++i) {
    const kinematics::SelfPair& p = robot.self_pairs[static_cast<std::size_t>(i)];
    const world::Bound& ba = data.arm.bound[static_cast<std::size_t>(p.a)];
    const world::Bound& bb = data.arm.bound[static_cast<std::size_t>(p.b)];
    const double reach = d_in + ba.radius + bb.radius;
    if ((ba.center - bb.center).squaredNorm() >= reach * reach) continue;
    keep(p.a, p.b, world::self_pair_distance(robot, data.arm, i).result);
  }
  const int elements = world::cell_elements(model.cell);
  for (int e = 0; e < elements && np < kMaxPairs; ++e) {
    const int element = world::cell_element(model.cell, e);
    for (int b = 0; b < data.arm.count && np < kMaxPairs; ++b) {
      if (!world::cell_applies(robot, model.cell, element, b)) continue;
      if (world::cell_gap_bound(model.cell, element, data.arm.bound[static_cast<std::size_t>(b)]) >= d_in) continue;
      keep(b, element, world::cell_distance(model.cell, element, data.arm.shape[static_cast<std::size_t>(b)]));
    }
  }
  if (np > kMaxPairRows) {
    std::nth_element(pairs_.begin(), pairs_.begin() + kMaxPairRows, pairs_.begin() + np,
                     [](const Pair& a, const Pair& b) { return a.distance < b.distance; });
    np = kMaxPairRows;
  }
  return np;
}

// Stage 2, the objective: W = J_v^T J_v + l^2 J_w^T J_w + mu I; 1/2 x^T W x - (W qdot_field)^T x.
void SafetyFilter::set_objective(const SafetyParameters& sp, const Data& data, const JointVector& nominal) noexcept {
  const kinematics::Jacobian& jt = data.jac_tool;
  qp::Mat w = jt.topRows<3>().transpose() * jt.topRows<3>();
  w.noalias() += (sp.angular_length * sp.angular_length) * (jt.bottomRows<3>().transpose() * jt.bottomRows<3>());
  w.diagonal().array() += sp.joint_weight;
  problem_.G = w;
  problem_.a = -(w * nominal);
}

// Stage 3, the joint boxes: speed limits, position limits (as the field's: approach speed to a
// limit at most limit_gain times what is left) and, from the previous command, the acceleration
// limits. Returns false when the acceleration boxes leave some joint no command.
bool SafetyFilter::joint_boxes(const SafetyParameters& sp, const Model& model, const StepInput& in,
                               const JointVector& previous, double dt) noexcept {
  const Parameters& p = model.params;
  bool accel_fits = true;
  for (int j = 0; j < kinematics::kDof; ++j) {
    const kinematics::JointLimit& lim = model.robot.limits[static_cast<std::size_t>(j)];
    double vmax = p.speed_scale * lim.max_speed;
    if (p.max_joint_speed > 0.0) vmax = std::min(vmax, p.max_joint_speed);
    double l = -vmax;
    double h = vmax;
    if (!lim.continuous) {
      h = std::min(h, p.limit_gain * std::max(0.0, lim.upper - p.joint_margin - in.q[j]));
      l = std::max(l, -p.limit_gain * std::max(0.0, in.q[j] - (lim.lower + p.joint_margin)));
    }
    lo_[static_cast<std::size_t>(j)] = l;
    hi_[static_cast<std::size_t>(j)] = h;
    if (sp.joint_accel > 0.0) {
      const double prev = std::isfinite(previous[j]) ? previous[j] : 0.0;
      const double la = std::max(l, prev - sp.joint_accel * dt);
      const double ha = std::min(h, prev + sp.joint_accel * dt);
      lo_accel_[static_cast<std::size_t>(j)] = la;
      hi_accel_[static_cast<std::size_t>(j)] = ha;
      if (la > ha) accel_fits = false;
    }
  }
  return accel_fits;
}

namespace {

// n^T J_v(point) over the joints that move `link` (the others give 0): column c of J_v is
// z_c x (point - o_c) (kinematics::point_jacobian's linear rows), dotted with n. Written out as
// scalars: n . (z x r) without the cross product stored and reloaded. Added to `row` times `sign`.
void add_normal_row(const Data& data, int link, const Vec3& point, const Vec3& normal, double sign,
                    qp::Vec& row) noexcept {
  const double n0 = normal.x();
  const double n1 = normal.y();
  const double n2 = normal.z();
  for (int c = 0; c < link; ++c) {
    const auto cc = static_cast<std::size_t>(c);
    const Vec3& z = data.kin.axis_world[cc];
    const double r0 = point.x() - data.kin.axis_origin[cc].x();
    const double r1 = point.y() - data.kin.axis_origin[cc].y();
    const double r2 = point.z() - data.kin.axis_origin[cc].z();
    row[c] += sign * ((z.y() * r2 - z.z() * r1) * n0 + (z.z() * r0 - z.x() * r2) * n1 + (z.x() * r1 - z.y() * r0) * n2);
  }
}

}  // namespace

// Stage 4, the damper rows: per pair n^T J_v(point) (a self pair: n^T (J_a(A) - J_b(B)), the rate
// at which the two bodies close), its static part xi (d - d_s) / (d_in - d_s) (self and plane
// pairs: xi_s, d_in,s), the obstacle's part n^T v_obs, and what any command inside the speed boxes
// can give the row.
void SafetyFilter::damper_rows(const SafetyParameters& sp, const Model& model, const Data& data, const StepInput& in,
                               int np) noexcept {
  const double d_s = sp.stopping_distance;
  auto link_of = [&model](int body) {
    return std::clamp(model.robot.bodies[static_cast<std::size_t>(body)].link, 0, kinematics::kDof);
  };
  for (int i = 0; i < np; ++i) {
    const Pair& pr = pairs_[static_cast<std::size_t>(i)];
    const auto ii = static_cast<std::size_t>(i);
    qp::Vec row = qp::Vec::Zero();
    int link = link_of(pr.body);
    add_normal_row(data, link, pr.point, pr.normal, 1.0, row);
    if (pr.obstacle >= 0) {
      const Vec3& v_obs = in.obstacles[static_cast<std::size_t>(pr.obstacle)].velocity;
      damper_[ii] = sp.gain * (pr.distance - d_s) / (sp.influence_distance - d_s);
      closing_[ii] = pr.normal.dot(v_obs);
    } else {
      if (pr.other >= 0) {  // a self pair: the second body's rate too (a cell element does not move)
        const int other = link_of(pr.other);
        add_normal_row(data, other, pr.point_other, pr.normal, -1.0, row);
        link = std::max(link, other);
      }
      damper_[ii] = sp.self_gain * (pr.distance - d_s) / (sp.self_influence_distance - d_s);
      closing_[ii] = 0.0;
    }
    rows_[ii] = row;
    // sum |c_k| max(|lo_k|, |hi_k|)
    double reach = 0.0;
    for (int k = 0; k < link; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      reach += std::abs(row[k]) * std::max(std::abs(lo_[kk]), std::abs(hi_[kk]));
    }
    reach_[ii] = reach;
  }
}

// The pair rows into the QP, each bound weakened by the shares alpha (the movers' approach) and
// beta (the retreat from pairs inside d_s); alpha = beta = 1 is the damper itself, g + v:
//   b(alpha, beta) = (g >= 0 ? g : beta g) + (v < 0 ? alpha v : v)
// A row that no command inside the joint boxes can violate (reach <= b) is redundant: the QP's
// solution lies in the boxes, so leaving it out changes nothing but the work. It still counts for
// the slack reported. Returns the number of rows added.
int SafetyFilter::add_pair_rows(int np, double alpha, double beta) noexcept {
  problem_.m = 0;
  for (int i = 0; i < np; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    const double g = damper_[ii];
    const double v = closing_[ii];
    const double rhs = (g >= 0.0 ? g : beta * g) + (v < 0.0 ? alpha * v : v);
    if (!(reach_[ii] <= rhs)) problem_.add(rows_[ii], rhs);
  }
  return problem_.m;
}

// The joint boxes after the pair_rows pair rows, with or without the acceleration limits.
void SafetyFilter::add_boxes(int pair_rows, bool with_accel) noexcept {
  problem_.m = pair_rows;
  for (int j = 0; j < kinematics::kDof; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    const double l = with_accel ? lo_accel_[jj] : lo_[jj];
    const double h = with_accel ? hi_accel_[jj] : hi_[jj];
    qp::Vec e = qp::Vec::Zero();
    e[j] = 1.0;
    problem_.add(e, h);
    problem_.add(-e, -l);
  }
}

// True when x meets every row of the problem as it stands.
bool SafetyFilter::inside(const JointVector& x) const noexcept {
  for (int i = 0; i < problem_.m; ++i) {
    if (problem_.c[static_cast<std::size_t>(i)].dot(x) > problem_.b[static_cast<std::size_t>(i)]) return false;
  }
  return true;
}

// The smallest slack damper + closing - row . x over the np pairs (redundant ones included) and the
// obstacle of the pair that has it, into r.
void SafetyFilter::report_slack(int np, const JointVector& x, SafetyResult& r) const noexcept {
  double s = std::numeric_limits<double>::infinity();
  int arg = -1;
  for (int i = 0; i < np; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    const double si = damper_[ii] + closing_[ii] - rows_[ii].dot(x);
    if (si < s) {
      s = si;
      arg = i;
    }
  }
  r.min_slack = s;
  r.limiting_obstacle = arg >= 0 ? std::max(-1, pairs_[static_cast<std::size_t>(arg)].obstacle) : -1;
}

// Solves the problem with the pair rows weakened by (alpha, beta) and the speed boxes; true when
// it has a finite optimum (in result_).
bool SafetyFilter::solve_shares(const SafetyParameters& sp, int np, double alpha, double beta) noexcept {
  add_boxes(add_pair_rows(np, alpha, beta), false);
  return qp::solve(problem_, work_, result_, sp.max_iterations) == qp::Status::kOptimal && result_.x.allFinite();
}

// The largest share in [0, 1] for which solve(share) succeeds, given that it fails at 1, by
// bisection; false if it fails at 0 too. qdot and r's counts are those of the last success.
template <typename Solve>
bool SafetyFilter::largest_share(Solve&& solve, JointVector& qdot, SafetyResult& r, double& share) noexcept {
  if (!solve(0.0)) return false;
  qdot = result_.x;
  r.iterations = result_.iterations;
  r.active = result_.active_count;
  double lo_share = 0.0;
  double hi_share = 1.0;
  for (int k = 0; k < kEvadeBisections; ++k) {
    const double mid = 0.5 * (lo_share + hi_share);
    if (solve(mid)) {
      lo_share = mid;
      qdot = result_.x;
      r.iterations = result_.iterations;
      r.active = result_.active_count;
    } else {
      hi_share = mid;
    }
  }
  share = lo_share;
  return true;
}

// Stage 6, when no command meets every row (docs/safety.md, "When no command is safe"): the rows
// are weakened by the two shares of add_pair_rows, found by bisection, instead of giving up the
// command:
// 1. Movers faster than the arm can retreat: beta = 1 (every static part whole), the largest common
//    share alpha of the movers' approach speeds that the speed boxes can still match. alpha = 0 is
//    the static problem, which the arm at rest meets while every pair is beyond d_s.
// 2. If even that is empty (a pair already inside d_s, the arm unable to leave it fast enough):
//    alpha = 0 and the largest share beta of the retreat the pairs inside d_s ask for. beta = 0
//    asks only that no such pair comes closer, which the arm at rest always meets; every other pair
//    keeps its damper. So the layer never commands an approach a damper forbids; the controlled
//    stop remains for a solver failure, or with evade off.
// True (outcome kEvade, qdot set) when a share was found.
bool SafetyFilter::evade(const SafetyParameters& sp, int np, JointVector& qdot, SafetyResult& r) noexcept {
  bool found = largest_share([&](double a) { return solve_shares(sp, np, a, 1.0); }, qdot, r, r.evade_share);
  if (!found) {
    r.evade_share = 0.0;
    found = largest_share([&](double b) { return solve_shares(sp, np, 0.0, b); }, qdot, r, r.retreat_share);
  }
  if (found) r.outcome = SafetyOutcome::kEvade;
  return found;
}

// NOLINTNEXTLINE(bugprone-exception-escape): fixed-size Eigen and variant reads only.
SafetyResult SafetyFilter::filter(const SafetyParameters& sp, const Model& model, const Data& data,
                                  const StepInput& in, const JointVector& nominal, const JointVector& previous,
                                  double dt, JointVector& qdot) noexcept {
  SafetyResult r;
  r.min_slack = std::numeric_limits<double>::infinity();
  if (!nominal.allFinite() || !(dt > 0.0)) {
    brake(sp, previous, dt > 0.0 ? dt : 0.0, qdot);
    r.outcome = SafetyOutcome::kSolverFailure;
    return r;
  }
  const int n_obstacle = collect_pairs(sp, model, data, in);
  const int np = collect_self_pairs(sp, model, data, n_obstacle);
  r.pairs = np;
  r.self_pairs = 0;
  for (int i = 0; i < np; ++i) r.self_pairs += pairs_[static_cast<std::size_t>(i)].obstacle < 0 ? 1 : 0;
  set_objective(sp, data, nominal);
  const bool accel_fits = joint_boxes(sp, model, in, previous, dt);
  damper_rows(sp, model, data, in, np);

  // Stage 5, the projection. The field's command already inside every constraint is passed
  // unchanged (the paper's behaviour wherever the layer is inactive); else the QP, then without
  // the acceleration limits (asked for but leaving no command), then the evasion.
  const int pair_rows = add_pair_rows(np, 1.0, 1.0);
  const bool with_accel = sp.joint_accel > 0.0 && accel_fits;
  add_boxes(pair_rows, with_accel);
  if (inside(nominal)) {
    qdot = nominal;
    report_slack(np, qdot, r);
    return r;
  }
  qp::Status st = qp::solve(problem_, work_, result_, sp.max_iterations);
  r.outcome = with_accel || !(sp.joint_accel > 0.0) ? SafetyOutcome::kProjected : SafetyOutcome::kAccelRelaxed;
  if (st == qp::Status::kInfeasible && with_accel) {
    add_boxes(pair_rows, false);
    st = qp::solve(problem_, work_, result_, sp.max_iterations);
    r.outcome = SafetyOutcome::kAccelRelaxed;
  }
  if (st == qp::Status::kInfeasible && sp.evade) {
    if (evade(sp, np, qdot, r)) {
      report_slack(np, qdot, r);
      return r;
    }
    st = qp::Status::kInfeasible;
  }
  r.iterations = result_.iterations;
  r.active = result_.active_count;
  if (st != qp::Status::kOptimal || !result_.x.allFinite()) {
    r.outcome = st == qp::Status::kInfeasible ? SafetyOutcome::kStop : SafetyOutcome::kSolverFailure;
    brake(sp, previous, dt, qdot);
  } else {
    qdot = result_.x;
  }
  report_slack(np, qdot, r);
  return r;
}

}  // namespace ivpf::safety
