// The safety layer (ivpf::safety::SafetyFilter, docs/safety.md): its constraints hold, it leaves a safe
// command alone, it brakes when nothing is safe, it allocates nothing, and -- the property the
// layer exists for -- on random static scenes with random nominal commands, integrated at the
// plant rate under the drives' acceleration limits, no distance ever falls to zero.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>
#include <string>
#include <type_traits>
#include <variant>

#include "alloc_counter.hpp"
#include "hal/base/splitmix.hpp"
#include "ivpf/controller.hpp"
#include "ivpf/safety/safety_filter.hpp"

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

// hal's splitmix64 (the same numbers everywhere) and random unit vectors.
class Rng : public hal::SplitMix64 {
 public:
  using SplitMix64::SplitMix64;
  Vec3 unit() {
    const double z = uniform(-1.0, 1.0);
    const double phi = uniform(0.0, 2.0 * std::numbers::pi);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
  }
};

struct Rig {
  ivpf::Model model;
  ivpf::Data data;
  ivpf::StepInput in;
  ivpf::safety::SafetyFilter filter;
  ivpf::safety::SafetyParameters sp;

  Rig() {
    const hal::Result<> made = ivpf::make_model(kinematics::j2n6s200(), ivpf::tuned(), model);
    CHECK_TEXT(made.ok(), made.message().c_str());
    in.q = home();
    in.target.position = Vec3(0.45, 0.0, 0.4);
  }
  // Kinematics, link bodies and the tool Jacobian at in.q (what ivpf::step leaves in data).
  void kinematics_at(const JointVector& q) {
    in.q = q;
    kinematics::forward_kinematics(model.robot, q, data.kin);
    ivpf::update_link_bodies(model, data);
    kinematics::tool_jacobian(data.kin, data.jac_tool);
  }
  // Smallest distance from the arm's bodies to any obstacle.
  [[nodiscard]] double min_distance() const {
    double best = 1e9;
    for (int j = 0; j < in.num_obstacles; ++j) {
      for (int b = 0; b < model.robot.num_bodies; ++b) {
        best = std::min(best, geo::distance(data.arm.shape[static_cast<std::size_t>(b)],
                                            in.obstacles[static_cast<std::size_t>(j)].shape)
                                  .distance);
      }
    }
    return best;
  }
  // The largest violation of any velocity damper by qdot, checked independently of the filter;
  // with share < 1 the approaching obstacles' closing speeds are counted at that share, with
  // retreat < 1 the retreat asked by pairs inside d_s at that share (kEvade's two shares).
  [[nodiscard]] double worst_damper_violation(const JointVector& qdot, double share = 1.0, double retreat = 1.0) const {
    double worst = -1e9;
    kinematics::Jacobian jac;
    for (int j = 0; j < in.num_obstacles; ++j) {
      const ivpf::Obstacle& ob = in.obstacles[static_cast<std::size_t>(j)];
      for (int b = 0; b < model.robot.num_bodies; ++b) {
        const geo::DistanceResult d = geo::distance(data.arm.shape[static_cast<std::size_t>(b)], ob.shape);
        if (d.distance >= sp.influence_distance) continue;
        kinematics::point_jacobian(data.kin, model.robot.bodies[static_cast<std::size_t>(b)].link, d.point_a, jac);
        const double closing = d.normal.dot(ob.velocity);
        const double approach = d.normal.dot(jac.topRows<3>() * qdot) - (closing < 0.0 ? share : 1.0) * closing;
        const double damper = sp.gain * (d.distance - sp.stopping_distance) /
                              (sp.influence_distance - sp.stopping_distance);
        const double allowed = damper < 0.0 ? retreat * damper : damper;
        worst = std::max(worst, approach - allowed);
      }
    }
    return worst;
  }
};

JointVector speed_limits(const ivpf::Model& m) {
  JointVector v;
  for (int j = 0; j < kinematics::kDof; ++j) {
    double vmax = m.params.speed_scale * m.robot.limits[static_cast<std::size_t>(j)].max_speed;
    if (m.params.max_joint_speed > 0.0) vmax = std::min(vmax, m.params.max_joint_speed);
    v[j] = vmax;
  }
  return v;
}

}  // namespace

TEST_GROUP(SafetyFilter){};

