#pragma once
// The IVPF controller step: joint positions, target and obstacles in, joint velocities and full
// diagnostics out. One call per control cycle; no heap, no exceptions, no I/O, no clock.
#include <array>
#include <cstdint>

#include "hal/base/result.hpp"
#include "ivpf/damped_least_squares.hpp"
#include "ivpf/fields.hpp"
#include "ivpf/geometry/distance.hpp"
#include "ivpf/world/bodies.hpp"
#include "ivpf/world/self.hpp"
#include "ivpf/world/arm_world.hpp"
#include "kinematics/forward_kinematics.hpp"

namespace ivpf {

inline constexpr int kMaxObstacles = world::kMaxObstacles;

// An obstacle as the controller sees it this cycle: its shape where it is now (world
// coordinates) and its linear velocity.
struct Obstacle {
  geometry::Shape shape = geometry::Sphere{};
  Vec3 velocity = Vec3::Zero();
  int id = 0;
};

struct StepInput {
  kinematics::JointVector q = kinematics::JointVector::Zero();
  Target target;
  std::array<Obstacle, kMaxObstacles> obstacles{};
  int num_obstacles = 0;
};

enum class StepStatus : std::uint8_t {
  kOk = 0,
  kInvalidInput,   // NaN/inf joint positions, target or obstacle data: qdot = 0
  kInvalidParameters,
  kDistanceFailure,  // a distance query failed: that pair is ignored, others still act
};
const char* to_string(StepStatus s) noexcept;

// Bits of StepOutput::limits_mask.
enum LimitFlag : std::uint8_t {
  kLimitPosition = 1U << 0,  // a joint's speed was cut to stay inside its position limit
  kLimitSpeed = 1U << 1,     // the whole vector was scaled down to the joint speed limits
};

// Per obstacle: the (link, obstacle) pair with the smallest distance.
struct ObstacleDiagnostics {
  int id = 0;
  int link = 0;   // 1..6
  int body = 0;   // index into Model::bodies
  double rho_b = 0.0;
  Vec3 o_j = Vec3::Zero();
  Vec3 p_j = Vec3::Zero();
  RepulsiveTerms terms;  // of that closest pair
  int pairs_in_range = 0;  // (link, obstacle) pairs of this obstacle inside rho_0
  geometry::DistanceStatus distance_status = geometry::DistanceStatus::kOk;
};

struct StepOutput {
  kinematics::JointVector qdot = kinematics::JointVector::Zero();  // the command
  kinematics::JointVector qdot_att = kinematics::JointVector::Zero();
  kinematics::JointVector qdot_rep = kinematics::JointVector::Zero();
  Vec3 v_att = Vec3::Zero();  // attractive (and tangential, when active) linear velocity
  Vec3 w_att = Vec3::Zero();
  Vec3 v_tan = Vec3::Zero();
  double lambda_att = 0.0;    // damping of the end-effector solve
  double c_att = 0.0;
  double max_lambda_rep = 0.0;
  bool tangential_active = false;
  int tangential_obstacle = -1;
  Vec3 p_tan = Vec3::Zero();
  std::uint8_t limits_mask = 0;
  std::uint8_t position_limited_joints = 0;  // bit j: joint j+1 cut at its position limit
  double speed_scale = 1.0;
  Vec3 ee_position = Vec3::Zero();
  double d0 = 0.0;            // end effector to target
  double min_distance = 0.0;  // smallest link-obstacle distance this cycle (inf if none)
  int num_obstacles = 0;
  std::array<ObstacleDiagnostics, kMaxObstacles> obstacles{};
  StepStatus status = StepStatus::kOk;
};

// Constants: the robot (its limits, shoulder point and hand length included) and the parameters
// (validated once, by make_model()).
struct Model {
  kinematics::Model robot;
  Parameters params;
  world::Cell cell;  // the mounting plane (the safety layer keeps the arm off it)
};

// The exact (body, obstacle) distances ivpf::step computed this cycle, kept for the layers under
// the field (the safety filter, docs/safety.md "Cost"), so that no pair is computed twice. A pair's
// result is valid while `computed` has its bit and the obstacle's shape is the one recorded here;
// update_link_bodies() (every step) invalidates them all.
struct PairDistances {
  static constexpr int kPairs = kinematics::kMaxBodies * kMaxObstacles;
  std::array<geometry::DistanceResult, kPairs> result{};  // [obstacle * kMaxBodies + body]
  std::array<std::uint16_t, kMaxObstacles> computed{};      // bit b: body b of that obstacle
  std::array<geometry::Shape, kMaxObstacles> shape{};       // each obstacle as it was computed
  void clear() noexcept { computed.fill(0); }
  // The recorded result of (body, obstacle) when it was computed for exactly `obstacle_shape`;
  // nullptr otherwise.
  [[nodiscard]] const geometry::DistanceResult* find(int body, int obstacle,
                                                     const geometry::Shape& obstacle_shape) const noexcept;
  void store(int body, int obstacle, const geometry::DistanceResult& r) noexcept {
    result[static_cast<std::size_t>(obstacle * kinematics::kMaxBodies + body)] = r;
    mark(body, obstacle);
  }
  // Marks (body, obstacle) as computed, for a caller that wrote its result in place.
  void mark(int body, int obstacle) noexcept {
    computed[static_cast<std::size_t>(obstacle)] =
        static_cast<std::uint16_t>(computed[static_cast<std::size_t>(obstacle)] | (1U << body));
  }
};
static_assert(kinematics::kMaxBodies <= 16, "PairDistances::computed holds one bit per body");

// Scratch and cross-cycle state; sized at construction, reused every cycle.
struct Data {
  kinematics::Data kin;
  kinematics::Jacobian jac_tool;
  kinematics::Jacobian jac_point;
  world::ArmBodies arm;  // the link bodies in world, by update_link_bodies()
  PairDistances pairs;   // this cycle's exact distances (step fills, the safety filter reuses)
  // Tangential mode: started and ended by the rules in docs/ivpf.md.
  bool tangential_active = false;
  int tangential_obstacle = -1;  // index into StepInput::obstacles
  int tangential_obstacle_id = -1;
  Vec3 p_tan = Vec3::Zero();
  void reset() noexcept {
    tangential_active = false;
    tangential_obstacle = -1;
    tangential_obstacle_id = -1;
  }
};

// Builds the model; for bad parameters, an error whose reason is validate()'s message (naming the
// field). Start-up only: the error allocates.
hal::Result<> make_model(const kinematics::Model& robot, const Parameters& params, Model& out);

// One control cycle (IVPF, or the plain VPF baseline when params.vpf is set).
// NOLINTNEXTLINE(bugprone-exception-escape): nothing on this path throws (controller.cpp).
void step(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept;
// One control cycle of the plain VPF baseline, whatever params.vpf says (what step() runs when
// it is set): the same kinematics, broad phase and limits, with eqs. (1)-(8) for the fields.
// NOLINTNEXTLINE(bugprone-exception-escape): see step().
void step_vpf(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept;

// The link bodies of the arm at the configuration already in data.kin (world::place_bodies into
// data.arm); the recorded pair distances are dropped.
void update_link_bodies(const Model& model, Data& data) noexcept;

}  // namespace ivpf
