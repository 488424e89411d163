// The paper's experiment A geometry (two spheres, the target between them) in a minimal
// integration loop: the plain VPF stalls in the local minimum in front of the spheres, the IVPF
// reaches the target without touching them (section 3.1, table 2). The paper's gap (4 cm, the
// target 2 cm from each surface) is narrower than the real hand even with its fingers closed
// (docs/results.md, "The whole arm"): the spheres stand 3 cm further out each, a 10 cm gap.
#include <cmath>
#include <limits>
#include <numbers>

#include "ivpf/controller.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using ivpf::Vec3;
namespace geo = ivpf::geometry;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Outcome {
  double final_d0 = 0.0;
  double min_distance = std::numeric_limits<double>::infinity();
  double arrival_time = -1.0;
};

// Explicit Euler at 250 Hz: q += qdot dt, the command already inside the speed limits.
Outcome integrate(const ivpf::Parameters& params, double duration) {
  ivpf::Model model;
  const hal::Result<> made =
      ivpf::make_model(kinematics::j2n6s200(kinematics::HandModel::kFine, kinematics::Fingers::kClosed), params, model);
  CHECK_TEXT(made.ok(), made.message().c_str());
  ivpf::Data data;
  ivpf::StepInput in;
  ivpf::StepOutput out;
  in.q << 275 * kDeg, 167.5 * kDeg, 57 * kDeg, 240 * kDeg, 82.5 * kDeg, 75 * kDeg;  // home
  in.target.position = Vec3(0.45, 0.0, 0.4);
  in.target.orientation = ivpf::Quat(Eigen::AngleAxisd(std::numbers::pi / 2.0, Vec3::UnitY()));
  in.target.has_orientation = true;
  in.num_obstacles = 2;
  in.obstacles[0] = {geo::Sphere{Vec3(0.45, 0.13, 0.4), 0.08}, Vec3::Zero(), 1};
  in.obstacles[1] = {geo::Sphere{Vec3(0.45, -0.13, 0.4), 0.08}, Vec3::Zero(), 2};
  const double dt = 1.0 / 250.0;
  Outcome o;
  for (double t = 0.0; t < duration; t += dt) {
    ivpf::step(model, data, in, out);
    CHECK(out.status == ivpf::StepStatus::kOk);
    o.min_distance = std::min(o.min_distance, out.min_distance);
    if (o.arrival_time < 0.0 && out.d0 < 0.01) {
      o.arrival_time = t;
    }
    in.q += dt * out.qdot;
  }
  o.final_d0 = out.d0;
  return o;
}

}  // namespace

TEST_GROUP(LocalMinimum){};

TEST(LocalMinimum, PlainVpfStallsInFrontOfTheSpheres) {
  const Outcome vpf = integrate(ivpf::vpf_baseline(), 15.0);
  // The paper: VPF stops 7.4 cm from the target.
  CHECK_TEXT(vpf.final_d0 > 0.03, ("VPF final d0 " + std::to_string(vpf.final_d0)).c_str());
  CHECK(vpf.arrival_time < 0.0);
}

TEST(LocalMinimum, IvpfReachesTheTargetBetweenTheSpheres) {
  ivpf::Parameters p = ivpf::tuned();
  p.orientation = ivpf::OrientationMode::kFullOrientation;
  const Outcome ivpf_run = integrate(p, 15.0);
  CHECK_TEXT(ivpf_run.arrival_time > 0.0, ("IVPF final d0 " + std::to_string(ivpf_run.final_d0)).c_str());
  CHECK(ivpf_run.arrival_time < 10.0);
  CHECK_TEXT(ivpf_run.min_distance > 0.0, "IVPF touched a sphere");
}