TEST(SafetyFilter, GivenNoObstacleInRange_ThenTheFieldsCommandPassesUnchanged) {
  Rig rig;
  rig.sp.joint_accel = 0.0;
  rig.kinematics_at(home());
  rig.in.num_obstacles = 1;
  rig.in.obstacles[0].shape = geo::Sphere{Vec3(1.2, 1.2, 1.2), 0.05};
  JointVector nominal;
  nominal << 0.1, -0.2, 0.15, 0.05, -0.1, 0.2;
  JointVector out = JointVector::Zero();
  const ivpf::safety::SafetyResult r = rig.filter.filter(rig.sp, rig.model, rig.data, rig.in, nominal, nominal, 0.004, out);
  CHECK(r.outcome == ivpf::safety::SafetyOutcome::kPassed);
  LONGS_EQUAL(0, r.pairs);
  CHECK((out - nominal).cwiseAbs().maxCoeff() == 0.0);
}

TEST(SafetyFilter, GivenAnObstacleAheadOfTheTool_WhenTheFieldDrivesAtIt_ThenEveryDamperHolds) {
  Rig rig;
  rig.sp.joint_accel = 0.0;
  rig.kinematics_at(home());
  const Vec3 ee = kinematics::tool_pose(rig.data.kin).translation();
  // A command that moves the tool along +x at 0.2 m/s, and a sphere 6 cm ahead of the tool.
  kinematics::Twist twist;
  twist << 0.2, 0.0, 0.0, 0.0, 0.0, 0.0;
  const JointVector nominal = rig.data.jac_tool.colPivHouseholderQr().solve(twist);
  rig.in.num_obstacles = 1;
  rig.in.obstacles[0].shape = geo::Sphere{ee + Vec3(0.10, 0.0, 0.0), 0.04};
  CHECK(rig.worst_damper_violation(nominal) > 0.05);  // the field's command breaks a damper
  JointVector out = JointVector::Zero();
  const ivpf::safety::SafetyResult r = rig.filter.filter(rig.sp, rig.model, rig.data, rig.in, nominal, nominal, 0.004, out);
  CHECK(r.outcome == ivpf::safety::SafetyOutcome::kProjected);
  CHECK(r.pairs >= 1);
  CHECK(r.active >= 1);
  CHECK(rig.worst_damper_violation(out) <= 1e-9);
  // The projection keeps the motion that does not approach: the tool still moves, not stopped.
  const Vec3 v_tool = rig.data.jac_tool.topRows<3>() * out;
  CHECK(v_tool.norm() < 0.2);
  CHECK(std::isfinite(v_tool.norm()));
}

TEST(SafetyFilter, GivenAnObstacleComingAtTheArm_ThenTheArmMustRetreatFasterThanItComes) {
  Rig rig;
  rig.sp.joint_accel = 0.0;
  rig.kinematics_at(home());
  const Vec3 ee = kinematics::tool_pose(rig.data.kin).translation();
  rig.in.num_obstacles = 1;
  rig.in.obstacles[0].shape = geo::Sphere{ee + Vec3(0.0, 0.0, 0.08), 0.03};
  rig.in.obstacles[0].velocity = Vec3(0.0, 0.0, -0.15);  // coming down at 15 cm/s
  const JointVector nominal = JointVector::Zero();        // the field would stay put
  CHECK(rig.worst_damper_violation(nominal) > 0.0);
  JointVector out = JointVector::Zero();
  const ivpf::safety::SafetyResult r = rig.filter.filter(rig.sp, rig.model, rig.data, rig.in, nominal, nominal, 0.004, out);
  CHECK(r.outcome == ivpf::safety::SafetyOutcome::kProjected);
  CHECK(rig.worst_damper_violation(out) <= 1e-9);
  const Vec3 v_tool = rig.data.jac_tool.topRows<3>() * out;
  CHECK(v_tool.z() < -0.01);  // the tool moves away, downwards
}

