// The controller step as a whole: allocation-free, safe on bad input, limits respected.
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <Eigen/SVD>

#include "alloc_counter.hpp"
#include "ivpf/controller.hpp"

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

ivpf::Model model_with(const ivpf::Parameters& p) {
  ivpf::Model m;
  const hal::Result<> made = ivpf::make_model(kinematics::j2n6s200(), p, m);
  CHECK_TEXT(made.ok(), made.message().c_str());
  return m;
}

// 16 obstacles around the arm, 2 of them boxes, several within range.
ivpf::StepInput crowded_input() {
  ivpf::StepInput in;
  in.q = home();
  in.target.position = Vec3(0.45, 0.0, 0.4);
  in.num_obstacles = 16;
  for (int j = 0; j < 16; ++j) {
    ivpf::Obstacle& o = in.obstacles[static_cast<std::size_t>(j)];
    o.id = j;
    const double a = 0.39 * j;
    const Vec3 c(0.3 + 0.2 * std::cos(a), -0.2 + 0.25 * std::sin(a), 0.3 + 0.02 * j);
    if (j == 3 || j == 9) {
      o.shape = geo::Box{c, Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(),
                         Vec3(0.005, 0.1, 0.1)};
    } else if (j % 3 == 0) {
      o.shape = geo::Capsule{c, c + Vec3(0.05, 0.0, 0.05), 0.03};
    } else {
      o.shape = geo::Sphere{c, 0.04};
    }
    o.velocity = Vec3(0.01 * j, -0.1, 0.02);
  }
  return in;
}
}  // namespace

TEST_GROUP(Controller){};

TEST(Controller, StepAllocatesNothingWithSevenBodiesAndSixteenObstacles) {
  if (!ivpf::test::alloc_counting_available()) {
    UT_PRINT("allocation counting unavailable here; skipping the zero assertion");
    return;
  }
  const ivpf::Model model = model_with(ivpf::tuned());
  CHECK(model.robot.num_bodies >= 7);
  ivpf::Data data;
  ivpf::StepOutput out;
  const ivpf::StepInput in = crowded_input();
  ivpf::step(model, data, in, out);  // warm-up (nothing to warm, but be fair)
  ivpf::test::AllocScope scope;
  for (int i = 0; i < 1000; ++i) {
    ivpf::step(model, data, in, out);
  }
  const auto stats = scope.stats();
  CHECK_EQUAL(0U, stats.allocations);
  CHECK(out.obstacles[0].pairs_in_range >= 0);
  CHECK(out.qdot.allFinite());
}

TEST(Controller, NanJointPositionGivesZeroCommandAndStatus) {
  const ivpf::Model model = model_with(ivpf::tuned());
  ivpf::Data data;
  ivpf::StepOutput out;
  ivpf::StepInput in = crowded_input();
  in.q[2] = std::numeric_limits<double>::quiet_NaN();
  ivpf::step(model, data, in, out);
  CHECK(out.status == ivpf::StepStatus::kInvalidInput);
  DOUBLES_EQUAL(0.0, out.qdot.norm(), 0.0);
}

TEST(Controller, NanObstacleIsReportedNotPropagated) {
  const ivpf::Model model = model_with(ivpf::tuned());
  ivpf::Data data;
  ivpf::StepOutput out;
  ivpf::StepInput in = crowded_input();
  std::get<geo::Sphere>(in.obstacles[1].shape).center.x() = std::numeric_limits<double>::infinity();
  ivpf::step(model, data, in, out);
  CHECK(out.status == ivpf::StepStatus::kDistanceFailure);
  CHECK(out.obstacles[1].distance_status == geo::DistanceStatus::kInvalidInput);
  CHECK(out.qdot.allFinite());
}

TEST(Controller, TooManyObstaclesIsInvalidInput) {
  const ivpf::Model model = model_with(ivpf::tuned());
  ivpf::Data data;
  ivpf::StepOutput out;
  ivpf::StepInput in = crowded_input();
  in.num_obstacles = 17;
  ivpf::step(model, data, in, out);
  CHECK(out.status == ivpf::StepStatus::kInvalidInput);
  DOUBLES_EQUAL(0.0, out.qdot.norm(), 0.0);
}

