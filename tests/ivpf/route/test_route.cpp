// The way round a stall (ivpf/route.hpp, docs/route.md): the lever-arm bound, the certified
// motion check against dense sampling, the planner on a wall (every edge densely re-checked by
// an independent sampler, the goal by forward kinematics), its failure reports, its determinism,
// the follower in closed loop, and no heap in either.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <numbers>

#include "alloc_counter.hpp"
#include "hal/base/splitmix.hpp"
#include "ivpf/route/route.hpp"
#include "ivpf/world/ik.hpp"
#include "kinematics/forward_kinematics.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using ivpf::Vec3;
using kinematics::JointVector;
namespace geo = ivpf::geometry;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

JointVector home() {
  JointVector q;
  q << 275 * kDeg, 167.5 * kDeg, 57 * kDeg, 240 * kDeg, 82.5 * kDeg, 75 * kDeg;
  return q;
}

struct Rig {
  ivpf::Model model;
  ivpf::route::RouteParameters rp;
  std::unique_ptr<ivpf::route::PlanRequest> req = std::make_unique<ivpf::route::PlanRequest>();
  Rig() {
    // Fingers closed: the scenes put a wall 9 cm before the tool, inside the open fingers' sweep.
    CHECK(ivpf::make_model(kinematics::j2n6s200(kinematics::HandModel::kFine, kinematics::Fingers::kClosed),
                           ivpf::tuned(), model)
              .ok());
    req->q = home();
  }
  void add_box(const Vec3& c, const Vec3& half) {
    req->obstacles[static_cast<std::size_t>(req->num_obstacles++)].shape =
        geo::Box{c, ivpf::Mat3::Identity(), half};
  }
  void add_sphere(const Vec3& c, double r) {
    req->obstacles[static_cast<std::size_t>(req->num_obstacles++)].shape = geo::Sphere{c, r};
  }
  ivpf::route::RouteStatus planner_status(ivpf::route::RoutePlanner& p, ivpf::route::Route& out) const {
    return p.plan(rp, model, *req, 1U, out).status;
  }
  Vec3 tool(const JointVector& q) const {
    kinematics::Data kin;
    kinematics::forward_kinematics(model.robot, q, kin);
    return kinematics::tool_pose(kin).translation();
  }
};

// The world of the planner: the rig's robot and obstacles. False when one was not a valid shape.
bool set_world(ivpf::world::ArmWorld& w, const Rig& r) {
  w.set_robot(r.model.robot);
  w.clear_obstacles();
  bool all = true;
  for (int j = 0; j < r.req->num_obstacles; ++j) all = w.add_obstacle(r.req->obstacles[static_cast<std::size_t>(j)].shape) && all;
  return all;
}

// An independent check of a segment: 400 evenly spaced configurations, each at least `keep`
// from every obstacle (the world's own distance engine, but not its stepping).
double dense_min_clearance(ivpf::world::ArmWorld& w, const JointVector& a, const JointVector& b) {
  double m = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 400; ++k) m = std::min(m, w.clearance(a + (k / 400.0) * (b - a)));
  return m;
}

// The wall scene: a 1 cm thick wall, 30 x 30 cm, between the tool at home and a target behind it.
void wall_scene(Rig& r) {
  const Vec3 ee = r.tool(home());
  const Vec3 target = ee + Vec3(0.18, 0.0, -0.12);
  r.req->target.position = target;
  r.add_box(0.5 * (ee + target), Vec3(0.005, 0.15, 0.15));
}

}  // namespace

TEST_GROUP(Route){};

TEST(Route, ParameterTableRoundTripsEveryName) {
  ivpf::route::RouteParameters p;
  int n = 0;
  for (const char* const* name = ivpf::route::route_parameter_names(); *name != nullptr; ++name, ++n) {
    double v = 0.0;
    CHECK_TRUE(ivpf::route::get_route_parameter(p, *name, v));
    CHECK_TRUE(ivpf::route::set_route_parameter(p, *name, v + 1.0));
    double back = 0.0;
    CHECK_TRUE(ivpf::route::get_route_parameter(p, *name, back));
    // Flags read back 0/1, counts rounded: both are still v + 1 for the defaults.
    DOUBLES_EQUAL(std::string(*name) == "enabled" ? 1.0 : v + 1.0, back, 1e-12);
  }
  CHECK_EQUAL(16, n);
  CHECK_FALSE(ivpf::route::set_route_parameter(p, "no_such", 1.0));
  CHECK_FALSE(ivpf::route::set_route_parameter(p, "gain", std::nan("")));
  ivpf::route::RouteParameters ok;
  CHECK(ivpf::route::validate(ok) == nullptr);
  ok.clearance = 0.0;
  STRCMP_CONTAINS("route.clearance", ivpf::route::validate(ok));
  ivpf::route::RouteParameters bad;
  bad.abandon_deviation = bad.finish_tolerance;
  STRCMP_CONTAINS("route.abandon_deviation", ivpf::route::validate(bad));
}