TEST(SafetyFilter, GivenNoSafeCommandExistsAndEvasionOff_ThenAControlledStopAtTheBrakingLimit) {
  Rig rig;
  rig.sp.joint_accel = 0.0;
  rig.sp.evade = false;
  rig.model.params.max_joint_speed = 0.01;  // far too slow to get out of the way
  rig.kinematics_at(home());
  const Vec3 ee = kinematics::tool_pose(rig.data.kin).translation();
  rig.in.num_obstacles = 1;
  rig.in.obstacles[0].shape = geo::Sphere{ee + Vec3(0.0, 0.0, 0.05), 0.03};
  rig.in.obstacles[0].velocity = Vec3(0.0, 0.0, -1.0);
  JointVector previous;
  previous << 0.2, -0.1, 0.005, 0.0, 0.3, -0.3;
  JointVector out = JointVector::Zero();
  const double dt = 0.004;
  const ivpf::safety::SafetyResult r =
      rig.filter.filter(rig.sp, rig.model, rig.data, rig.in, JointVector::Zero(), previous, dt, out);
  CHECK(r.outcome == ivpf::safety::SafetyOutcome::kStop);
  const double step = rig.sp.brake_decel * dt;
  for (int j = 0; j < kinematics::kDof; ++j) {
    const double expect = std::abs(previous[j]) <= step ? 0.0 : previous[j] - std::copysign(step, previous[j]);
    DOUBLES_EQUAL(expect, out[j], 1e-15);
  }
}

namespace {
// A sphere 5 cm above the tool coming down at 1 m/s, on an arm capped at 0.01 rad/s per joint:
// no command matches its approach.
void mover_faster_than_the_arm(Rig& rig) {
  rig.sp.joint_accel = 0.0;
  rig.model.params.max_joint_speed = 0.01;
  rig.kinematics_at(home());
  const Vec3 ee = kinematics::tool_pose(rig.data.kin).translation();
  rig.in.num_obstacles = 1;
  rig.in.obstacles[0].shape = geo::Sphere{ee + Vec3(0.0, 0.0, 0.05), 0.03};
  rig.in.obstacles[0].velocity = Vec3(0.0, 0.0, -1.0);
}
}  // namespace

TEST(SafetyFilter, GivenAMoverFasterThanTheArmCanRetreat_ThenTheArmRetreatsWithinItsSpeedBoxesInsteadOfStopping) {
  Rig rig;
  mover_faster_than_the_arm(rig);
  JointVector previous;
  previous << 0.2, -0.1, 0.005, 0.0, 0.3, -0.3;
  JointVector out = JointVector::Zero();
  const ivpf::safety::SafetyResult r =
      rig.filter.filter(rig.sp, rig.model, rig.data, rig.in, JointVector::Zero(), previous, 0.004, out);
  CHECK_TEXT(r.outcome == ivpf::safety::SafetyOutcome::kEvade, ivpf::safety::to_string(r.outcome));
  CHECK(r.evade_share >= 0.0 && r.evade_share < 1.0);
  // Not safe against the whole approach (else no evasion), safe against the share it reports.
  CHECK(rig.worst_damper_violation(out, 1.0) > 1e-6);
  CHECK(rig.worst_damper_violation(out, r.evade_share) <= 1e-9);
  // The share is the largest one (to the bisection's 1/1024): the same mover slowed to the share is
  // matched in full (projected), slowed to the share + 1/64 it is still too fast (evaded).
  {
    Rig slower;
    mover_faster_than_the_arm(slower);
    slower.in.obstacles[0].velocity *= r.evade_share;
    JointVector x = JointVector::Zero();
    const ivpf::safety::SafetyResult rs =
        slower.filter.filter(slower.sp, slower.model, slower.data, slower.in, JointVector::Zero(), previous, 0.004, x);
    CHECK_TEXT(rs.outcome == ivpf::safety::SafetyOutcome::kProjected || rs.outcome == ivpf::safety::SafetyOutcome::kPassed,
               ivpf::safety::to_string(rs.outcome));
    slower.in.obstacles[0].velocity *= (r.evade_share + 1.0 / 64.0) / std::max(r.evade_share, 1e-9);
    if (r.evade_share > 0.0 && r.evade_share + 1.0 / 64.0 < 1.0) {
      const ivpf::safety::SafetyResult rf =
          slower.filter.filter(slower.sp, slower.model, slower.data, slower.in, JointVector::Zero(), previous, 0.004, x);
      CHECK_TEXT(rf.outcome == ivpf::safety::SafetyOutcome::kEvade, ivpf::safety::to_string(rf.outcome));
    }
  }
  for (int j = 0; j < kinematics::kDof; ++j) CHECK(std::abs(out[j]) <= 0.01 + 1e-12);
  CHECK(out.cwiseAbs().maxCoeff() > 0.009);  // at least one joint at its limit
  // The arm moves away: with the sphere held where it is, the clearance grows along the command.
  const double before = rig.min_distance();
  rig.kinematics_at(home() + 0.5 * out);
  CHECK(rig.min_distance() > before + 1e-4);
}

