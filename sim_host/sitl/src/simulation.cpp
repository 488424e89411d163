// The in-process simulator: plant, obstacles, planners, metrics.
#include "sim/sitl/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "ivpf/cell_obstacles.hpp"
#include "run_recorder.hpp"
#include "sim/baselines/rrt_planner.hpp"
#include "sim/report/run_metrics.hpp"

namespace sim::sitl {

using kinematics::JointVector;

double arm_obstacle_distance(const Scenario& s, const kinematics::Model& robot, const JointVector& q,
                             double t, std::vector<double>* per_obstacle) {
  std::vector<report::ObstacleProximity> per;
  const double best = report::arm_obstacle_proximity(s, robot, q, t, per);
  if (per_obstacle != nullptr) {
    per_obstacle->clear();
    for (const report::ObstacleProximity& p : per) per_obstacle->push_back(p.distance);
  }
  return best;
}

RunResult run_field(const Scenario& s, Planner planner, const RunOptions& opt) {
  RunOptions field = opt;
  field.layers = Layers::kField;
  RunRecorder runner(s, field, planner);
  ivpf::Model model;
  const ivpf::Parameters& params = planner == Planner::kVpf ? s.vpf_params : s.params;
  if (const hal::Result<> made = ivpf::make_model(runner.robot(), params, model); !made) {
    RunResult r = runner.take();
    r.metrics.note = "invalid parameters: " + made.message();
    return r;
  }
  model.cell = s.cell;
  ivpf::Data data;
  ivpf::StepInput in;
  ivpf::StepOutput out;
  in.target = s.target;
  in.num_obstacles = static_cast<int>(s.obstacles.size());
  const int n = runner.cycles();
  for (int k = 0; k <= n; ++k) {
    const double t = k * runner.dt();
    in.q = runner.q();
    for (std::size_t j = 0; j < s.obstacles.size(); ++j) {
      ivpf::Obstacle& o = in.obstacles[j];
      o.id = s.obstacles[j].id;
      o.shape = obstacle_shape_at(s.obstacles[j], t);
      o.velocity = obstacle_velocity_at(s.obstacles[j], t);
    }
    in.num_obstacles = static_cast<int>(s.obstacles.size());
    ivpf::append_cell_shapes(model.cell, in);  // as the firmware's cycle: the cell's shapes after the obstacles
    ivpf::step(model, data, in, out);
    Sample extra;
    extra.tangential = out.tangential_active;
    extra.lambda = out.lambda_att;
    extra.v_att = out.v_att.norm();
    for (int j = 0; j < out.num_obstacles; ++j) {
      extra.repulsive_pairs += out.obstacles[static_cast<std::size_t>(j)].pairs_in_range;
    }
    if (!runner.record(t, out.qdot, extra)) {
      break;
    }
    runner.apply(out.qdot);
  }
  return runner.take();
}

RunResult run_controller(const Scenario& s, Planner planner, const RunOptions& opt) {
  return opt.layers == Layers::kField ? run_field(s, planner, opt) : run_firmware(s, planner, opt);
}

namespace {
// A task (targets:) is the cycle's goal queue: the field alone and RRT* follow one target.
RunResult task_not_supported(const Scenario& s, Planner planner, const RunOptions& opt, const char* what) {
  RunRecorder runner(s, opt, planner);
  RunResult r = runner.take();
  r.metrics.note = std::string("a task (targets:) runs through the firmware's layers only; ") + what;
  return r;
}
}  // namespace

RunResult execute_path(const Scenario& s, const JointPath& path, const RunOptions& opt) {
  RunRecorder runner(s, opt, Planner::kRrt);
  if (path.waypoints.empty()) {
    RunResult r = runner.take();
    r.metrics.note = "empty path";
    return r;
  }
  // Time-parameterise the path so the drives can follow it exactly: consecutive waypoints whose
  // direction changes by less than 2 degrees are merged into one straight segment, and each
  // segment is a rest-to-rest cubic q0 + (3u^2 - 2u^3) dq, as long as the slowest joint needs
  // for both its speed limit (peak speed 1.5 |dq| / T) and the drives' acceleration limit (peak
  // 6 |dq| / T^2). Speed limits are the controller's (speed_scale, max_joint_speed).
  const kinematics::Model& robot = runner.robot();
  std::vector<JointVector> corners;
  corners.push_back(path.waypoints.front());
  for (std::size_t i = 1; i + 1 < path.waypoints.size(); ++i) {
    const JointVector a = path.waypoints[i] - corners.back();
    const JointVector b = path.waypoints[i + 1] - path.waypoints[i];
    if (a.norm() < 1e-12) {
      continue;
    }
    const double c = b.norm() < 1e-12 ? 1.0 : a.normalized().dot(b.normalized());
    if (c < std::cos(2.0 * std::numbers::pi / 180.0)) {
      corners.push_back(path.waypoints[i]);
    }
  }
  if (path.waypoints.size() > 1) {
    corners.push_back(path.waypoints.back());
  }
  std::vector<double> t_at(corners.size(), 0.0);
  for (std::size_t i = 1; i < corners.size(); ++i) {
    const JointVector dq = corners[i] - corners[i - 1];
    double seg = 0.0;
    for (int j = 0; j < kinematics::kDof; ++j) {
      double vmax = s.params.speed_scale * robot.limits[static_cast<std::size_t>(j)].max_speed;
      if (s.params.max_joint_speed > 0.0) vmax = std::min(vmax, s.params.max_joint_speed);
      const double d = std::abs(dq[j]);
      seg = std::max({seg, 1.5 * d / vmax, std::sqrt(6.0 * d / s.max_accel)});
    }
    t_at[i] = t_at[i - 1] + seg;
  }
  auto reference = [&](double t, JointVector& q_ref, JointVector& v_ref) {
    if (corners.size() < 2 || t >= t_at.back()) {
      q_ref = corners.back();
      v_ref.setZero();
      return;
    }
    std::size_t i = 1;
    while (i + 1 < t_at.size() && t > t_at[i]) ++i;
    const double span = t_at[i] - t_at[i - 1];
    const JointVector dq = corners[i] - corners[i - 1];
    if (!(span > 0.0)) {
      q_ref = corners[i];
      v_ref.setZero();
      return;
    }
    const double u = std::clamp((t - t_at[i - 1]) / span, 0.0, 1.0);
    q_ref = corners[i - 1] + (3.0 * u * u - 2.0 * u * u * u) * dq;
    v_ref = ((6.0 * u - 6.0 * u * u) / span) * dq;
  };
  const int n = runner.cycles();
  constexpr double kTrack = 10.0;  // 1/s, feedback on the reference
  for (int k = 0; k <= n; ++k) {
    const double t = k * runner.dt();
    JointVector q_ref;
    JointVector v_ref;
    reference(t, q_ref, v_ref);
    JointVector qdot = v_ref + kTrack * (q_ref - runner.q());
    if (!runner.record(t, qdot, Sample{})) {
      break;
    }
    runner.apply(qdot);
  }
  return runner.take();
}

RunResult run(const Scenario& s, Planner planner, const RunOptions& opt) {
  if (!s.targets.empty() && planner == Planner::kRrt) return task_not_supported(s, planner, opt, "RRT* plans one goal");
  if (!s.targets.empty() && opt.layers == Layers::kField) {
    return task_not_supported(s, planner, opt, "not --layers field");
  }
  if (planner != Planner::kRrt) {
    return run_controller(s, planner, opt);
  }
  JointPath path;
  double planning = 0.0;
  if (const hal::Result<> planned = baselines::plan_rrt(s, path, planning); !planned) {
    RunResult r;
    r.scenario = s.name;
    r.planner = planner;
    r.metrics.planning_failed = true;
    r.metrics.planning_time_s = planning;
    r.metrics.note = planned.message();
    r.metrics.final_d0_m = std::numeric_limits<double>::quiet_NaN();
    r.metrics.min_d1_m = r.metrics.min_d2_m = r.metrics.min_distance_m =
        std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  RunResult r = execute_path(s, path, opt);
  r.metrics.planning_time_s = planning;
  return r;
}

}  // namespace sim::sitl