// No point of any body moves farther than sum_i |dq_i| R_i: checked on the bodies' capsule end
// points and box corners over random configurations and small random motions.
TEST(Route, LeverArmsBoundEveryBodyPointsMotion) {
  Rig r;
  const std::array<double, kinematics::kDof> lever = ivpf::world::lever_arms(r.model.robot);
  hal::SplitMix64 rng(7);
  ivpf::Data d0;
  ivpf::Data d1;
  double worst = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    JointVector q;
    for (int i = 0; i < 6; ++i) q[i] = rng.uniform(0.0, 2.0 * std::numbers::pi);
    JointVector dq;
    for (int i = 0; i < 6; ++i) dq[i] = rng.uniform(-0.01, 0.01);
    double bound = 0.0;
    for (int i = 0; i < 6; ++i) bound += std::abs(dq[i]) * lever[static_cast<std::size_t>(i)];
    kinematics::forward_kinematics(r.model.robot, q, d0.kin);
    kinematics::forward_kinematics(r.model.robot, q + dq, d1.kin);
    for (int b = 0; b < r.model.robot.num_bodies; ++b) {
      const kinematics::LinkBody& body = r.model.robot.bodies[static_cast<std::size_t>(b)];
      const auto& f0 = d0.kin.frames[static_cast<std::size_t>(body.link)];
      const auto& f1 = d1.kin.frames[static_cast<std::size_t>(body.link)];
      for (const Vec3& p : {body.a, body.b}) {
        const double moved = (f1 * p - f0 * p).norm();
        worst = std::max(worst, moved / bound);
        CHECK(moved <= bound * (1.0 + 1e-9));
      }
    }
  }
  CHECK(worst > 0.05);  // the bound is not vacuous (within a factor 20 of the real motion)
}

// motion_valid accepts only segments whose every configuration keeps required / 2.
TEST(Route, MotionValidIsCertifiedAgainstDenseSampling) {
  Rig r;
  wall_scene(r);
  r.add_sphere(r.tool(home()) + Vec3(0.0, 0.15, 0.0), 0.05);
  ivpf::world::ArmWorld w;
  CHECK_TRUE(set_world(w, r));
  hal::SplitMix64 rng(11);
  int accepted = 0;
  int rejected = 0;
  for (int trial = 0; trial < 120; ++trial) {
    JointVector a = home();
    JointVector b = home();
    for (int i = 0; i < 6; ++i) {
      a[i] += rng.uniform(-0.4, 0.4);
      b[i] += rng.uniform(-0.4, 0.4);
    }
    constexpr double kRequired = 0.02;
    if (w.motion_valid(a, b, kRequired)) {
      ++accepted;
      CHECK(dense_min_clearance(w, a, b) >= 0.5 * kRequired - 1e-12);
    } else {
      ++rejected;
    }
  }
  CHECK(accepted > 10);
  CHECK(rejected > 10);
}

