// The way round: arm world, IK, RRT-Connect and the route follower (see route.hpp, docs/route.md).
#include "ivpf/route.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>
#include <variant>

namespace ivpf {

using kinematics::JointVector;
using kinematics::kDof;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr double kLimitMargin = 0.02;  // [rad] the planner keeps this inside the position limits
constexpr int kMaxRefinedGoals = 4;    // null-space clearance refinements per plan

std::size_t at(int i) { return static_cast<std::size_t>(i); }

constexpr const char* kRouteNames[] = {
    "enabled",    "stall_time_s", "stall_progress",   "retry_s",           "clearance",
    "extend_step", "goal_bias",   "max_samples",      "ik_attempts",       "shortcut_rounds",
    "gain",       "lookahead",    "finish_tolerance", "abandon_deviation", "max_speed",
    "planner_latency_s", nullptr};

// splitmix64: small, fast, and the same sequence on every platform.
std::uint64_t splitmix(std::uint64_t& s) noexcept {
  s += 0x9E3779B97F4A7C15ULL;
  std::uint64_t z = s;
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

double inf_norm(const JointVector& v) noexcept { return v.cwiseAbs().maxCoeff(); }

}  // namespace

const char* const* route_parameter_names() noexcept { return kRouteNames; }

bool set_route_parameter(RouteParameters& p, const char* name, double value) noexcept {
  if (name == nullptr || !std::isfinite(value)) return false;
  const std::string_view n(name);
  auto as_int = [&](int& field) {
    if (!(std::abs(value) < 1e9)) return false;
    field = static_cast<int>(std::lround(value));
    return true;
  };
  if (n == "enabled") p.enabled = value != 0.0;
  else if (n == "stall_time_s") p.stall_time_s = value;
  else if (n == "stall_progress") p.stall_progress = value;
  else if (n == "retry_s") p.retry_s = value;
  else if (n == "clearance") p.clearance = value;
  else if (n == "extend_step") p.extend_step = value;
  else if (n == "goal_bias") p.goal_bias = value;
  else if (n == "max_samples") return as_int(p.max_samples);
  else if (n == "ik_attempts") return as_int(p.ik_attempts);
  else if (n == "shortcut_rounds") return as_int(p.shortcut_rounds);
  else if (n == "gain") p.gain = value;
  else if (n == "lookahead") p.lookahead = value;
  else if (n == "finish_tolerance") p.finish_tolerance = value;
  else if (n == "abandon_deviation") p.abandon_deviation = value;
  else if (n == "max_speed") p.max_speed = value;
  else if (n == "planner_latency_s") p.planner_latency_s = value;
  else return false;
  return true;
}

bool get_route_parameter(const RouteParameters& p, const char* name, double& value) noexcept {
  if (name == nullptr) return false;
  const std::string_view n(name);
  if (n == "enabled") value = p.enabled ? 1.0 : 0.0;
  else if (n == "stall_time_s") value = p.stall_time_s;
  else if (n == "stall_progress") value = p.stall_progress;
  else if (n == "retry_s") value = p.retry_s;
  else if (n == "clearance") value = p.clearance;
  else if (n == "extend_step") value = p.extend_step;
  else if (n == "goal_bias") value = p.goal_bias;
  else if (n == "max_samples") value = p.max_samples;
  else if (n == "ik_attempts") value = p.ik_attempts;
  else if (n == "shortcut_rounds") value = p.shortcut_rounds;
  else if (n == "gain") value = p.gain;
  else if (n == "lookahead") value = p.lookahead;
  else if (n == "finish_tolerance") value = p.finish_tolerance;
  else if (n == "abandon_deviation") value = p.abandon_deviation;
  else if (n == "max_speed") value = p.max_speed;
  else if (n == "planner_latency_s") value = p.planner_latency_s;
  else return false;
  return true;
}

const char* validate(const RouteParameters& p) noexcept {
  if (!(p.stall_time_s > 0.0)) return "route.stall_time_s: must be > 0 s";
  if (!(p.stall_progress > 0.0)) return "route.stall_progress: must be > 0 m";
  if (!(p.retry_s >= 0.0)) return "route.retry_s: must be >= 0 s";
  if (!(p.clearance > 0.0 && p.clearance <= 0.2)) return "route.clearance: must be in (0, 0.2] m";
  if (!(p.extend_step > 0.0 && p.extend_step <= 2.0)) return "route.extend_step: must be in (0, 2] rad";
  if (!(p.goal_bias >= 0.0 && p.goal_bias < 1.0)) return "route.goal_bias: must be in [0, 1)";
  if (p.max_samples < 1 || p.max_samples > 1000000) return "route.max_samples: must be in [1, 1e6]";
  if (p.ik_attempts < 1 || p.ik_attempts > 1000) return "route.ik_attempts: must be in [1, 1000]";
  if (p.shortcut_rounds < 0 || p.shortcut_rounds > 100000) return "route.shortcut_rounds: must be in [0, 1e5]";
  if (!(p.gain > 0.0)) return "route.gain: must be > 0 1/s";
  if (!(p.lookahead > 0.0)) return "route.lookahead: must be > 0 rad";
  if (!(p.finish_tolerance > 0.0)) return "route.finish_tolerance: must be > 0 rad";
  if (!(p.abandon_deviation > p.finish_tolerance)) return "route.abandon_deviation: must exceed finish_tolerance";
  if (!(p.max_speed >= 0.0)) return "route.max_speed: must be >= 0 (0: the field's limits)";
  if (!(p.planner_latency_s >= 0.0)) return "route.planner_latency_s: must be >= 0 s";
  return nullptr;
}

const char* to_string(RouteStatus s) noexcept {
  switch (s) {
    case RouteStatus::kFound:
      return "found";
    case RouteStatus::kNoGoal:
      return "no collision-free goal configuration";
    case RouteStatus::kStartBlocked:
      return "start in contact or outside the joint limits";
    case RouteStatus::kNoPath:
      return "no path within the sample budget";
    case RouteStatus::kTooLong:
      return "route longer than the waypoint table";
    case RouteStatus::kInvalidInput:
      return "invalid request";
  }
  return "?";
}

const char* to_string(FollowStatus s) noexcept {
  switch (s) {
    case FollowStatus::kIdle:
      return "idle";
    case FollowStatus::kFollowing:
      return "following";
    case FollowStatus::kFinished:
      return "finished";
    case FollowStatus::kAbandoned:
      return "abandoned";
  }
  return "?";
}

// --- ArmWorld ---------------------------------------------------------------------------------

std::array<double, kDof> lever_arms(const kinematics::Model& m) noexcept {
  std::array<double, kDof> lever{};
  for (int bi = 0; bi < m.num_bodies; ++bi) {
    const kinematics::LinkBody& b = m.bodies[at(bi)];
    const double extent = b.shape == kinematics::BodyShape::kCapsule ? std::max(b.a.norm(), b.b.norm()) + b.radius
                                                                      : b.a.norm() + b.half_extents.norm();
    for (int i = 1; i <= b.link; ++i) {
      double reach = extent;
      for (int k = i; k <= b.link; ++k) {
        const kinematics::DhRow& row = m.dh[at(k - 1)];
        reach += std::hypot(row.a, row.d);
      }
      lever[at(i - 1)] = std::max(lever[at(i - 1)], reach);
    }
  }
  return lever;
}

// NOLINTNEXTLINE(bugprone-exception-escape): variant copies of fixed-size Eigen members only.
bool ArmWorld::set(const Model& model, const Obstacle* obstacles, int count) noexcept {
  model_ = &model;
  lever_ = ivpf::lever_arms(model.robot);
  count_ = 0;
  bool all = true;
  const int n = obstacles == nullptr ? 0 : std::clamp(count, 0, kMaxObstacles);
  for (int j = 0; j < n; ++j) {
    const geometry::Shape& s = obstacles[j].shape;  // NOLINT(cppcoreguidelines-pro-bounds-pointer-arithmetic)
    if (geometry::validate(s) != geometry::DistanceStatus::kOk) {
      all = false;
      continue;
    }
    obstacles_[at(count_)] = s;
    bounds_[at(count_)] = bound_of(s);
    ++count_;
  }
  return all;
}

bool ArmWorld::in_limits(const JointVector& q, double margin) const noexcept {
  return model_ != nullptr && kinematics::within_limits(model_->robot, q, margin);
}

// NOLINTNEXTLINE(bugprone-exception-escape): see set().
double ArmWorld::clearance(const JointVector& q) noexcept {
  if (model_ == nullptr || !q.allFinite()) return -kInf;
  ++checks_;
  kinematics::forward_kinematics(model_->robot, q, data_.kin);
  update_link_bodies(*model_, data_);
  double d_min = kInf;
  for (int b = 0; b < model_->robot.num_bodies; ++b) {
    const Bound& bb = data_.body_bounds[at(b)];
    for (int j = 0; j < count_; ++j) {
      const Bound& ob = bounds_[at(j)];
      // A bound farther than the closest pair so far cannot lower the minimum.
      if ((bb.center - ob.center).norm() - bb.radius - ob.radius >= d_min) continue;
      const geometry::DistanceResult r = geometry::distance(data_.bodies[at(b)], obstacles_[at(j)]);
      const double d = std::isfinite(r.distance) && r.status != geometry::DistanceStatus::kInvalidInput &&
                               r.status != geometry::DistanceStatus::kDegenerateInput
                           ? r.distance
                           : -kInf;
      d_min = std::min(d_min, d);
    }
  }
  return d_min;
}

bool ArmWorld::motion_valid(const JointVector& a, const JointVector& b, double required, int max_checks) noexcept {
  const JointVector diff = b - a;
  double speed = 0.0;  // bound of any body point's speed per unit of the segment parameter
  for (int i = 0; i < kDof; ++i) speed += std::abs(diff[i]) * lever_[at(i)];
  const double keep = 0.5 * required;
  double t = 0.0;
  for (int k = 0; k < max_checks; ++k) {
    const JointVector q = a + t * diff;
    const double d = in_limits(q, 0.0) ? clearance(q) : -kInf;
    if (!(d > required)) return false;
    if (t >= 1.0 || speed == 0.0) return true;
    const double step = (d - keep) / speed;
    if (!(step > 1e-9)) return false;
    t = std::min(1.0, t + step);
  }
  return false;
}

// --- RoutePlanner -----------------------------------------------------------------------------

double RoutePlanner::next_unit() noexcept {
  return static_cast<double>(splitmix(rng_) >> 11U) * (1.0 / 9007199254740992.0);
}

JointVector RoutePlanner::sample() noexcept {
  JointVector q;
  for (int i = 0; i < kDof; ++i) q[i] = lo_[at(i)] + (hi_[at(i)] - lo_[at(i)]) * next_unit();
  return q;
}

int RoutePlanner::nearest(const Tree& t, const JointVector& q) const noexcept {
  int best = 0;
  double best_d = kInf;
  for (int i = 0; i < t.count; ++i) {
    const double d = (t.nodes[at(i)].q - q).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

RoutePlanner::Extend RoutePlanner::extend(Tree& t, const JointVector& target, double step) noexcept {
  if (t.count >= kMaxTreeNodes) return Extend::kTrapped;
  const int ni = nearest(t, target);
  const Node& near = t.nodes[at(ni)];
  const JointVector diff = target - near.q;
  const double len = inf_norm(diff);
  const bool reach = len <= step;
  const JointVector q = reach ? target : JointVector(near.q + (step / len) * diff);
  if (!world_.motion_valid(near.q, q, near.required)) return Extend::kTrapped;
  Node& n = t.nodes[at(t.count++)];
  n.q = q;
  n.parent = ni;
  n.required = required_full_;
  return reach ? Extend::kReached : Extend::kAdvanced;
}

// NOLINTNEXTLINE(bugprone-exception-escape): fixed-size Eigen and variant copies only.
PlanStats RoutePlanner::plan(const RouteParameters& rp, const Model& model, const PlanRequest& req,
                             std::uint64_t seed, Route& out) noexcept {
  PlanStats st;
  out.count = 0;
  out.request = req.id;
  if (validate(rp) != nullptr || !req.q.allFinite() || !req.target.position.allFinite() ||
      req.num_obstacles < 0 || req.num_obstacles > kMaxObstacles) {
    st.status = RouteStatus::kInvalidInput;
    return st;
  }
  rng_ = seed ^ (0xA0761D6478BD642FULL * (static_cast<std::uint64_t>(req.id) + 1U));
  world_.set(model, req.obstacles.data(), req.num_obstacles);
  const std::uint64_t checks0 = world_.checks();
  required_full_ = rp.clearance;
  const kinematics::Model& m = model.robot;

  // The start: stalled against an obstacle, it is usually closer than the clearance; the edges
  // out of it need only half its own clearance, every later edge the full one.
  st.start_clearance = world_.clearance(req.q);
  if (!world_.in_limits(req.q, 0.0) || !(st.start_clearance > 1e-3)) {
    st.status = RouteStatus::kStartBlocked;
    st.checks = world_.checks() - checks0;
    return st;
  }
  for (int i = 0; i < kDof; ++i) {
    const kinematics::JointLimit& lim = m.limits[at(i)];
    if (lim.continuous) {
      lo_[at(i)] = req.q[i] - kPi;
      hi_[at(i)] = req.q[i] + kPi;
    } else {
      lo_[at(i)] = lim.lower + kLimitMargin;
      hi_[at(i)] = lim.upper - kLimitMargin;
    }
  }
  a_.count = 1;
  a_.nodes[0] = Node{req.q, -1, std::min(rp.clearance, 0.5 * st.start_clearance)};

  // Goals: IK from the start and from random seeds; collision-free (a quarter of the clearance
  // at the goal itself: the hand may have to be near an obstacle there), inside the limits,
  // distinct, the closest to the start first.
  b_.count = 0;
  kinematics::Data kin;
  const Quat* orientation = req.target.has_orientation ? &req.target.orientation : nullptr;
  int refined = 0;
  for (int k = 0; k < rp.ik_attempts; ++k) {
    JointVector q = req.q;
    if (k > 0) {
      for (int i = 0; i < kDof; ++i) {
        // Two seeds in three near the start (+-0.6 rad): goals close to it make short routes.
        q[i] = (k % 3 != 0) ? std::clamp(req.q[i] + 1.2 * (next_unit() - 0.5), lo_[at(i)], hi_[at(i)])
                            : lo_[at(i)] + (hi_[at(i)] - lo_[at(i)]) * next_unit();
      }
    }
    double rot_err = 0.0;
    const double err = ik_descent(m, req.target.position, orientation, kin, q, rot_err);
    if (!(err < 1e-4) || rot_err > 1e-3) continue;
    for (int i = 0; i < kDof; ++i) {
      if (m.limits[at(i)].continuous) q[i] = req.q[i] + kinematics::wrap_angle(q[i] - req.q[i]);
    }
    if (!world_.in_limits(q, kLimitMargin)) continue;
    double c = world_.clearance(q);
    // A position-only target leaves three degrees of freedom: a solution short of the clearance
    // climbs it in the null space (a bounded number per plan: each costs up to 150 x 13 clearance
    // queries), then is polished back onto the target.
    if (orientation == nullptr && c < rp.clearance && refined < kMaxRefinedGoals) {
      ++refined;
      ik_refine_clearance(m, req.target.position, rp.clearance,
                          [this](const JointVector& x) { return world_.clearance(x); }, kin, q);
      const double err2 = ik_descent(m, req.target.position, nullptr, kin, q, rot_err);
      if (!(err2 < 1e-4)) continue;
      for (int i = 0; i < kDof; ++i) {
        if (m.limits[at(i)].continuous) q[i] = req.q[i] + kinematics::wrap_angle(q[i] - req.q[i]);
      }
      if (!world_.in_limits(q, kLimitMargin)) continue;
      c = world_.clearance(q);
    }
    if (!(c > 0.25 * rp.clearance)) continue;
    bool distinct = true;
    for (int g = 0; g < b_.count; ++g) distinct = distinct && inf_norm(b_.nodes[at(g)].q - q) > 0.1;
    if (!distinct) continue;
    const double cost = (q - req.q).norm();
    if (b_.count < kMaxGoals) {
      b_.nodes[at(b_.count++)] = Node{q, -1, std::min(rp.clearance, 0.5 * c)};
    } else {
      int worst = 0;
      for (int g = 1; g < b_.count; ++g) {
        if ((b_.nodes[at(g)].q - req.q).norm() > (b_.nodes[at(worst)].q - req.q).norm()) worst = g;
      }
      if (cost < (b_.nodes[at(worst)].q - req.q).norm()) b_.nodes[at(worst)] = Node{q, -1, std::min(rp.clearance, 0.5 * c)};
    }
  }
  st.goals = b_.count;
  if (b_.count == 0) {
    st.status = RouteStatus::kNoGoal;
    st.checks = world_.checks() - checks0;
    return st;
  }
  std::sort(b_.nodes.begin(), b_.nodes.begin() + b_.count, [&](const Node& x, const Node& y) {
    return (x.q - req.q).squaredNorm() < (y.q - req.q).squaredNorm();
  });

  // One RRT-Connect search per goal (the goals are far apart in joint space: one tree with all of
  // them connects to whichever it meets first, often the farthest), the sample budget shared; the
  // route kept is the one the follower finishes first.
  const int goals = b_.count;
  for (int g = 0; g < goals; ++g) goals_[at(g)] = b_.nodes[at(g)];
  const int budget = std::max(1, rp.max_samples / goals);
  double best_time = kInf;
  RouteStatus failure = RouteStatus::kNoPath;
  for (int g = 0; g < goals; ++g) {
    a_.count = 1;
    b_.count = 1;
    b_.nodes[0] = goals_[at(g)];
    int meet_a = -1;
    int meet_b = -1;
    st.samples += connect(rp, budget, meet_a, meet_b);
    st.nodes += a_.count + b_.count;
    if (meet_a < 0) continue;
    const int n = smooth(rp, model, meet_a, meet_b);
    if (n > kMaxRouteWaypoints) {
      failure = RouteStatus::kTooLong;
      continue;
    }
    const double t = duration(rp, model, n);
    if (t < best_time) {
      best_time = t;
      for (int i = 0; i < n; ++i) out.waypoints[at(i)] = path_[at(i)];
      out.count = n;
    }
  }
  st.checks = world_.checks() - checks0;
  if (out.count == 0) {
    st.status = failure;
    return st;
  }
  for (int i = 1; i < out.count; ++i) st.length += (out.waypoints[at(i)] - out.waypoints[at(i - 1)]).norm();
  st.duration_s = best_time;
  st.status = RouteStatus::kFound;
  return st;
}

// RRT-Connect (Kuffner & LaValle 2000): grow one tree towards a sample, the other towards the new
// node; swap; until they meet. The start tree samples the goal with probability goal_bias.
// Returns the samples drawn; meet_a / meet_b the meeting nodes (-1: none).
int RoutePlanner::connect(const RouteParameters& rp, int budget, int& meet_a, int& meet_b) noexcept {
  Tree* grow = &a_;
  Tree* other = &b_;
  int s = 0;
  while (s < budget) {
    ++s;
    JointVector q_rand = sample();
    if (grow == &a_ && next_unit() < rp.goal_bias) q_rand = b_.nodes[0].q;
    if (extend(*grow, q_rand, rp.extend_step) == Extend::kTrapped) {
      std::swap(grow, other);
      continue;
    }
    const JointVector q_new = grow->nodes[at(grow->count - 1)].q;
    Extend e = Extend::kAdvanced;
    while (e == Extend::kAdvanced) e = extend(*other, q_new, rp.extend_step);
    if (e == Extend::kReached) {
      const int gi = grow->count - 1;
      const int oi = other->count - 1;
      meet_a = grow == &a_ ? gi : oi;
      meet_b = grow == &a_ ? oi : gi;
      return s;
    }
    std::swap(grow, other);
    if (a_.count >= kMaxTreeNodes || b_.count >= kMaxTreeNodes) break;
  }
  return s;
}

// The path into path_ (start tree from its root to the meeting node, then the goal tree to its
// root), shortened by joining two random waypoints straight wherever the motion is valid. An edge
// from the start keeps the start's relaxed clearance, an edge into the goal the goal's, the rest the
// full one. Returns the number of waypoints.
int RoutePlanner::smooth(const RouteParameters& rp, const Model& model, int meet_a, int meet_b) noexcept {
  int n = 0;
  for (int i = meet_a; i >= 0; i = a_.nodes[at(i)].parent) ++n;
  int k = n;
  for (int i = meet_a; i >= 0; i = a_.nodes[at(i)].parent) path_[at(--k)] = a_.nodes[at(i)].q;
  for (int i = b_.nodes[at(meet_b)].parent; i >= 0; i = b_.nodes[at(i)].parent) path_[at(n++)] = b_.nodes[at(i)].q;
  const double start_required = a_.nodes[0].required;
  const double goal_required = std::min(rp.clearance, b_.nodes[0].required);
  for (int r = 0; r < rp.shortcut_rounds && n > 2; ++r) {
    int i = static_cast<int>(next_unit() * n) % n;
    int j = static_cast<int>(next_unit() * n) % n;
    if (i > j) std::swap(i, j);
    if (j - i < 2) continue;
    double need = rp.clearance;
    if (i == 0) need = std::min(need, start_required);
    if (j == n - 1) need = std::min(need, goal_required);
    if (!world_.motion_valid(path_[at(i)], path_[at(j)], need)) continue;
    std::copy(path_.begin() + j, path_.begin() + n, path_.begin() + i + 1);
    n -= j - i - 1;
  }
  // Then between two random points of the path, not only its waypoints: that cuts the corners the
  // waypoints leave (a straight joint-space segment is never slower than the way it replaces). The
  // points are drawn uniformly in the follower's time along the path.
  const double speed_inv[kDof] = {
      1.0 / joint_speed_limit(rp, model, 0), 1.0 / joint_speed_limit(rp, model, 1),
      1.0 / joint_speed_limit(rp, model, 2), 1.0 / joint_speed_limit(rp, model, 3),
      1.0 / joint_speed_limit(rp, model, 4), 1.0 / joint_speed_limit(rp, model, 5)};
  auto seg_time = [&](const JointVector& a, const JointVector& b) {
    double t = 0.0;
    for (int c = 0; c < kDof; ++c) t = std::max(t, std::abs(b[c] - a[c]) * speed_inv[c]);
    return t;
  };
  for (int r = 0; r < rp.shortcut_rounds && n >= 2 && n < static_cast<int>(path_.size()); ++r) {
    double total = 0.0;
    for (int w = 1; w < n; ++w) total += seg_time(path_[at(w - 1)], path_[at(w)]);
    if (!(total > 0.0)) break;
    double s1 = next_unit() * total;
    double s2 = next_unit() * total;
    if (s1 > s2) std::swap(s1, s2);
    // Locate: segment a holds s1 (from path_[a] to path_[a + 1]), segment b holds s2.
    int a = -1;
    int b = -1;
    double ta = 0.0;
    double tb = 0.0;
    double acc = 0.0;
    for (int w = 0; w + 1 < n; ++w) {
      const double len = seg_time(path_[at(w)], path_[at(w + 1)]);
      if (a < 0 && s1 <= acc + len) {
        a = w;
        ta = len > 0.0 ? (s1 - acc) / len : 0.0;
      }
      if (s2 <= acc + len || w + 2 == n) {
        b = w;
        tb = len > 0.0 ? std::min(1.0, (s2 - acc) / len) : 0.0;
        break;
      }
      acc += len;
    }
    if (a < 0 || b <= a) continue;  // one segment: already straight
    const JointVector q1 = path_[at(a)] + ta * (path_[at(a + 1)] - path_[at(a)]);
    const JointVector q2 = path_[at(b)] + tb * (path_[at(b + 1)] - path_[at(b)]);
    double need = rp.clearance;
    if (a == 0) need = std::min(need, start_required);
    if (b == n - 2) need = std::min(need, goal_required);
    if (!world_.motion_valid(q1, q2, need)) continue;
    // path_[0..a], q1, q2, path_[b+1..n-1]: at most one waypoint more (b == a + 1).
    const int tail = n - (b + 1);
    const int n_new = a + 1 + 2 + tail;
    if (n_new > static_cast<int>(path_.size())) continue;
    if (n_new > n) {
      std::copy_backward(path_.begin() + b + 1, path_.begin() + n, path_.begin() + n_new);
    } else {
      std::copy(path_.begin() + b + 1, path_.begin() + n, path_.begin() + a + 3);
    }
    path_[at(a + 1)] = q1;
    path_[at(a + 2)] = q2;
    n = n_new;
  }
  return n;
}

// What the follower takes for the n waypoints of path_: each segment at the speed of its slowest
// joint (the follower scales the whole vector to the joint limits).
double RoutePlanner::duration(const RouteParameters& rp, const Model& model, int n) const noexcept {
  double t = 0.0;
  for (int i = 1; i < n; ++i) {
    double seg = 0.0;
    for (int j = 0; j < kDof; ++j) {
      seg = std::max(seg, std::abs(path_[at(i)][j] - path_[at(i - 1)][j]) / joint_speed_limit(rp, model, j));
    }
    t += seg;
  }
  return t;
}

double joint_speed_limit(const RouteParameters& rp, const Model& model, int joint) noexcept {
  const Parameters& p = model.params;
  double vmax = p.speed_scale * model.robot.limits[at(joint)].max_speed;
  if (p.max_joint_speed > 0.0) vmax = std::min(vmax, p.max_joint_speed);
  if (rp.max_speed > 0.0) vmax = std::min(vmax, rp.max_speed);
  return vmax;
}

// --- RouteFollower ----------------------------------------------------------------------------

bool RouteFollower::start(const Route& r) noexcept {
  active_ = r.count >= 1 && r.count <= kMaxRouteWaypoints;
  if (active_) route_ = r;
  segment_ = 0;
  deviation_ = 0.0;
  return active_;
}

FollowStatus RouteFollower::command(const RouteParameters& rp, const Model& model, const JointVector& q,
                                    JointVector& qdot) noexcept {
  qdot.setZero();
  if (!active_) return FollowStatus::kIdle;
  const int last = route_.count - 1;
  const JointVector& goal = route_.waypoints[at(last)];
  if ((goal - q).norm() < rp.finish_tolerance) {
    active_ = false;
    return FollowStatus::kFinished;
  }
  // The closest point of the route from the current segment on (never backwards).
  int best_seg = segment_;
  double best_t = 0.0;
  double best_d = kInf;
  for (int s = segment_; s < std::max(last, 1) && s < route_.count; ++s) {
    const JointVector& a = route_.waypoints[at(s)];
    const JointVector& b = route_.waypoints[at(std::min(s + 1, last))];
    const JointVector ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d = (a + t * ab - q).norm();
    if (d < best_d) {
      best_d = d;
      best_seg = s;
      best_t = t;
    }
    if (d > best_d + rp.lookahead) break;  // far past the closest: stop looking
  }
  segment_ = best_seg;
  deviation_ = best_d;
  if (deviation_ > rp.abandon_deviation) {
    active_ = false;
    return FollowStatus::kAbandoned;
  }
  // The carrot: lookahead along the route from the projection.
  double left = rp.lookahead;
  int s = segment_;
  JointVector from = route_.waypoints[at(s)] +
                     best_t * (route_.waypoints[at(std::min(s + 1, last))] - route_.waypoints[at(s)]);
  JointVector carrot = goal;
  for (; s < last; ++s) {
    const JointVector& b = route_.waypoints[at(s + 1)];
    const double len = (b - from).norm();
    if (len >= left) {
      carrot = from + (left / len) * (b - from);
      break;
    }
    left -= len;
    from = b;
  }
  qdot = rp.gain * (carrot - q);
  // The joint speed limits, direction kept.
  double scale = 1.0;
  for (int i = 0; i < kDof; ++i) {
    const double vmax = joint_speed_limit(rp, model, i);
    const double mag = std::abs(qdot[i]);
    if (mag > vmax) scale = std::min(scale, vmax / mag);
  }
  qdot *= scale;
  return FollowStatus::kFollowing;
}

}  // namespace ivpf
