// ivpf-sim fk: forward kinematics of the J2N6S200 for a joint configuration.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/orientation.hpp"

namespace sim::cli {
namespace {

struct FkOptions {
  std::vector<double> deg;
  std::vector<double> rad;
  bool json = false;
};

int run_fk(const FkOptions& o) {
  const std::vector<double>& in = o.deg.empty() ? o.rad : o.deg;
  const double scale = o.deg.empty() ? 1.0 : std::numbers::pi / 180.0;
  kinematics::JointVector q;
  for (int i = 0; i < kinematics::kDof; ++i) {
    const double v = in[static_cast<std::size_t>(i)];
    if (!std::isfinite(v)) {
      std::fprintf(stderr, "ivpf-sim fk: joint %d is not a finite number\n", i + 1);
      return kExitUsage;
    }
    q[i] = v * scale;
  }
  const kinematics::Model model = kinematics::j2n6s200();
  if (!kinematics::within_limits(model, q)) {
    std::fprintf(stderr,
                 "ivpf-sim fk: warning: configuration outside the joint limits "
                 "(joint 2: 47..313 deg, joint 3: 19..341 deg)\n");
  }
  kinematics::Data data;
  kinematics::forward_kinematics(model, q, data);
  const kinematics::Iso3& tool = kinematics::tool_pose(data);
  const kinematics::Vec3 euler = kinematics::euler_xyz_from_matrix(tool.linear());
  if (o.json) {
    // Keys in the documented order (position, euler_xyz, frames).
    auto vec = [](const kinematics::Vec3& v) { return nlohmann::ordered_json::array({v.x(), v.y(), v.z()}); };
    nlohmann::ordered_json frames = nlohmann::ordered_json::array();
    for (int f = 0; f <= kinematics::kDof; ++f) {
      frames.push_back(vec(data.frames[static_cast<std::size_t>(f)].translation()));
    }
    const nlohmann::ordered_json j = {
        {"position", vec(tool.translation())}, {"euler_xyz", vec(euler)}, {"frames", frames}};
    std::printf("%s\n", j.dump().c_str());
    return kExitOk;
  }
  std::printf("position  [m]   x %+.6f  y %+.6f  z %+.6f\n", tool.translation().x(),
              tool.translation().y(), tool.translation().z());
  std::printf("euler_xyz [rad] a %+.6f  b %+.6f  c %+.6f   (R = Rx(a) Ry(b) Rz(c))\n", euler.x(),
              euler.y(), euler.z());
  std::printf("DH frame origins [m]:\n");
  for (int f = 0; f <= kinematics::kDof; ++f) {
    const auto& p = data.frames[static_cast<std::size_t>(f)].translation();
    std::printf("  frame %d  %+.6f %+.6f %+.6f\n", f, p.x(), p.y(), p.z());
  }
  return kExitOk;
}

}  // namespace

void add_fk_command(CLI::App& app, int& exit_code) {
  const auto run = [](const FkOptions& o) {
    if (o.deg.empty() && o.rad.empty()) {
      throw CLI::RequiredError("--deg or --rad (six joint angles)");
    }
    return run_fk(o);
  };
  const auto [fk, opts] = add_command<FkOptions>(
      app, exit_code, "fk", run,
      "Forward kinematics: print the end-effector pose (position in m, Euler XYZ in rad,\n"
      "Kinova's convention R = Rx(a) Ry(b) Rz(c)) for six joint angles (Kinova API angles).");
  auto* deg = fk->add_option("--deg", opts->deg, "Six joint angles in degrees")->expected(6);
  auto* rad = fk->add_option("--rad", opts->rad, "Six joint angles in radians")->expected(6);
  deg->excludes(rad);
  fk->add_flag("--json", opts->json,
               "Print {\"position\":[x,y,z],\"euler_xyz\":[a,b,c],\"frames\":[...]} where frames "
               "are the origins of DH frames 0..6");
}

}  // namespace sim::cli