TEST(Route, PlansOverAWallAndEveryEdgeIsClear) {
  Rig r;
  wall_scene(r);
  ivpf::world::ArmWorld check;
  set_world(check, r);
  // The straight joint-space way to an IK solution is blocked, so a route is needed.
  auto planner = std::make_unique<ivpf::route::RoutePlanner>();
  auto route = std::make_unique<ivpf::route::Route>();
  r.req->id = 3;
  const ivpf::route::PlanStats st = planner->plan(r.rp, r.model, *r.req, 1U, *route);
  STRCMP_EQUAL("found", ivpf::route::to_string(st.status));
  CHECK(route->count >= 2);
  CHECK_EQUAL(3U, route->request);
  CHECK(route->waypoints[0] == home());
  // The goal: the tool on the target, inside the limits.
  const JointVector& goal = route->waypoints[static_cast<std::size_t>(route->count - 1)];
  CHECK((r.tool(goal) - r.req->target.position).norm() < 1e-4);
  CHECK(kinematics::within_limits(r.model.robot, goal));
  // Every edge, densely: more than half the clearance; the first and the last edge more than
  // half the relaxed clearance of their root (half the start's / the goal's own clearance).
  const double start_c = check.clearance(home());
  const double goal_c = check.clearance(goal);
  for (int i = 1; i < route->count; ++i) {
    double need = 0.5 * r.rp.clearance;
    if (i == 1) need = std::min(need, 0.25 * start_c);
    if (i == route->count - 1) need = std::min(need, 0.25 * goal_c);
    CHECK(dense_min_clearance(check, route->waypoints[static_cast<std::size_t>(i - 1)],
                              route->waypoints[static_cast<std::size_t>(i)]) > need - 1e-12);
  }
  DOUBLES_EQUAL(st.length, [&] {
    double l = 0.0;
    for (int i = 1; i < route->count; ++i)
      l += (route->waypoints[static_cast<std::size_t>(i)] - route->waypoints[static_cast<std::size_t>(i - 1)]).norm();
    return l;
  }(), 1e-12);
  // Deterministic: the same request and seed give the same route.
  auto again = std::make_unique<ivpf::route::Route>();
  planner->plan(r.rp, r.model, *r.req, 1U, *again);
  CHECK_EQUAL(route->count, again->count);
  for (int i = 0; i < route->count; ++i) CHECK(route->waypoints[static_cast<std::size_t>(i)] == again->waypoints[static_cast<std::size_t>(i)]);
}

// Given a position-only IK solution whose wrist touches a sphere (3 mm), the null-space
// refinement lifts the clearance to what was asked for, moving the arm and not the tool: the
// tool stays on the target (checked by forward kinematics), within the joint limits.
TEST(Route, NullSpaceRefinementLiftsClearanceAndKeepsTheTool) {
  Rig r;
  const Vec3 target = r.tool(home()) + Vec3(0.05, 0.03, -0.04);
  kinematics::Data kin;
  JointVector q = home();
  double rot_err = 0.0;
  CHECK(ivpf::world::ik_descent(r.model.robot, target, nullptr, kin, q, rot_err) < 1e-6);
  // A sphere beside the wrist (DH frame 4's origin), 8 cm out, sideways from the hand's axis,
  // its radius chosen so that the arm at q keeps 3 mm.
  kinematics::forward_kinematics(r.model.robot, q, kin);
  const Vec3 wrist = kin.frames[4].translation();
  const Vec3 hand_axis = (target - wrist).normalized();
  const Vec3 side = hand_axis.cross(Vec3::UnitZ()).normalized();
  const Vec3 centre = wrist + 0.08 * side;
  r.add_sphere(centre, 1e-3);
  ivpf::world::ArmWorld probe;
  set_world(probe, r);
  const double radius = probe.clearance(q) + 1e-3 - 0.003;
  CHECK(radius > 0.02);
  r.req->num_obstacles = 0;
  r.add_sphere(centre, radius);
  ivpf::world::ArmWorld world;
  set_world(world, r);
  DOUBLES_EQUAL(0.003, world.clearance(q), 1e-9);
  CHECK((target - centre).norm() > radius + 0.03);  // the target itself is clear

  const double wanted = 0.02;
  const JointVector before = q;
  const double err = ivpf::world::ik_refine_clearance(r.model.robot, target, wanted,
                                               [&world](const JointVector& x) { return world.clearance(x); }, kin, q);
  CHECK(err < 1e-4);
  CHECK(ivpf::world::ik_descent(r.model.robot, target, nullptr, kin, q, rot_err) < 1e-6);  // polished
  CHECK((r.tool(q) - target).norm() < 1e-6);
  CHECK(world.clearance(q) > 0.9 * wanted);
  CHECK((q - before).norm() > 0.05);  // the arm moved in the null space
  CHECK(kinematics::within_limits(r.model.robot, q));
}

