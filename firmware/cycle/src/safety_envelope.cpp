#include "firmware/cycle/safety_envelope.hpp"

#include <cmath>
#include <limits>

namespace firmware::cycle {

double protective_distance(const EnvelopeConfig& e, double v_r, double v_h) noexcept {
  const double vr = v_r > 0.0 ? v_r : 0.0;
  const double vh = v_h > e.v_h_min ? v_h : e.v_h_min;
  const double t_s = vr / e.stop_decel;
  const double s_h = vh * (e.reaction_time_s + t_s);
  const double s_r = vr * e.reaction_time_s;
  const double s_s = vr * vr / (2.0 * e.stop_decel);
  return s_h + s_r + s_s + e.intrusion + e.z_d + e.z_r;
}

double allowed_approach_speed(const EnvelopeConfig& e, double d, double v_h) noexcept {
  // S_p(v) = v^2/(2 a) + v (T_r + v_h/a) + v_h T_r + C + Z_d + Z_r <= d: the positive root.
  const double vh = v_h > e.v_h_min ? v_h : e.v_h_min;
  const double qa = 1.0 / (2.0 * e.stop_decel);
  const double qb = e.reaction_time_s + vh / e.stop_decel;
  const double qc = d - (vh * e.reaction_time_s + e.intrusion + e.z_d + e.z_r);
  if (!(qc > 0.0)) return 0.0;
  return (-qb + std::sqrt(qb * qb + 4.0 * qa * qc)) / (2.0 * qa);
}

EnvelopeResult SeparationMonitor::evaluate(const EnvelopeConfig& e, const ivpf::Data& data,
                                           const ivpf::StepInput& in, const ivpf::StepOutput& out,
                                           const kinematics::JointVector& qdot) noexcept {
  EnvelopeResult r;
  r.min_margin_m = std::numeric_limits<double>::infinity();
  if (!e.enabled) return r;
  for (int i = 0; i < out.num_obstacles && i < in.num_obstacles; ++i) {
    const ivpf::ObstacleDiagnostics& dg = out.obstacles[static_cast<std::size_t>(i)];
    if (dg.link < 1 || dg.link > kinematics::kDof || !std::isfinite(dg.rho_b)) continue;
    ivpf::Vec3 n = dg.p_j - dg.o_j;  // arm -> obstacle
    if (!(n.norm() > 1e-9)) continue;
    n.normalize();
    if (dg.rho_b < 0.0) n = -n;  // overlapping: the witness points swap sides
    // The point's velocity J_v(o_j) qdot, column by column (z_c x (o_j - o_c)) qdot_c, over the
    // joints before the link: no 6 x 6 Jacobian is formed.
    // Scalars throughout (Eigen's cross products here went through memory and back).
    double vx = 0.0;
    double vy = 0.0;
    double vz = 0.0;
    for (int c = 0; c < dg.link; ++c) {
      const auto cc = static_cast<std::size_t>(c);
      const ivpf::Vec3& z = data.kin.axis_world[cc];
      const double r0 = dg.o_j.x() - data.kin.axis_origin[cc].x();
      const double r1 = dg.o_j.y() - data.kin.axis_origin[cc].y();
      const double r2 = dg.o_j.z() - data.kin.axis_origin[cc].z();
      const double w = qdot[c];
      vx += (z.y() * r2 - z.z() * r1) * w;
      vy += (z.z() * r0 - z.x() * r2) * w;
      vz += (z.x() * r1 - z.y() * r0) * w;
    }
    const double v_r = n.x() * vx + n.y() * vy + n.z() * vz;
    // The obstacle this diagnostic belongs to: same index in the step's input.
    const ivpf::Vec3& v_obs = in.obstacles[static_cast<std::size_t>(i)].velocity;
    const double v_h = -n.dot(v_obs) > 0.0 ? -n.dot(v_obs) : 0.0;
    const double margin = dg.rho_b - protective_distance(e, v_r, v_h);
    if (margin < r.min_margin_m) r.min_margin_m = margin;
    if (v_r <= 0.0) continue;
    const double v_allow = allowed_approach_speed(e, dg.rho_b, v_h);
    if (v_r > v_allow) {
      const double s = v_allow / v_r;
      if (s < r.scale) {
        r.scale = s;
        r.limiting_obstacle = i;
        r.v_r = v_r;
      }
    }
  }
  return r;
}

}  // namespace firmware::cycle
