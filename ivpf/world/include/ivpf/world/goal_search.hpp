#pragma once
// The multi-seed IK goal search: configurations that put the tool on a target, by damped-least-
// squares descents (ik.hpp) from a start and from seeds drawn around it or anywhere in a window,
// kept when they converge, lie inside the joint limits and (with a world) keep their clearance;
// the nearest to the start first. The route planner's goals, the RRT* baseline's goal and
// `ivpf-sim ik` are this one search with their own options and generator.
//
// Contract: fixed size (at most kMaxGoals kept), no heap, noexcept, no clock. The generator is
// the caller's: the search draws one number per joint of every drawn seed, in joint order.
#include <array>
#include <limits>
#include <random>

#include "ivpf/world/arm_world.hpp"

namespace ivpf::world {

using kinematics::Quat;

inline constexpr int kMaxGoals = 4;

// Uniform numbers in [0, 1) for the seeds (the caller's generator).
class UnitSource {
 public:
  virtual double next() noexcept = 0;

 protected:
  UnitSource() = default;
  UnitSource(const UnitSource&) = default;
  UnitSource& operator=(const UnitSource&) = default;
  ~UnitSource() = default;
};

// A standard engine (e.g. std::mt19937) through std::uniform_real_distribution(0, 1).
template <typename Engine>
class EngineUnit final : public UnitSource {
 public:
  explicit EngineUnit(typename Engine::result_type seed) : engine_(seed) {}
  double next() noexcept override { return unit_(engine_); }

 private:
  Engine engine_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
};

// Where the null-space clearance refinement (ik_refine_clearance) of a position-only solution
// runs, if at all.
enum class Refine : std::uint8_t {
  kNever = 0,
  kConverged,  // right after the descent converged, before the turn wrap and the limits check
  kInLimits,   // after the limits check, on the clearance measured there
};

struct GoalSearchOptions {
  int attempts = 1;            // descents: the first from the start, the others from drawn seeds
  int iterations = 300;        // per descent (ik_descent)
  // Seeds: joint i is start_i + spread (u - 0.5) clamped to [lo_i, hi_i] ("near"), or
  // lo_i + (hi_i - lo_i) u ("anywhere"); seed k > 0 is "anywhere" when uniform_every > 0 and
  // k % uniform_every == 0, else "near".
  double spread = 1.2;         // [rad]
  int uniform_every = 0;
  std::array<double, kinematics::kDof> lo{};
  std::array<double, kinematics::kDof> hi{};
  // Converged: position error < position_tolerance and orientation error <= orientation_tolerance.
  double position_tolerance = 1e-4;      // [m]
  double orientation_tolerance = 1e-3;   // [rad]
  double limit_margin = 0.0;             // [rad] inside the position limits
  // Refinement (a world and a position-only target only): when the clearance is below
  // refine_below, climb to refine_to, then polish back onto the target; at most max_refined times.
  Refine refine = Refine::kNever;
  double refine_below = 0.0;   // [m]
  double refine_to = 0.0;      // [m]
  int max_refined = std::numeric_limits<int>::max();
  // Kept (with a world): clearance > min_clearance; and more than min_separation (infinity norm,
  // 0: no test) from every goal already kept. Of more than max_goals, the nearest to the start.
  double min_clearance = -std::numeric_limits<double>::infinity();  // [m]
  double min_separation = 0.0;  // [rad]
  int max_goals = 1;            // 1..kMaxGoals
};

struct Goal {
  JointVector q = JointVector::Zero();
  double clearance = std::numeric_limits<double>::infinity();  // +inf without a world
  double cost = 0.0;               // |q - start|
  double position_error = 0.0;     // [m] of the last descent
  double orientation_error = 0.0;  // [rad]
};

struct GoalSearchResult {
  std::array<Goal, kMaxGoals> goals{};  // the nearest to the start first
  int count = 0;
  int converged = 0;       // descents that reached the target
  int outside_limits = 0;  // ... then found outside the joint limits
  int in_collision = 0;    // ... then short of the clearance (or lost in the refinement)
  double closest = std::numeric_limits<double>::infinity();  // [m] smallest first-descent error
};

// The seed window of joint i: the position limits shrunk by `margin`, or start_i +- pi for a
// continuous joint.
void seed_window(const kinematics::Model& robot, const JointVector& start, double margin, GoalSearchOptions& o) noexcept;

// Searches IK solutions for the tool at `position` (and `orientation`, when not null) from
// `start`. `world` (may be null: no clearance, no refinement) measures the clearance; its robot
// is the one searched.
GoalSearchResult search_goals(const kinematics::Model& robot, const JointVector& start, const Vec3& position,
                              const Quat* orientation, const GoalSearchOptions& options, UnitSource& unit,
                              ArmWorld* world) noexcept;

}  // namespace ivpf::world
