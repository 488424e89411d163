// ivpf::world::search_goals (ivpf/world/goal_search.hpp): with each caller's options and generator
// it finds, bit for bit, what that caller's own search loop found before the search was one
// function (the loops are kept here as the reference), and its contract (limits, clearance, the
// nearest first, no heap).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <utility>

#include "alloc_counter.hpp"
#include "hal/base/splitmix.hpp"
#include "ivpf/world/goal_search.hpp"
#include "ivpf/world/ik.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using kinematics::JointVector;
using kinematics::Quat;
using kinematics::Vec3;
namespace geo = ivpf::geometry;
namespace world = ivpf::world;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

JointVector home() {
  JointVector q;
  q << 275 * kDeg, 167.5 * kDeg, 57 * kDeg, 240 * kDeg, 82.5 * kDeg, 75 * kDeg;
  return q;
}

Vec3 tool(const kinematics::Model& m, const JointVector& q) {
  kinematics::Data kin;
  kinematics::forward_kinematics(m, q, kin);
  return kinematics::tool_pose(kin).translation();
}

double inf_norm(const JointVector& v) { return v.cwiseAbs().maxCoeff(); }

void wrap(const kinematics::Model& m, const JointVector& start, JointVector& q) {
  for (int i = 0; i < 6; ++i) {
    if (m.limits[static_cast<std::size_t>(i)].continuous) q[i] = start[i] + kinematics::wrap_angle(q[i] - start[i]);
  }
}

class SplitMixUnit final : public world::UnitSource {
 public:
  explicit SplitMixUnit(std::uint64_t s) : state(s) {}
  double next() noexcept override { return hal::unit_interval(hal::splitmix64(state)); }
  std::uint64_t state;
};

// The route planner's goal loop as it was written in the planner (the reference).
struct PlannerGoals {
  std::array<JointVector, 4> q{};
  std::array<double, 4> c{};
  int count = 0;
};
PlannerGoals planner_reference(const kinematics::Model& m, world::ArmWorld& w, const JointVector& start,
                               const Vec3& target, const Quat* orientation, double clearance, int attempts,
                               std::uint64_t& rng) {
  constexpr double kLimitMargin = 0.02;
  const auto next_unit = [&rng] { return hal::unit_interval(hal::splitmix64(rng)); };
  std::array<double, 6> lo{};
  std::array<double, 6> hi{};
  for (int i = 0; i < 6; ++i) {
    const kinematics::JointLimit& lim = m.limits[static_cast<std::size_t>(i)];
    lo[static_cast<std::size_t>(i)] = lim.continuous ? start[i] - kPi : lim.lower + kLimitMargin;
    hi[static_cast<std::size_t>(i)] = lim.continuous ? start[i] + kPi : lim.upper - kLimitMargin;
  }
  PlannerGoals g;
  kinematics::Data kin;
  int refined = 0;
  for (int k = 0; k < attempts; ++k) {
    JointVector q = start;
    if (k > 0) {
      for (int i = 0; i < 6; ++i) {
        const auto u = static_cast<std::size_t>(i);
        q[i] = (k % 3 != 0) ? std::clamp(start[i] + 1.2 * (next_unit() - 0.5), lo[u], hi[u])
                            : lo[u] + (hi[u] - lo[u]) * next_unit();
      }
    }
    double rot_err = 0.0;
    const double err = world::ik_descent(m, target, orientation, kin, q, rot_err);
    if (!(err < 1e-4) || rot_err > 1e-3) continue;
    wrap(m, start, q);
    if (!w.in_limits(q, kLimitMargin)) continue;
    double c = w.clearance(q);
    if (orientation == nullptr && c < clearance && refined < 4) {
      ++refined;
      world::ik_refine_clearance(m, target, clearance, [&w](const JointVector& x) { return w.clearance(x); }, kin, q);
      if (!(world::ik_descent(m, target, nullptr, kin, q, rot_err) < 1e-4)) continue;
      wrap(m, start, q);
      if (!w.in_limits(q, kLimitMargin)) continue;
      c = w.clearance(q);
    }
    if (!(c > 0.25 * clearance)) continue;
    bool distinct = true;
    for (int j = 0; j < g.count; ++j) distinct = distinct && inf_norm(g.q[static_cast<std::size_t>(j)] - q) > 0.1;
    if (!distinct) continue;
    const double cost = (q - start).norm();
    if (g.count < 4) {
      g.q[static_cast<std::size_t>(g.count)] = q;
      g.c[static_cast<std::size_t>(g.count++)] = c;
    } else {
      int worst = 0;
      for (int j = 1; j < g.count; ++j) {
        if ((g.q[static_cast<std::size_t>(j)] - start).norm() > (g.q[static_cast<std::size_t>(worst)] - start).norm()) worst = j;
      }
      if (cost < (g.q[static_cast<std::size_t>(worst)] - start).norm()) {
        g.q[static_cast<std::size_t>(worst)] = q;
        g.c[static_cast<std::size_t>(worst)] = c;
      }
    }
  }
  // Nearest first (insertion: the costs are distinct in practice, so any stable order agrees).
  for (int j = 1; j < g.count; ++j) {
    for (int k = j; k > 0; --k) {
      const auto a = static_cast<std::size_t>(k - 1);
      const auto b = static_cast<std::size_t>(k);
      if (!((g.q[b] - start).squaredNorm() < (g.q[a] - start).squaredNorm())) break;
      std::swap(g.q[a], g.q[b]);
      std::swap(g.c[a], g.c[b]);
    }
  }
  return g;
}

