// The controller step, as two short sequences of the stages in stages.hpp: ivpf::step (the IVPF,
// section 2 of the paper in order) and ivpf::step_vpf (the plain VPF baseline, section 2.1).
#include "ivpf/controller.hpp"

#include <algorithm>
#include <limits>

#include "hal/base/enum_names.hpp"
#include "stages.hpp"

namespace ivpf {

const char* to_string(StepStatus s) noexcept {
  static constexpr hal::EnumNames<StepStatus::kDistanceFailure> kNames{"ok", "invalid input", "invalid parameters",
                                                                       "distance failure"};
  return kNames.name(s, "unknown");
}

hal::Result<> make_model(const kinematics::Model& robot, const Parameters& params, Model& out) {
  if (const char* msg = validate(params); msg != nullptr) {
    return hal::Error{"", "", msg};
  }
  out.robot = robot;
  out.params = params;
  return {};
}

namespace {

bool finite(const Vec3& v) { return v.allFinite(); }

bool valid_input(const StepInput& in) noexcept {
  if (!in.q.allFinite() || !finite(in.target.position) ||
      !in.target.orientation.coeffs().allFinite()) {
    return false;
  }
  if (in.num_obstacles < 0 || in.num_obstacles > kMaxObstacles) {
    return false;
  }
  for (int j = 0; j < in.num_obstacles; ++j) {
    if (!in.obstacles[static_cast<std::size_t>(j)].velocity.allFinite()) {
      return false;
    }
  }
  return true;
}

// The stage both sequences start with: the input checked, every frame, the link bodies in world
// and the tool Jacobian. False (status kInvalidInput, zero command) when the input is unusable.
bool begin_step(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept {
  out = StepOutput{};
  out.num_obstacles = std::clamp(in.num_obstacles, 0, kMaxObstacles);
  out.min_distance = std::numeric_limits<double>::infinity();
  data.pairs.clear();
  if (!valid_input(in)) {
    out.status = StepStatus::kInvalidInput;
    data.reset();
    return false;
  }
  kinematics::forward_kinematics(model.robot, in.q, data.kin);
  update_link_bodies(model, data);
  kinematics::tool_jacobian(data.kin, data.jac_tool);
  out.ee_position = kinematics::tool_pose(data.kin).translation();
  out.d0 = (in.target.position - out.ee_position).norm();
  return true;
}

}  // namespace

// As update_link_bodies(): only fixed-size Eigen and std::array/variant copies, none of which
// can throw.
// NOLINTNEXTLINE(bugprone-exception-escape)
void step(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept {
  if (model.params.vpf) {
    step_vpf(model, data, in, out);
    return;
  }
  if (!begin_step(model, data, in, out)) {  // kinematics: frames, link bodies, J
    return;
  }
  stages::tangential_mode(model, data, in, out);  // section 2.4's rules: P_tan, v_tan (22)
  stages::attraction(model, data, in, out);       // v_att (9)-(10), w_att (11); DLS (24)-(26)
  stages::repulsion(model, data, in, out);        // (12)-(21) per (link, obstacle), 2.5's point DLS
  stages::limit_command(model, data, in, out);    // the sum, held to the joint limits
}

// NOLINTNEXTLINE(bugprone-exception-escape): see step().
void step_vpf(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept {
  if (!begin_step(model, data, in, out)) {
    return;
  }
  stages::attraction_vpf(model, data, in, out);  // (3), (5); DLS (7)-(8)
  stages::repulsion_vpf(model, data, in, out);   // (2), (4); rho_0 = rho_01
  stages::limit_command(model, data, in, out);
}

}  // namespace ivpf
