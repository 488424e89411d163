// The safety layer keeps the arm off itself and off its cell: the mounting plane, fixed shapes and
// keep-out zones (docs/safety.md, "The arm itself and the cell"). Property: from random configurations clear of itself, random
// nominal commands (each joint up to its speed limit, redrawn every 0.2 s, drives' acceleration
// limits as the simulator's plant has them) filtered every cycle and integrated never bring a self
// pair or a body and the plane below zero; the same commands unfiltered do, often.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "ivpf/cell_obstacles.hpp"
#include "ivpf/controller.hpp"
#include "ivpf/parameters.hpp"
#include "ivpf/safety/safety_filter.hpp"
#include "ivpf/world/self.hpp"
#include "test_cell.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using kinematics::JointVector;
namespace world = ivpf::world;

namespace {

constexpr double kDt = 1.0 / 250.0;
constexpr double kAccel = 4.0;  // rad/s^2, the drives' limit (SafetyParameters::joint_accel)

JointVector random_q(const kinematics::Model& m, std::mt19937_64& rng) {
  JointVector q;
  for (int i = 0; i < kinematics::kDof; ++i) {
    const kinematics::JointLimit& lim = m.limits[static_cast<std::size_t>(i)];
    const double lo = lim.continuous ? -std::numbers::pi : lim.lower + 0.1;
    const double hi = lim.continuous ? std::numbers::pi : lim.upper - 0.1;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

double self_distance(const ivpf::Model& m, const JointVector& q) {
  return world::nearest_self(m.robot, m.cell, world::bodies_at(m.robot, q)).result.distance;
}

struct Outcome {
  double min_self = 1e9;
  int runs = 0;
};


// `filtered`: through the safety layer; else the nominal command as it is (both through the
// drives' acceleration limit). In `cell` (the mounting plane alone by default).
Outcome run_property(bool filtered, int runs, std::uint64_t seed, const world::Cell& cell = world::Cell{}) {
  ivpf::Model model;
  CHECK(ivpf::make_model(kinematics::j2n6s200(), ivpf::tuned(), model).ok());
  model.cell = cell;
  ivpf::Data data;
  ivpf::StepInput in;  // no obstacles: the arm, itself and the plane only
  ivpf::safety::SafetyFilter filter;
  const ivpf::safety::SafetyParameters sp;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Outcome o;
  while (o.runs < runs) {
    JointVector q = random_q(model.robot, rng);
    if (self_distance(model, q) < 0.03) continue;  // start clear of itself and the plane
    ++o.runs;
    JointVector nominal = JointVector::Zero();
    JointVector previous = JointVector::Zero();
    for (int k = 0; k < 750; ++k) {  // 3 s
      if (k % 50 == 0) {
        for (int j = 0; j < kinematics::kDof; ++j) {
          nominal[j] = u(rng) * model.robot.limits[static_cast<std::size_t>(j)].max_speed;
        }
      }
      JointVector cmd = nominal;
      if (filtered) {
        in.q = q;
        kinematics::forward_kinematics(model.robot, q, data.kin);
        ivpf::update_link_bodies(model, data);
        kinematics::tool_jacobian(data.kin, data.jac_tool);
        filter.filter(sp, model, data, in, nominal, previous, kDt, cmd);
      }
      // The drives: the command reached within the acceleration limit.
      for (int j = 0; j < kinematics::kDof; ++j) {
        cmd[j] = std::clamp(cmd[j], previous[j] - kAccel * kDt, previous[j] + kAccel * kDt);
      }
      q += kDt * cmd;
      previous = cmd;
      o.min_self = std::min(o.min_self, self_distance(model, q));
    }
  }
  return o;
}

}  // namespace

TEST_GROUP(SelfDampers){};

TEST(SelfDampers, RandomCommandsThroughTheLayerNeverTouchTheArmOrThePlane) {
#ifdef IVPF_EMULATED_TARGET
  constexpr int kRuns = 10;  // under qemu-user (the aarch64 stage)
#else
  constexpr int kRuns = 40;
#endif
  const Outcome unfiltered = run_property(false, kRuns, 31);
  const Outcome filtered = run_property(true, kRuns, 31);
  char msg[160];
  std::snprintf(msg, sizeof msg, "smallest self/plane distance: unfiltered %.4f m, filtered %.4f m", unfiltered.min_self,
                filtered.min_self);
  UT_PRINT(msg);
  CHECK_TEXT(unfiltered.min_self < -0.01, msg);  // the commands do drive the arm into itself
  CHECK_TEXT(filtered.min_self > 0.0, msg);
}

TEST(SelfDampers, RandomCommandsThroughTheLayerNeverEnterTheCellsShapesOrZones) {
#ifdef IVPF_EMULATED_TARGET
  constexpr int kRuns = 10;
#else
  constexpr int kRuns = 40;
#endif
  const world::Cell cell = test_support::cluttered_cell();
  const Outcome unfiltered = run_property(false, kRuns, 47, cell);
  const Outcome filtered = run_property(true, kRuns, 47, cell);
  char msg[160];
  std::snprintf(msg, sizeof msg, "smallest self/cell distance: unfiltered %.4f m, filtered %.4f m", unfiltered.min_self,
                filtered.min_self);
  UT_PRINT(msg);
  CHECK_TEXT(unfiltered.min_self < -0.01, msg);
  CHECK_TEXT(filtered.min_self > 0.0, msg);
}

// The cell's fixed shapes join the field's obstacles after the sensor's, static, while there is room.
TEST(SelfDampers, CellShapesAreAppendedToTheFieldsObstaclesWhileThereIsRoom) {
  const world::Cell cell = test_support::cluttered_cell();  // 3 shapes, 2 zones
  ivpf::StepInput in;
  in.num_obstacles = 2;
  LONGS_EQUAL(3, ivpf::append_cell_shapes(cell, in));
  LONGS_EQUAL(5, in.num_obstacles);
  for (int k = 0; k < 3; ++k) {
    const ivpf::Obstacle& o = in.obstacles[static_cast<std::size_t>(2 + k)];
    LONGS_EQUAL(ivpf::kCellObstacleId + k, o.id);
    CHECK(o.velocity.isZero(0.0));
    LONGS_EQUAL(static_cast<long>(cell.shapes[static_cast<std::size_t>(k)].shape.index()), static_cast<long>(o.shape.index()));
  }
  in.num_obstacles = ivpf::kMaxObstacles - 1;  // one slot left: one shape; the others stay cell elements only
  LONGS_EQUAL(1, ivpf::append_cell_shapes(cell, in));
  LONGS_EQUAL(ivpf::kMaxObstacles, in.num_obstacles);
  LONGS_EQUAL(0, ivpf::append_cell_shapes(cell, in));
}

TEST(SelfDampers, ValidationNamesTheSelfParameters) {
  ivpf::safety::SafetyParameters p;
  p.self_influence_distance = 0.004;  // below d_s
  STRCMP_CONTAINS("self_influence_distance", ivpf::safety::validate(p));
  p = ivpf::safety::SafetyParameters{};
  p.self_gain = 0.5;  // 0.5 m/s over 5.5 cm: more than point_decel
  STRCMP_CONTAINS("self", ivpf::safety::validate(p));
}