// `ivpf-sim ik`'s loop as it was written there (the reference): no world, seeds around the seed.
bool cmd_ik_reference(const kinematics::Model& m, const JointVector& seed, const Vec3& target, const Quat* orientation,
                      int attempts, unsigned rng_seed, JointVector& best, double& best_err) {
  std::mt19937 rng(rng_seed);
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  kinematics::Data kin;
  double best_cost = kInf;
  for (int k = 0; k < attempts; ++k) {
    JointVector q = seed;
    if (k > 0) {
      for (int i = 0; i < 6; ++i) q[i] += 1.6 * unit(rng);
    }
    double rot_err = 0.0;
    const double err = world::ik_descent(m, target, orientation, kin, q, rot_err, 400);
    if (!(err < 1e-6) || !(rot_err < 1e-5)) continue;
    wrap(m, seed, q);
    if (!kinematics::within_limits(m, q)) continue;
    const double cost = (q - seed).norm();
    if (cost < best_cost) {
      best_cost = cost;
      best = q;
      best_err = err;
    }
  }
  return best_cost < kInf;
}

void expect_same(const JointVector& a, const JointVector& b) {
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(a[i], b[i], 0.0);
}

world::GoalSearchOptions planner_options(const kinematics::Model& m, const JointVector& start, double clearance,
                                         int attempts) {
  world::GoalSearchOptions o;
  world::seed_window(m, start, 0.02, o);
  o.attempts = attempts;
  o.iterations = 300;
  o.spread = 1.2;
  o.uniform_every = 3;
  o.limit_margin = 0.02;
  o.refine = world::Refine::kInLimits;
  o.refine_below = clearance;
  o.refine_to = clearance;
  o.max_refined = 4;
  o.min_clearance = 0.25 * clearance;
  o.min_separation = 0.1;
  o.max_goals = 4;
  return o;
}

}  // namespace

TEST_GROUP(GoalSearch){};

// The route planner's options and generator: the same goals, in the same order, and the same
// generator state afterwards (the planner's trees draw on from there).
TEST(GoalSearch, FindsWhatThePlannersLoopFound) {
  const kinematics::Model m = kinematics::j2n6s200();
  const Vec3 ee = tool(m, home());
  int compared = 0;
  for (int scene = 0; scene < 6; ++scene) {
    world::ArmWorld w;
    w.set_robot(m);
    const Vec3 target = ee + Vec3(0.15 - 0.05 * scene, 0.02 * scene, -0.1);
    w.add_obstacle(geo::Sphere{0.5 * (ee + target) + Vec3(0.0, 0.0, 0.03), 0.03 + 0.005 * scene});
    w.add_obstacle(geo::Box{target + Vec3(0.0, 0.2, 0.0), kinematics::Mat3::Identity(), Vec3(0.05, 0.01, 0.05)});
    const Quat oriented(Eigen::AngleAxisd(0.3, Vec3::UnitX()));
    const Quat* orientation = scene % 2 == 0 ? nullptr : &oriented;
    std::uint64_t ref_rng = 0x1234 + static_cast<std::uint64_t>(scene);
    const PlannerGoals ref = planner_reference(m, w, home(), target, orientation, 0.02, 24, ref_rng);
    SplitMixUnit unit(0x1234 + static_cast<std::uint64_t>(scene));
    const world::GoalSearchResult r =
        world::search_goals(m, home(), target, orientation, planner_options(m, home(), 0.02, 24), unit, &w);
    CHECK_EQUAL(ref.count, r.count);
    CHECK_EQUAL(ref_rng, unit.state);
    for (int g = 0; g < r.count; ++g) {
      expect_same(ref.q[static_cast<std::size_t>(g)], r.goals[static_cast<std::size_t>(g)].q);
      DOUBLES_EQUAL(ref.c[static_cast<std::size_t>(g)], r.goals[static_cast<std::size_t>(g)].clearance, 0.0);
      ++compared;
    }
  }
  CHECK(compared >= 6);
}

