#pragma once
// sim::report::RunMetrics: the one place the metrics of a run are computed, whatever moved the arm: the
// paper's metrics (d0, d1, d2, arrival, time, path length, peak joint speed, jerk), the contact
// accounting of docs/safety.md and the recorded series. The in-process runs feed it through
// RunRecorder (field only, firmware in the loop, RRT* path execution); `ivpf-sim e2e` feeds it
// the firmware's telemetry (sim_host/cli/src/e2e.hpp).
#include <vector>

#include "kinematics/forward_kinematics.hpp"
#include "sim/run_result.hpp"

namespace sim::report {

// Per obstacle: the arm body closest to it, as the contact accounting needs it.
struct ObstacleProximity {
  double distance = 0.0;
  int link = 0;          // 1..6
  Vec3 point_arm = Vec3::Zero();
  Vec3 normal = Vec3::UnitX();  // from the arm towards the obstacle
};

// The arm's bodies at q against every obstacle of `s` at time t (per_obstacle in the order of
// s.obstacles). Returns the smallest distance (inf without obstacles).
double arm_obstacle_proximity(const Scenario& s, const kinematics::Model& robot, const kinematics::JointVector& q,
                              double t, std::vector<ObstacleProximity>& per_obstacle);

// True when the obstacle never moves (no velocity, no waypoint that changes its position).
bool obstacle_is_static(const ScenarioObstacle& o) noexcept;

class RunMetrics {
 public:
  // `layers` is what the result reports it went through; the series is kept when `keep_series`.
  RunMetrics(const Scenario& s, Planner planner, Layers layers, bool keep_series);

  // One control cycle at scene time t: the arm at q moving at `vel` (the drives' velocities),
  // commanded `qdot`; `extra` carries the planner's own fields of the sample (tangential, ...).
  void add(double t, const kinematics::JointVector& q, const kinematics::JointVector& vel,
           const kinematics::JointVector& qdot, Sample extra);

  // A task (s.targets): the cycle took leg `leg` (0-based) at scene time t / it arrived at t. The
  // run's d0 is to the current leg's goal; the run arrived when the last leg did.
  void start_leg(int leg, double t);
  void arrive_leg(int leg, double t);

  [[nodiscard]] const kinematics::Model& robot() const { return robot_; }
  Metrics& metrics() { return result_.metrics; }
  RunResult take() { return std::move(result_); }

 private:
  void add_self_contacts(double t, const kinematics::JointVector& vel);

  const Scenario& s_;
  kinematics::Model robot_;
  kinematics::Data kin_;
  kinematics::Jacobian jac_ = kinematics::Jacobian::Zero();
  RunResult result_;
  std::vector<bool> static_;
  std::vector<bool> in_contact_;
  std::vector<bool> self_in_contact_;  // per self pair, then per cell element and body
  std::vector<ObstacleProximity> per_obstacle_;
  Vec3 prev_ee_ = Vec3::Zero();
  kinematics::JointVector vel1_ = kinematics::JointVector::Zero();
  kinematics::JointVector vel2_ = kinematics::JointVector::Zero();
  double dt_ = 0.004;
  int ia_ = -1;
  int ib_ = -1;
  int leg_ = -1;           // the task's current leg (-1: none started)
  int leg_contacts_ = 0;   // the run's contacts when it started
  int nvel_ = 0;
  bool keep_series_ = true;
  bool have_prev_ = false;
};

}  // namespace sim::report
