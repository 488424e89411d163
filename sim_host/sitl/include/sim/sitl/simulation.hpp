#pragma once
// The in-process simulator: the scenario's obstacles moving, the arm's drives (sim::JointPlant)
// integrating the commanded joint velocities at the plant rate, a planner commanding them at the
// control rate, and the metrics of the paper (d0, d1, d2, arrival, collision, time). A run
// allocates (its series, the firmware's start-up) and reports failures in its result, not by
// throwing; time is the scene's, simulated.
#include <string>
#include <vector>

#include "kinematics/model.hpp"
#include "sim/run_result.hpp"
#include "sim/scenario.hpp"

namespace sim::sitl {

struct RunOptions {
  bool record = true;            // keep the time series
  bool stop_on_arrival = true;   // end the run settle_time after arrival
  Layers layers = Layers::kFull; // IVPF/VPF runs: which firmware layers (RRT* runs open loop)
};

// Runs the scenario closed-loop with the IVPF or VPF controller, through opt.layers: run_field
// (ivpf::step alone) or run_firmware (firmware::executive::Executive over the cycle in process, software in the loop).
RunResult run_controller(const Scenario& s, Planner planner, const RunOptions& opt);
RunResult run_field(const Scenario& s, Planner planner, const RunOptions& opt);
RunResult run_firmware(const Scenario& s, Planner planner, const RunOptions& opt);

// Executes a joint path open loop: each segment at the largest speed the joint speed limits
// allow (the slowest joint sets the pace), obstacles moving as in the scenario.
RunResult execute_path(const Scenario& s, const JointPath& path, const RunOptions& opt);

// Any planner: IVPF/VPF via run_controller, RRT* via baselines::plan_rrt + execute_path.
RunResult run(const Scenario& s, Planner planner, const RunOptions& opt);

// Minimum distance between the arm's bodies at q and every obstacle at time t; per obstacle in
// `per_obstacle` (same order as s.obstacles) when given.
double arm_obstacle_distance(const Scenario& s, const kinematics::Model& robot,
                             const kinematics::JointVector& q, double t,
                             std::vector<double>* per_obstacle);

}  // namespace sim::sitl
