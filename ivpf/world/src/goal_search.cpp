// The multi-seed IK goal search (see goal_search.hpp).
#include "ivpf/world/goal_search.hpp"

#include <algorithm>
#include <cmath>

#include "ivpf/world/ik.hpp"
#include "joint_space.hpp"

namespace ivpf::world {

namespace {

constexpr double kPi = 3.14159265358979323846;

double inf_norm(const JointVector& v) noexcept { return v.cwiseAbs().maxCoeff(); }

// The continuous joints of q on the start's turn.
void wrap_to(const kinematics::Model& robot, const JointVector& start, JointVector& q) noexcept {
  for (int i = 0; i < kDof; ++i) {
    if (robot.limits[at(i)].continuous) q[i] = start[i] + kinematics::wrap_angle(q[i] - start[i]);
  }
}

// Keeps g among the max_goals nearest to the start (the first of equal costs).
void offer(const GoalSearchOptions& o, const Goal& g, GoalSearchResult& r) noexcept {
  const int max_goals = std::clamp(o.max_goals, 1, kMaxGoals);
  if (r.count < max_goals) {
    r.goals[at(r.count++)] = g;
    return;
  }
  int worst = 0;
  for (int k = 1; k < r.count; ++k) {
    if (r.goals[at(k)].cost > r.goals[at(worst)].cost) worst = k;
  }
  if (g.cost < r.goals[at(worst)].cost) r.goals[at(worst)] = g;
}

}  // namespace

void seed_window(const kinematics::Model& robot, const JointVector& start, double margin,
                 GoalSearchOptions& o) noexcept {
  for (int i = 0; i < kDof; ++i) {
    const kinematics::JointLimit& lim = robot.limits[at(i)];
    if (lim.continuous) {
      o.lo[at(i)] = start[i] - kPi;
      o.hi[at(i)] = start[i] + kPi;
    } else {
      o.lo[at(i)] = lim.lower + margin;
      o.hi[at(i)] = lim.upper - margin;
    }
  }
}

// NOLINTNEXTLINE(bugprone-exception-escape): fixed-size Eigen and variant copies only.
GoalSearchResult search_goals(const kinematics::Model& robot, const JointVector& start, const Vec3& position,
                              const Quat* orientation, const GoalSearchOptions& o, UnitSource& unit,
                              ArmWorld* world) noexcept {
  GoalSearchResult r;
  kinematics::Data kin;
  const bool refinable = orientation == nullptr && world != nullptr;
  const auto clearance = [world](const JointVector& x) { return world->clearance(x); };
  int refined = 0;
  // The refinement and its polish back onto the target; false when the polish misses it.
  const auto refine = [&](JointVector& q, double& err, double& rot_err) {
    ++refined;
    ik_refine_clearance(robot, position, o.refine_to, clearance, kin, q);
    err = ik_descent(robot, position, nullptr, kin, q, rot_err, o.iterations);
    return err < o.position_tolerance;
  };
  for (int k = 0; k < o.attempts; ++k) {
    JointVector q = start;
    if (k > 0) {
      const bool anywhere = o.uniform_every > 0 && k % o.uniform_every == 0;
      for (int i = 0; i < kDof; ++i) {
        const double lo = o.lo[at(i)];
        const double hi = o.hi[at(i)];
        q[i] = anywhere ? lo + (hi - lo) * unit.next() : std::clamp(start[i] + o.spread * (unit.next() - 0.5), lo, hi);
      }
    }
    double rot_err = 0.0;
    double err = ik_descent(robot, position, orientation, kin, q, rot_err, o.iterations);
    r.closest = std::min(r.closest, err);
    if (!(err < o.position_tolerance) || !(rot_err <= o.orientation_tolerance)) continue;
    ++r.converged;
    if (o.refine == Refine::kConverged && refinable && refined < o.max_refined && world->clearance(q) < o.refine_below &&
        !refine(q, err, rot_err)) {
      ++r.in_collision;
      continue;
    }
    wrap_to(robot, start, q);
    if (!kinematics::within_limits(robot, q, o.limit_margin)) {
      ++r.outside_limits;
      continue;
    }
    double c = world != nullptr ? world->clearance(q) : kInf;
    if (o.refine == Refine::kInLimits && refinable && c < o.refine_below && refined < o.max_refined) {
      if (!refine(q, err, rot_err)) {
        ++r.in_collision;
        continue;
      }
      wrap_to(robot, start, q);
      if (!kinematics::within_limits(robot, q, o.limit_margin)) {
        ++r.outside_limits;
        continue;
      }
      c = world->clearance(q);
    }
    if (!(c > o.min_clearance)) {
      ++r.in_collision;
      continue;
    }
    if (o.min_separation > 0.0) {
      bool distinct = true;
      for (int g = 0; g < r.count; ++g) distinct = distinct && inf_norm(r.goals[at(g)].q - q) > o.min_separation;
      if (!distinct) continue;
    }
    offer(o, Goal{q, c, (q - start).norm(), err, rot_err}, r);
  }
  std::sort(r.goals.begin(), r.goals.begin() + r.count, [&](const Goal& x, const Goal& y) {
    return (x.q - start).squaredNorm() < (y.q - start).squaredNorm();
  });
  return r;
}

}  // namespace ivpf::world
