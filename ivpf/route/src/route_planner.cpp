// The way round's planner: goal configurations by IK, bidirectional RRT-Connect in joint space and
// shortcut smoothing (see route.hpp, docs/route.md).
#include <algorithm>
#include <cmath>

#include "hal/base/splitmix.hpp"
#include "ivpf/route/route.hpp"
#include "ivpf/world/goal_search.hpp"
#include "joint_space.hpp"

namespace ivpf::route {

namespace {

constexpr double kLimitMargin = 0.02;  // [rad] the planner keeps this inside the position limits
constexpr int kMaxRefinedGoals = 4;    // null-space clearance refinements per plan

double inf_norm(const JointVector& v) noexcept { return v.cwiseAbs().maxCoeff(); }

}  // namespace

// The planner's generator as the goal search's source (the search and the trees share one sequence).
class RoutePlanner::Draw final : public world::UnitSource {
 public:
  explicit Draw(RoutePlanner& p) noexcept : planner_(p) {}
  double next() noexcept override { return planner_.next_unit(); }

 private:
  RoutePlanner& planner_;
};

double RoutePlanner::next_unit() noexcept {
  return hal::unit_interval(hal::splitmix64(rng_));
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
  world_.set_robot(model.robot);
  world_.set_cell(model.cell);
  world_.clear_obstacles();
  for (int j = 0; j < req.num_obstacles; ++j) world_.add_obstacle(req.obstacles[at(j)].shape);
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
  world::GoalSearchOptions gs;
  world::seed_window(m, req.q, kLimitMargin, gs);  // the goal seeds' and the trees' sampling window
  lo_ = gs.lo;
  hi_ = gs.hi;
  a_.count = 1;
  a_.nodes[0] = Node{req.q, -1, std::min(rp.clearance, 0.5 * st.start_clearance)};

  // Goals: IK from the start and from random seeds; collision-free (a quarter of the clearance
  // at the goal itself: the hand may have to be near an obstacle there), inside the limits,
  // distinct, the closest to the start first. Two seeds in three near the start (+-0.6 rad):
  // goals close to it make short routes. A position-only target leaves three degrees of freedom:
  // a solution short of the clearance climbs it in the null space (a bounded number per plan:
  // each costs up to 150 x 13 clearance queries), then is polished back onto the target.
  gs.attempts = rp.ik_attempts;
  gs.iterations = 300;
  gs.spread = 1.2;
  gs.uniform_every = 3;
  gs.position_tolerance = 1e-4;
  gs.orientation_tolerance = 1e-3;
  gs.limit_margin = kLimitMargin;
  gs.refine = world::Refine::kInLimits;
  gs.refine_below = rp.clearance;
  gs.refine_to = rp.clearance;
  gs.max_refined = kMaxRefinedGoals;
  gs.min_clearance = 0.25 * rp.clearance;
  gs.min_separation = 0.1;
  gs.max_goals = kMaxGoals;
  const Quat* orientation = req.target.has_orientation ? &req.target.orientation : nullptr;
  Draw draw(*this);
  const world::GoalSearchResult found = world::search_goals(m, req.q, req.target.position, orientation, gs, draw, &world_);
  b_.count = found.count;
  for (int g = 0; g < found.count; ++g) {
    const world::Goal& goal = found.goals[at(g)];
    b_.nodes[at(g)] = Node{goal.q, -1, std::min(rp.clearance, 0.5 * goal.clearance)};
  }
  st.goals = b_.count;
  if (b_.count == 0) {
    st.status = RouteStatus::kNoGoal;
    st.checks = world_.checks() - checks0;
    return st;
  }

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

}  // namespace ivpf::route