// `ivpf-sim ik`'s options and generator: the same solution and error.
TEST(GoalSearch, FindsWhatTheIkCommandsLoopFound) {
  const kinematics::Model m = kinematics::j2n6s200();
  const Vec3 ee = tool(m, home());
  const Quat oriented(Eigen::AngleAxisd(0.5, Vec3::UnitY()));
  for (int k = 0; k < 6; ++k) {
    const Vec3 target = ee + Vec3(0.1 * std::cos(k), 0.1 * std::sin(k), -0.05);
    const Quat* orientation = k % 2 == 0 ? nullptr : &oriented;
    JointVector ref = home();
    double ref_err = kInf;
    const bool ref_found = cmd_ik_reference(m, home(), target, orientation, 12, static_cast<unsigned>(k + 1), ref, ref_err);
    world::GoalSearchOptions o;
    o.attempts = 12;
    o.iterations = 400;
    o.spread = 1.6;
    o.lo.fill(-kInf);
    o.hi.fill(kInf);
    o.position_tolerance = 1e-6;
    o.orientation_tolerance = std::nextafter(1e-5, 0.0);
    world::EngineUnit<std::mt19937> unit(static_cast<unsigned>(k + 1));
    const world::GoalSearchResult r = world::search_goals(m, home(), target, orientation, o, unit, nullptr);
    CHECK_EQUAL(ref_found, r.count > 0);
    if (ref_found) {
      expect_same(ref, r.goals[0].q);
      DOUBLES_EQUAL(ref_err, r.goals[0].position_error, 0.0);
    }
  }
}

TEST(GoalSearch, GoalsAreInLimitsClearOnTargetAndNearestFirst) {
  const kinematics::Model m = kinematics::j2n6s200();
  const Vec3 ee = tool(m, home());
  const Vec3 target = ee + Vec3(0.1, 0.05, -0.08);
  world::ArmWorld w;
  w.set_robot(m);
  w.add_obstacle(geo::Sphere{target + Vec3(0.0, 0.0, 0.12), 0.04});
  SplitMixUnit unit(9);
  const world::GoalSearchResult r =
      world::search_goals(m, home(), target, nullptr, planner_options(m, home(), 0.02, 32), unit, &w);
  CHECK(r.count >= 2);
  for (int g = 0; g < r.count; ++g) {
    const world::Goal& goal = r.goals[static_cast<std::size_t>(g)];
    CHECK(kinematics::within_limits(m, goal.q, 0.02));
    CHECK(goal.clearance > 0.005);
    DOUBLES_EQUAL(w.clearance(goal.q), goal.clearance, 0.0);
    CHECK((tool(m, goal.q) - target).norm() < 1e-4);
    if (g > 0) CHECK((goal.q - home()).norm() >= (r.goals[static_cast<std::size_t>(g - 1)].q - home()).norm());
  }
  CHECK(r.converged >= r.count);
}

TEST(GoalSearch, AllocatesNothing) {
  const kinematics::Model m = kinematics::j2n6s200();
  const Vec3 target = tool(m, home()) + Vec3(0.1, 0.0, -0.05);
  world::ArmWorld w;
  w.set_robot(m);
  w.add_obstacle(geo::Sphere{target + Vec3(0.0, 0.1, 0.0), 0.03});
  const world::GoalSearchOptions o = planner_options(m, home(), 0.02, 8);
  SplitMixUnit unit(4);
  int count = 0;
  std::uint64_t allocations = 0;
  {
    ivpf::test::AllocScope scope;
    count = world::search_goals(m, home(), target, nullptr, o, unit, &w).count;
    allocations = scope.stats().allocations;
  }
  CHECK(count > 0);
  if (ivpf::test::alloc_counting_available()) CHECK_EQUAL(0U, allocations);
}