TEST(SafetyFilter, GivenAMoverAndAStaticObstacle_WhenEvading_ThenEveryStaticDamperHoldsInFull) {
  Rig rig;
  mover_faster_than_the_arm(rig);
  const Vec3 ee = kinematics::tool_pose(rig.data.kin).translation();
  rig.in.num_obstacles = 2;
  rig.in.obstacles[1].shape = geo::Sphere{ee + Vec3(0.0, -0.16, -0.02), 0.03};  // beside the hand, static
  rig.in.obstacles[1].velocity = Vec3::Zero();
  JointVector out = JointVector::Zero();
  const ivpf::safety::SafetyResult r = rig.filter.filter(rig.sp, rig.model, rig.data, rig.in, JointVector::Zero(),
                                                 JointVector::Zero(), 0.004, out);
  CHECK_TEXT(r.outcome == ivpf::safety::SafetyOutcome::kEvade, ivpf::safety::to_string(r.outcome));
  // The static sphere's rows have no closing speed to share: only the mover's are scaled, so the
  // check at the reported share is the static damper in full.
  CHECK(rig.worst_damper_violation(out, r.evade_share) <= 1e-9);
  ivpf::StepInput only_static = rig.in;
  rig.in.num_obstacles = 1;
  rig.in.obstacles[0] = only_static.obstacles[1];
  CHECK(rig.worst_damper_violation(out, 1.0) <= 1e-9);
}

namespace {
// A static sphere 1 mm from the tool (inside d_s = 5 mm) on an arm too slow to leave it as fast
// as the damper asks (about 1 cm/s).
void inside_the_stopping_distance(Rig& rig) {
  rig.sp.joint_accel = 0.0;
  rig.model.params.max_joint_speed = 1e-4;  // the damper asks for about 1 cm/s of retreat
  rig.kinematics_at(home());
  const Vec3 ee = kinematics::tool_pose(rig.data.kin).translation();
  rig.in.num_obstacles = 1;
  rig.in.obstacles[0].shape = geo::Sphere{ee + Vec3(0.0, 0.0, 0.08), 0.03};
  const double d = rig.min_distance();
  // Grown until the clearance is 1 mm, inside d_s = 5 mm.
  rig.in.obstacles[0].shape = geo::Sphere{ee + Vec3(0.0, 0.0, 0.08), 0.03 + d - 0.001};
  DOUBLES_EQUAL(0.001, rig.min_distance(), 1e-9);
}
}  // namespace

TEST(SafetyFilter, GivenAPairInsideTheStoppingDistanceAndNoRetreatFastEnough_ThenTheArmLeavesItAsFastAsItCan) {
  Rig rig;
  inside_the_stopping_distance(rig);
  JointVector previous = JointVector::Constant(0.05);  // moving: a stop would keep it moving a while
  JointVector out = JointVector::Zero();
  const ivpf::safety::SafetyResult r =
      rig.filter.filter(rig.sp, rig.model, rig.data, rig.in, JointVector::Zero(), previous, 0.004, out);
  CHECK_TEXT(r.outcome == ivpf::safety::SafetyOutcome::kEvade, ivpf::safety::to_string(r.outcome));
  DOUBLES_EQUAL(0.0, r.evade_share, 0.0);  // no mover here: the first stage finds nothing
  CHECK(r.retreat_share >= 0.0 && r.retreat_share < 1.0);
  for (int j = 0; j < kinematics::kDof; ++j) CHECK(std::abs(out[j]) <= 1e-4 + 1e-15);
  // The retreat it reports is met (the pair's damper at that share), not the whole one, and the
  // arm does come away.
  CHECK(rig.worst_damper_violation(out, 1.0, 1.0) > 0.0);
  CHECK(rig.worst_damper_violation(out, 1.0, r.retreat_share) <= 1e-12);
  const double before = rig.min_distance();
  rig.kinematics_at(home() + 10.0 * out);
  CHECK(rig.min_distance() > before);
}