TEST(Route, ReportsWhyItFoundNone) {
  Rig r;
  auto planner = std::make_unique<ivpf::route::RoutePlanner>();
  auto route = std::make_unique<ivpf::route::Route>();
  // Target inside an obstacle: no goal.
  r.req->target.position = Vec3(0.4, 0.1, 0.3);
  r.add_sphere(r.req->target.position, 0.05);
  STRCMP_EQUAL("no collision-free goal configuration", ivpf::route::to_string(r.planner_status(*planner, *route)));
  CHECK_EQUAL(0, route->count);
  // Out of reach.
  Rig far;
  far.req->target.position = Vec3(2.0, 0.0, 0.5);
  STRCMP_EQUAL("no collision-free goal configuration", ivpf::route::to_string(far.planner_status(*planner, *route)));
  // The start in contact.
  Rig blocked;
  blocked.req->target.position = Vec3(0.4, 0.1, 0.3);
  blocked.add_sphere(blocked.tool(home()), 0.05);
  STRCMP_EQUAL("start in contact or outside the joint limits", ivpf::route::to_string(blocked.planner_status(*planner, *route)));
  // A NaN joint.
  Rig nan;
  nan.req->q[2] = std::nan("");
  STRCMP_EQUAL("invalid request", ivpf::route::to_string(nan.planner_status(*planner, *route)));
}

TEST(Route, FollowerReachesTheEndWithinTheSpeedLimits) {
  Rig r;
  ivpf::route::Route route;
  route.count = 3;
  route.waypoints[0] = home();
  route.waypoints[1] = home() + (JointVector() << 0.3, -0.2, 0.4, 0.0, 0.5, -0.3).finished();
  route.waypoints[2] = home() + (JointVector() << 0.6, -0.1, 0.2, 0.4, 0.2, 0.1).finished();
  ivpf::route::RouteFollower f;
  CHECK_TRUE(f.start(route));
  JointVector q = home();
  constexpr double dt = 0.004;
  ivpf::route::FollowStatus st = ivpf::route::FollowStatus::kFollowing;
  int k = 0;
  double max_dev = 0.0;
  for (; k < 5000 && st == ivpf::route::FollowStatus::kFollowing; ++k) {
    JointVector qdot;
    st = f.command(r.rp, r.model, q, qdot);
    for (int i = 0; i < 6; ++i) {
      CHECK(std::abs(qdot[i]) <= r.model.params.speed_scale * r.model.robot.limits[static_cast<std::size_t>(i)].max_speed + 1e-12);
    }
    max_dev = std::max(max_dev, f.deviation());
    q += dt * qdot;
  }
  STRCMP_EQUAL("finished", ivpf::route::to_string(st));
  CHECK((q - route.waypoints[2]).norm() < r.rp.finish_tolerance);
  CHECK(max_dev < 0.5 * r.rp.lookahead);  // the carrot cuts corners by less than half its lead
  CHECK(k * dt < 6.0);  // about 1.3 rad of route at up to 0.63 rad/s
  CHECK_FALSE(f.active());
  // Pushed off the route: abandoned, command zero.
  CHECK_TRUE(f.start(route));
  JointVector qdot;
  const JointVector off = home() + JointVector::Constant(0.3);
  STRCMP_EQUAL("abandoned", ivpf::route::to_string(f.command(r.rp, r.model, off, qdot)));
  CHECK(qdot.isZero());
  ivpf::route::Route empty;
  CHECK_FALSE(f.start(empty));
}

TEST(Route, PlannerAndFollowerAllocateNothing) {
  Rig r;
  wall_scene(r);
  auto planner = std::make_unique<ivpf::route::RoutePlanner>();
  auto route = std::make_unique<ivpf::route::Route>();
  ivpf::route::RouteFollower f;
  ivpf::route::PlanStats st;
  JointVector qdot;
  ivpf::test::AllocStats a;
  {
    ivpf::test::AllocScope scope;
    st = planner->plan(r.rp, r.model, *r.req, 5U, *route);
    f.start(*route);
    f.command(r.rp, r.model, home(), qdot);
    a = scope.stats();
  }
  STRCMP_EQUAL("found", ivpf::route::to_string(st.status));
  if (ivpf::test::alloc_counting_available()) {
    CHECK_EQUAL(0U, a.allocations);
  }
}
