// The attraction stage of the step: the end effector's twist towards the target and its joint
// velocities through the tool Jacobian (the fields themselves: attractive_field.cpp).
#include "ivpf/controller.hpp"
#include "stages.hpp"

namespace ivpf::stages {

void attraction(const Model& model, const Data& data, const StepInput& in, StepOutput& out) noexcept {
  const Parameters& p = model.params;
  const kinematics::Iso3& tool = kinematics::tool_pose(data.kin);
  const Vec3& ee = out.ee_position;
  const Vec3 actuator = ee - model.robot.hand_length * tool.linear().col(2);
  out.v_att = attractive_linear_velocity(p, ee, in.target.position);  // eqs. (9)-(10)
  Vec3 aim = in.target.position;
  if (out.tangential_active) {  // eq. (22), section 2.4: the tangential mode's share
    out.v_att = p.attraction_weight_tangential * out.v_att + out.v_tan;
    aim = out.p_tan;
  }
  out.w_att = attractive_angular_velocity(p, tool.linear(), actuator, aim, in.target);  // eq. (11)
  kinematics::Twist xdot;
  xdot << out.v_att, out.w_att;
  const DlsResult att = dls_twist(p, data.jac_tool, xdot);  // eqs. (24)-(26)
  out.qdot_att = att.qdot;
  out.lambda_att = att.lambda;
  out.c_att = att.c;
}

void attraction_vpf(const Model& model, const Data& data, const StepInput& in, StepOutput& out) noexcept {
  const Parameters& p = model.params;
  out.v_att = p.zeta * (in.target.position - out.ee_position);  // eq. (3)
  out.w_att.setZero();                                          // eq. (5): no angular attraction
  kinematics::Twist xdot;
  xdot << out.v_att, out.w_att;
  const DlsResult att = dls_twist_fixed(data.jac_tool, xdot, p.vpf_damping);  // eqs. (7)-(8)
  out.qdot_att = att.qdot;
  out.lambda_att = att.lambda;
  out.c_att = att.c;
}

}  // namespace ivpf::stages