TEST(SafetyFilter, GivenAPairInsideTheStoppingDistanceAndEvasionOff_ThenAControlledStop) {
  Rig rig;
  inside_the_stopping_distance(rig);
  rig.sp.evade = false;
  JointVector previous = JointVector::Constant(0.05);
  JointVector out = JointVector::Zero();
  const ivpf::safety::SafetyResult r =
      rig.filter.filter(rig.sp, rig.model, rig.data, rig.in, JointVector::Zero(), previous, 0.004, out);
  CHECK_TEXT(r.outcome == ivpf::safety::SafetyOutcome::kStop, ivpf::safety::to_string(r.outcome));
  for (int j = 0; j < kinematics::kDof; ++j) DOUBLES_EQUAL(0.05 - rig.sp.brake_decel * 0.004, out[j], 1e-15);
}

TEST(SafetyFilter, GivenANonFiniteCommand_ThenBrakesInsteadOfPassingGarbage) {
  Rig rig;
  rig.kinematics_at(home());
  JointVector nominal = JointVector::Zero();
  nominal[2] = std::nan("");
  JointVector previous = JointVector::Constant(0.001);
  JointVector out = JointVector::Constant(7.0);
  const ivpf::safety::SafetyResult r = rig.filter.filter(rig.sp, rig.model, rig.data, rig.in, nominal, previous, 0.004, out);
  CHECK(r.outcome == ivpf::safety::SafetyOutcome::kSolverFailure);
  CHECK(out.allFinite());
  DOUBLES_EQUAL(0.0, out.cwiseAbs().maxCoeff(), 0.0);
}

TEST(SafetyFilter, AccelerationLimitsHoldWhereTheyLeaveASafeCommand) {
  Rig rig;
  rig.kinematics_at(home());
  rig.in.num_obstacles = 0;
  JointVector nominal;
  nominal << 0.5, -0.5, 0.5, -0.5, 0.5, -0.5;
  const JointVector previous = JointVector::Zero();
  JointVector out = JointVector::Zero();
  const double dt = 0.004;
  const ivpf::safety::SafetyResult r = rig.filter.filter(rig.sp, rig.model, rig.data, rig.in, nominal, previous, dt, out);
  CHECK(r.outcome == ivpf::safety::SafetyOutcome::kProjected);
  CHECK((out - previous).cwiseAbs().maxCoeff() <= rig.sp.joint_accel * dt + 1e-12);
}

// The property: 200 random static scenes (20 under the sanitizers and qemu-user) (1-4 spheres, boxes or capsules near the arm), each with
// a random nominal joint velocity redrawn every 0.4 s; the command filtered at 250 Hz and
// integrated at 1 kHz with 4 rad/s^2 acceleration limits for 3 s. No distance may reach zero.
// The same scenes without the filter must collide often, or the test proves nothing.
// Under the sanitizers (about 100x slower) and under qemu-user in the cross build (about 40x) a
// tenth of the scenes, the same generator.
#if defined(__SANITIZE_ADDRESS__) || defined(IVPF_EMULATED_TARGET)
constexpr int kPropertyScenes = 20;
#else
constexpr int kPropertyScenes = 200;
#endif

