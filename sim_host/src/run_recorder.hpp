#pragma once
// sim::RunRecorder: what every simulated run shares, whatever commands the arm: the six drives'
// plant, the metrics of the paper (d0, d1, d2, arrival, time, path), the contact accounting of
// docs/safety.md and the recorded series. The field-only run, the software-in-the-loop run of the
// firmware's cycle and the RRT* path execution all drive the arm through one of these.
#include <array>
#include <vector>

#include "kinematics/forward_kinematics.hpp"
#include "sim/joint_plant.hpp"
#include "sim/simulation.hpp"

namespace sim {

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

class RunRecorder {
 public:
  RunRecorder(const Scenario& s, const RunOptions& opt, Planner planner);

  [[nodiscard]] double dt() const { return dt_; }
  [[nodiscard]] int substeps() const { return substeps_; }
  [[nodiscard]] const kinematics::Model& robot() const { return robot_; }
  [[nodiscard]] int cycles() const;

  [[nodiscard]] kinematics::JointVector q() const;
  [[nodiscard]] kinematics::JointVector v() const;

  // Records the sample at scene time t with the command about to be applied (contacts, metrics,
  // series); returns false when the run should end (arrived and settled).
  bool record(double t, const kinematics::JointVector& qdot, Sample extra);
  // Advances the plant by one control period towards the commanded velocities.
  void apply(const kinematics::JointVector& qdot);

  RunResult take() { return std::move(result_); }
  Metrics& metrics() { return result_.metrics; }

 private:
  const Scenario& s_;
  RunOptions opt_;
  kinematics::Model robot_;
  kinematics::Data kin_;
  kinematics::Jacobian jac_ = kinematics::Jacobian::Zero();
  std::array<JointPlant, kinematics::kDof> plant_{};
  std::vector<bool> static_;
  std::vector<bool> in_contact_;
  int ia_ = -1;
  int ib_ = -1;
  double dt_ = 0.004;
  int substeps_ = 1;
  RunResult result_;
  std::vector<ObstacleProximity> per_obstacle_;
  Vec3 prev_ee_ = Vec3::Zero();
  bool have_prev_ = false;
  kinematics::JointVector vel1_ = kinematics::JointVector::Zero();
  kinematics::JointVector vel2_ = kinematics::JointVector::Zero();
  int nvel_ = 0;
};

}  // namespace sim
