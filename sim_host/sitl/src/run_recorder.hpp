#pragma once
// sim::sitl::RunRecorder: what every simulated run shares, whatever commands the arm: the six drives'
// plant integrating the commands, and the run's metrics (sim::report::RunMetrics, over the plant's
// positions and velocities). The field-only run, the software-in-the-loop run of the firmware's
// cycle and the RRT* path execution all drive the arm through one of these.
#include <array>

#include "sim/joint_plant.hpp"
#include "sim/report/run_metrics.hpp"
#include "sim/sitl/simulation.hpp"

namespace sim::sitl {

class RunRecorder {
 public:
  RunRecorder(const Scenario& s, const RunOptions& opt, Planner planner);

  [[nodiscard]] double dt() const { return dt_; }
  [[nodiscard]] int substeps() const { return substeps_; }
  [[nodiscard]] const kinematics::Model& robot() const { return metrics_.robot(); }
  [[nodiscard]] int cycles() const;

  [[nodiscard]] kinematics::JointVector q() const;
  [[nodiscard]] kinematics::JointVector v() const;

  // Records the sample at scene time t with the command about to be applied (contacts, metrics,
  // series); returns false when the run should end (arrived and settled).
  bool record(double t, const kinematics::JointVector& qdot, const Sample& extra);
  // Advances the plant by one control period towards the commanded velocities.
  void apply(const kinematics::JointVector& qdot);

  // A task's legs (RunMetrics::start_leg, arrive_leg).
  void start_leg(int leg, double t) { metrics_.start_leg(leg, t); }
  void arrive_leg(int leg, double t) { metrics_.arrive_leg(leg, t); }

  RunResult take() { return metrics_.take(); }
  Metrics& metrics() { return metrics_.metrics(); }

 private:
  const Scenario& s_;
  report::RunMetrics metrics_;
  std::array<JointPlant, kinematics::kDof> plant_{};
  RunOptions opt_;
  double dt_ = 0.004;
  int substeps_ = 1;
};

}  // namespace sim::sitl