TEST(SafetyFilter, PropertyRandomStaticScenesNeverReachContact) {
  constexpr int kScenes = kPropertyScenes;
  constexpr double kControlDt = 0.004;
  constexpr int kSub = 4;
  constexpr double kAccel = 4.0;
  int contacts_filtered = 0;
  int contacts_unfiltered = 0;
  int active_cycles = 0;
  int stop_cycles = 0;
  double closest = 1e9;
  for (int scene = 0; scene < kScenes; ++scene) {
    for (int filtered = 0; filtered < 2; ++filtered) {
      Rig rig;
      Rng rng(std::uint64_t{0xC0FFEE} + static_cast<std::uint64_t>(scene));
      JointVector q = home();
      for (int j = 0; j < kinematics::kDof; ++j) q[j] += rng.uniform(-0.3, 0.3);
      rig.kinematics_at(q);
      const int n = 1 + static_cast<int>(rng.next() % 4);
      rig.in.num_obstacles = 0;
      for (int k = 0; k < n; ++k) {
        // Around a random body of the arm, 4-20 cm from its bound.
        const int b = static_cast<int>(rng.next() % static_cast<std::uint64_t>(rig.model.robot.num_bodies));
        const ivpf::world::Bound& bb = rig.data.arm.bound[static_cast<std::size_t>(b)];
        const Vec3 c = bb.center + (bb.radius + rng.uniform(0.06, 0.22)) * rng.unit();
        ivpf::Obstacle& o = rig.in.obstacles[static_cast<std::size_t>(rig.in.num_obstacles)];
        const double kind = rng.uniform(0.0, 3.0);
        if (kind < 1.0) {
          o.shape = geo::Sphere{c, rng.uniform(0.02, 0.07)};
        } else if (kind < 2.0) {
          const Vec3 axis = rng.unit();
          o.shape = geo::Capsule{c - 0.06 * axis, c + 0.06 * axis, rng.uniform(0.02, 0.05)};
        } else {
          const Eigen::Matrix3d rot = Eigen::Quaterniond(Eigen::AngleAxisd(rng.uniform(0.0, 3.0), rng.unit()))
                                          .toRotationMatrix();
          o.shape = geo::Box{c, rot, Vec3(rng.uniform(0.005, 0.1), rng.uniform(0.02, 0.1), rng.uniform(0.02, 0.1))};
        }
        o.id = k;
        ++rig.in.num_obstacles;
        if (rig.min_distance() <= 0.02) --rig.in.num_obstacles;  // never start in (near) contact
      }
      const JointVector vmax = speed_limits(rig.model);
      JointVector v = JointVector::Zero();  // the drives' actual velocity
      JointVector cmd = JointVector::Zero();
      JointVector nominal = JointVector::Zero();
      bool touched = false;
      for (int cycle = 0; cycle < 750 && !touched; ++cycle) {
        if (cycle % 100 == 0) {
          for (int j = 0; j < kinematics::kDof; ++j) nominal[j] = rng.uniform(-1.0, 1.0) * vmax[j];
        }
        rig.kinematics_at(q);
        if (filtered == 1) {
          JointVector out;
          const ivpf::safety::SafetyResult r = rig.filter.filter(rig.sp, rig.model, rig.data, rig.in, nominal, cmd, kControlDt, out);
          if (r.outcome != ivpf::safety::SafetyOutcome::kPassed) ++active_cycles;
          if (r.outcome == ivpf::safety::SafetyOutcome::kStop || r.outcome == ivpf::safety::SafetyOutcome::kSolverFailure) ++stop_cycles;
          cmd = out;
        } else {
          cmd = nominal;
        }
        for (int s = 0; s < kSub; ++s) {
          const double h = kControlDt / kSub;
          for (int j = 0; j < kinematics::kDof; ++j) {
            v[j] += std::clamp(cmd[j] - v[j], -kAccel * h, kAccel * h);
            q[j] += v[j] * h;
          }
          kinematics::forward_kinematics(rig.model.robot, q, rig.data.kin);
          ivpf::update_link_bodies(rig.model, rig.data);
          const double d = rig.min_distance();
          if (filtered == 1) closest = std::min(closest, d);
          if (d <= 0.0) touched = true;
        }
      }
      (filtered == 1 ? contacts_filtered : contacts_unfiltered) += touched ? 1 : 0;
    }
  }
  std::printf("\n  safety property: %d/%d scenes in contact unfiltered, %d filtered; closest %.4f m; layer active "
              "in %d cycles, stopped in %d",
              contacts_unfiltered, kScenes, contacts_filtered, closest, active_cycles, stop_cycles);
  CHECK(contacts_unfiltered >= kScenes / 8);  // the scenes are dangerous
  LONGS_EQUAL(0, contacts_filtered);
  CHECK(closest > 0.0);
}