TEST(Controller, BadParametersAreRefusedByName) {
  ivpf::Parameters p = ivpf::tuned();
  p.rho_02 = 0.01;  // below rho_01
  ivpf::Model m;
  const hal::Result<> bad_rho = ivpf::make_model(kinematics::j2n6s200(), p, m);
  CHECK_FALSE(bad_rho.ok());
  STRCMP_CONTAINS("rho_02", bad_rho.message().c_str());
  p = ivpf::tuned();
  p.zeta = std::numeric_limits<double>::quiet_NaN();
  const hal::Result<> bad_zeta = ivpf::make_model(kinematics::j2n6s200(), p, m);
  CHECK_FALSE(bad_zeta.ok());
  STRCMP_CONTAINS("zeta", bad_zeta.message().c_str());
}

TEST(Controller, SpeedLimitScalesTheWholeVector) {
  ivpf::Parameters p = ivpf::tuned();
  p.zeta = 50.0;  // ask for far too much
  p.rho_g0 = 1.0;
  const ivpf::Model model = model_with(p);
  ivpf::Data data;
  ivpf::StepOutput out;
  ivpf::StepInput in;
  in.q = home();
  in.target.position = Vec3(0.5, 0.2, 0.3);
  ivpf::step(model, data, in, out);
  CHECK(out.limits_mask & ivpf::kLimitSpeed);
  const JointVector raw = out.qdot_att + out.qdot_rep;
  // Same direction, and the tightest joint exactly at its limit.
  DOUBLES_EQUAL(1.0, out.qdot.normalized().dot(raw.normalized()), 1e-12);
  double worst = 0.0;
  for (int i = 0; i < 6; ++i) {
    worst = std::max(worst, std::abs(out.qdot[i]) / model.robot.limits[static_cast<std::size_t>(i)].max_speed);
  }
  DOUBLES_EQUAL(1.0, worst, 1e-12);
}

TEST(Controller, PositionLimitIsNeverCrossed) {
  const ivpf::Model model = model_with(ivpf::tuned());
  ivpf::Data data;
  ivpf::StepOutput out;
  ivpf::StepInput in;
  // Joint 2 just inside its lower limit + margin, target that pulls it further down.
  in.q = home();
  in.q[1] = model.robot.limits[1].lower + model.params.joint_margin + 1e-3;
  JointVector q = in.q;
  in.target.position = Vec3(0.7, -0.3, 0.05);
  const double dt = 0.004;
  for (int i = 0; i < 3000; ++i) {
    in.q = q;
    ivpf::step(model, data, in, out);
    q += dt * out.qdot;
    for (int k = 0; k < 6; ++k) {
      const auto& lim = model.robot.limits[static_cast<std::size_t>(k)];
      if (!lim.continuous) {
        CHECK(q[k] >= lim.lower + model.params.joint_margin - 1e-9);
        CHECK(q[k] <= lim.upper - model.params.joint_margin + 1e-9);
      }
    }
  }
}

TEST(Controller, TangentialModeStartsBehindAWallAndEnds) {
  const ivpf::Model model = model_with(ivpf::tuned());
  ivpf::Data data;
  ivpf::StepOutput out;
  ivpf::StepInput in;
  in.q = home();
  kinematics::Data kd;
  kinematics::forward_kinematics(model.robot, in.q, kd);
  const Vec3 ee = kinematics::tool_pose(kd).translation();
  // A wall just in front of the end effector, across the straight line to the target.
  const Vec3 target = ee + Vec3(0.35, 0.0, 0.0);
  in.target.position = target;
  in.num_obstacles = 1;
  in.obstacles[0].id = 7;
  in.obstacles[0].shape = geo::Box{ee + Vec3(0.15, 0, 0), Eigen::Matrix3d::Identity(),
                                   Vec3(0.005, 0.15, 0.15)};
  ivpf::step(model, data, in, out);
  CHECK(out.tangential_active);
  CHECK_EQUAL(0, out.tangential_obstacle);
  CHECK(out.v_tan.norm() > model.params.delta);
  // Remove the wall: the mode ends at once.
  in.num_obstacles = 0;
  ivpf::step(model, data, in, out);
  CHECK_FALSE(out.tangential_active);
}

