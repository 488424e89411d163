// The plant and the metrics every simulated run shares (see run_recorder.hpp).
#include "run_recorder.hpp"

#include <cmath>

namespace sim::sitl {

using kinematics::JointVector;

RunRecorder::RunRecorder(const Scenario& s, const RunOptions& opt, Planner planner)
    : s_(s), metrics_(s, planner, planner == Planner::kRrt ? Layers::kField : opt.layers, opt.record), opt_(opt) {
  const auto limits = j2n6s200_plant_limits(s.max_accel);
  for (int i = 0; i < kinematics::kDof; ++i) {
    plant_[static_cast<std::size_t>(i)] = JointPlant(limits[static_cast<std::size_t>(i)], s.start_q[i]);
  }
  dt_ = 1.0 / s.control_rate;
  substeps_ = static_cast<int>(std::lround(s.plant_rate / s.control_rate));
}

int RunRecorder::cycles() const { return static_cast<int>(std::floor(s_.duration * s_.control_rate)); }

JointVector RunRecorder::q() const {
  JointVector q;
  for (int i = 0; i < kinematics::kDof; ++i) q[i] = plant_[static_cast<std::size_t>(i)].position();
  return q;
}

JointVector RunRecorder::v() const {
  JointVector v;
  for (int i = 0; i < kinematics::kDof; ++i) v[i] = plant_[static_cast<std::size_t>(i)].velocity();
  return v;
}

bool RunRecorder::record(double t, const JointVector& qdot, const Sample& extra) {
  metrics_.add(t, q(), v(), qdot, extra);
  const Metrics& m = metrics_.metrics();
  return !(opt_.stop_on_arrival && m.arrived && t >= m.time_s + s_.settle_time);
}

void RunRecorder::apply(const JointVector& qdot) {
  const double h = dt_ / substeps_;
  for (int k = 0; k < substeps_; ++k) {
    for (int i = 0; i < kinematics::kDof; ++i) plant_[static_cast<std::size_t>(i)].step(qdot[i], h);
  }
}

}  // namespace sim::sitl