// The filter reuses the exact distances ivpf::step recorded in Data::pairs. On random scenes (every
// shape, overlaps included, moving obstacles) its command and its report must be the same, bit
// for bit, as when it computes every pair itself (the record cleared).
TEST(SafetyFilter, GivenTheStepsRecordedDistances_ThenTheFilterIsBitIdenticalToComputingThemAll) {
  constexpr int kScenes = 400;
  int reused = 0;
  int recomputed = 0;
  int projected = 0;
  auto rig = std::make_unique<Rig>();
  auto cleared = std::make_unique<ivpf::Data>();
  ivpf::safety::SafetyFilter& with_record = rig->filter;
  auto without_record = std::make_unique<ivpf::safety::SafetyFilter>();
  Rng rng(0x5EED);
  for (int scene = 0; scene < kScenes; ++scene) {
    JointVector q = home();
    for (int j = 0; j < kinematics::kDof; ++j) q[j] += rng.uniform(-0.5, 0.5);
    rig->kinematics_at(q);
    rig->in.num_obstacles = 1 + static_cast<int>(rng.next() % ivpf::kMaxObstacles);
    for (int k = 0; k < rig->in.num_obstacles; ++k) {
      const int b = static_cast<int>(rng.next() % static_cast<std::uint64_t>(rig->model.robot.num_bodies));
      const ivpf::world::Bound& bb = rig->data.arm.bound[static_cast<std::size_t>(b)];
      const Vec3 c = bb.center + (bb.radius + rng.uniform(-0.08, 0.25)) * rng.unit();
      ivpf::Obstacle& o = rig->in.obstacles[static_cast<std::size_t>(k)];
      const double kind = rng.uniform(0.0, 3.0);
      if (kind < 1.0) {
        o.shape = geo::Sphere{c, rng.uniform(0.02, 0.07)};
      } else if (kind < 2.0) {
        const Vec3 axis = rng.unit();
        o.shape = geo::Capsule{c - 0.06 * axis, c + 0.06 * axis, rng.uniform(0.02, 0.05)};
      } else {
        const Eigen::Matrix3d rot =
            Eigen::Quaterniond(Eigen::AngleAxisd(rng.uniform(0.0, 3.0), rng.unit())).toRotationMatrix();
        o.shape = geo::Box{c, rot, Vec3(rng.uniform(0.005, 0.1), rng.uniform(0.02, 0.1), rng.uniform(0.02, 0.1))};
      }
      o.velocity = rng.uniform(0.0, 0.3) * rng.unit();
      o.id = k;
    }
    ivpf::StepOutput out;
    ivpf::step(rig->model, rig->data, rig->in, out);
    for (int j = 0; j < rig->in.num_obstacles; ++j) {
      for (int b = 0; b < rig->model.robot.num_bodies; ++b) {
        const geo::DistanceResult* d = rig->data.pairs.find(b, j, rig->in.obstacles[static_cast<std::size_t>(j)].shape);
        if (d != nullptr && d->distance < rig->sp.influence_distance) ++reused;
      }
    }
    *cleared = rig->data;
    cleared->pairs.clear();
    // Some scenes move an obstacle after the step: its record must not be used.
    if (scene % 7 == 3) {
      auto& moved = rig->in.obstacles[0].shape;
      std::visit([](auto& sh) {
        if constexpr (std::is_same_v<std::decay_t<decltype(sh)>, geo::Capsule>) {
          sh.a.x() += 0.01;
          sh.b.x() += 0.01;
        } else if constexpr (std::is_same_v<std::decay_t<decltype(sh)>, geo::ConvexHull>) {
          sh.radius += 0.01;
        } else {
          sh.center.x() += 0.01;
        }
      }, moved);
      ++recomputed;
      for (int b = 0; b < rig->model.robot.num_bodies; ++b) CHECK(rig->data.pairs.find(b, 0, moved) == nullptr);
    }
    JointVector nominal = out.qdot;
    JointVector previous = out.qdot;
    for (int j = 0; j < kinematics::kDof; ++j) {
      nominal[j] += rng.uniform(-0.6, 0.6);
      previous[j] += rng.uniform(-0.05, 0.05);
    }
    JointVector qa = JointVector::Zero();
    JointVector qb = JointVector::Zero();
    const ivpf::safety::SafetyResult ra =
        with_record.filter(rig->sp, rig->model, rig->data, rig->in, nominal, previous, 0.004, qa);
    const ivpf::safety::SafetyResult rb =
        without_record->filter(rig->sp, rig->model, *cleared, rig->in, nominal, previous, 0.004, qb);
    CHECK(std::memcmp(qa.data(), qb.data(), sizeof(double) * kinematics::kDof) == 0);
    CHECK(ra.outcome == rb.outcome);
    LONGS_EQUAL(rb.pairs, ra.pairs);
    LONGS_EQUAL(rb.active, ra.active);
    LONGS_EQUAL(rb.iterations, ra.iterations);
    LONGS_EQUAL(rb.limiting_obstacle, ra.limiting_obstacle);
    CHECK(std::memcmp(&ra.min_slack, &rb.min_slack, sizeof(double)) == 0);
    projected += ra.outcome != ivpf::safety::SafetyOutcome::kPassed ? 1 : 0;
  }
  std::printf("\n  pair record: %d pairs within the influence distance reused over %d scenes (%d with a moved "
              "obstacle), %d filtered commands changed",
              reused, kScenes, recomputed, projected);
  CHECK(reused > 10 * kScenes);      // the record is really used...
  CHECK(projected > kScenes / 10);   // ...on commands the layer really changes
}