// Section 2.5: a link's repulsion is mapped through that link's own point Jacobian. One sphere
// near one link (one pair in range): the repulsive command moves only the joints before that link
// (joints link+1..6 exactly zero), and the point velocity it produces, J_i(O_j) qdot_rep, points
// the way the repulsive field says (the damped solve keeps the direction for a full-rank J_i).
TEST(Controller, OneLinkNearOneObstacleMovesOnlyTheJointsBeforeIt) {
  ivpf::Parameters p = ivpf::tuned();
  p.orientation = ivpf::OrientationMode::kNone;
  p.rho_01 = 0.035;  // a short range of action: the sphere reaches one body, not its neighbours
  const ivpf::Model model = model_with(p);
  kinematics::Data kin;
  kinematics::forward_kinematics(model.robot, home(), kin);
  int tested = 0;
  for (int frame = 1; frame <= 6; ++frame) {
    ivpf::StepInput in;
    in.q = home();
    in.target.position = kinematics::tool_pose(kin).translation() + Vec3(0.0, 0.0, 0.05);
    in.num_obstacles = 1;
    // Beside the middle of the segment between two frame origins (the middle of a link body, away
    // from the joints where two links' bodies meet), 2-3 cm from its surface.
    const Vec3 a = kin.frames[static_cast<std::size_t>(frame - 1)].translation();
    const Vec3 b = kin.frames[static_cast<std::size_t>(frame)].translation();
    if ((b - a).norm() < 0.1) continue;  // no body of its own between them
    const Vec3 mid = 0.5 * (a + b);
    Vec3 side = (b - a).cross(Vec3::UnitZ());
    if (side.norm() < 1e-6) side = (b - a).cross(Vec3::UnitX());
    in.obstacles[0].shape = geo::Sphere{mid + 0.1 * side.normalized(), 0.03};
    ivpf::Data data;
    ivpf::StepOutput out;
    ivpf::step(model, data, in, out);
    CHECK_TRUE(out.status == ivpf::StepStatus::kOk);
    const ivpf::ObstacleDiagnostics& dg = out.obstacles[0];
    if (dg.pairs_in_range != 1) continue;  // only the one-pair case isolates one link
    ++tested;
    const int link = dg.link;
    for (int k = link; k < kinematics::kDof; ++k) DOUBLES_EQUAL(0.0, out.qdot_rep[k], 0.0);
    CHECK(out.qdot_rep.head(link).norm() > 1e-6);
    kinematics::Jacobian j;
    kinematics::point_jacobian(data.kin, link, dg.o_j, j);
    const Vec3 achieved = j.topRows<3>() * out.qdot_rep;
    const Vec3 wanted = dg.terms.velocity;
    CHECK(wanted.norm() > 0.0);
    CHECK(achieved.dot(wanted) > 0.0);
    if (link >= 3) {  // three or more columns: the direction is kept
      CHECK_TEXT(achieved.normalized().dot(wanted.normalized()) > 0.999, ("link " + std::to_string(link)).c_str());
    }
    // The value: the damped solve of that link's columns for that velocity, in its SVD form,
    // with the damping the step reports (one pair: its own).
    const Eigen::MatrixXd jl = j.topRows<3>().leftCols(link);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jl, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const double lam = out.max_lambda_rep;
    Eigen::VectorXd expect = Eigen::VectorXd::Zero(link);
    for (Eigen::Index i = 0; i < svd.singularValues().size(); ++i) {
      const double sg = svd.singularValues()[i];
      if (sg > 1e-12) expect += sg / (sg * sg + lam * lam) * svd.matrixV().col(i) * svd.matrixU().col(i).dot(wanted);
    }
    CHECK_TEXT((out.qdot_rep.head(link) - expect).norm() <= 1e-9 * std::max(1.0, expect.norm()),
               ("link " + std::to_string(link)).c_str());
  }
  CHECK(tested >= 2);
}