TEST(SafetyFilter, NoAllocationWhileFiltering) {
  Rig rig;
  rig.kinematics_at(home());
  rig.in.num_obstacles = ivpf::kMaxObstacles;
  for (int j = 0; j < ivpf::kMaxObstacles; ++j) {
    const double a = 2.0 * std::numbers::pi * j / ivpf::kMaxObstacles;
    rig.in.obstacles[static_cast<std::size_t>(j)].shape =
        geo::Sphere{Vec3(0.35 * std::cos(a), 0.35 * std::sin(a), 0.2 + 0.03 * j), 0.05};
  }
  JointVector nominal;
  nominal << 0.3, -0.3, 0.3, -0.3, 0.3, -0.3;
  JointVector out = JointVector::Zero();
  JointVector prev = JointVector::Zero();
  int pairs = 0;
  ivpf::test::AllocScope scope;
  for (int i = 0; i < 2000; ++i) {
    const ivpf::safety::SafetyResult r = rig.filter.filter(rig.sp, rig.model, rig.data, rig.in, nominal, prev, 0.004, out);
    pairs = std::max(pairs, r.pairs);
    prev = out;
  }
  const ivpf::test::AllocStats st = scope.stats();
  CHECK(pairs > 0);
  if (ivpf::test::alloc_counting_available()) {
    CHECK_EQUAL(0U, st.allocations);
  }
}

TEST_GROUP(SafetyParameters){};

TEST(SafetyParameters, DefaultsAreValidAndEveryNameInTheTableSetsItsField) {
  ivpf::safety::SafetyParameters p;
  CHECK(ivpf::safety::validate(p) == nullptr);
  int names = 0;
  for (const char* const* n = ivpf::safety::safety_parameter_names(); *n != nullptr; ++n) {
    ivpf::safety::SafetyParameters q;
    CHECK_TEXT(ivpf::safety::set_safety_parameter(q, *n, 0.5), *n);
    double back = -1.0;
    CHECK_TEXT(ivpf::safety::get_safety_parameter(q, *n, back), *n);
    const std::string name(*n);
    CHECK_TEXT(back == 0.5 || (back == 1.0 && (name == "enabled" || name == "evade" || name == "max_iterations")),
               *n);
    ++names;
  }
  LONGS_EQUAL(14, names);
  CHECK(ivpf::safety::set_safety_parameter(p, "gain", 0.2));
  DOUBLES_EQUAL(0.2, p.gain, 0.0);
  CHECK_FALSE(ivpf::safety::set_safety_parameter(p, "gian", 0.2));
  CHECK_FALSE(ivpf::safety::set_safety_parameter(p, "gain", std::nan("")));
}

TEST(SafetyParameters, ValidateNamesTheField) {
  ivpf::safety::SafetyParameters p;
  p.stopping_distance = 0.2;
  STRCMP_CONTAINS("stopping_distance", ivpf::safety::validate(p));
  p = ivpf::safety::SafetyParameters{};
  p.gain = 1.5;  // the stop from 1.5 m/s needs more than the influence distance
  STRCMP_CONTAINS("influence_distance - stopping_distance", ivpf::safety::validate(p));
  p = ivpf::safety::SafetyParameters{};
  p.joint_weight = 0.0;
  STRCMP_CONTAINS("joint_weight", ivpf::safety::validate(p));
}
