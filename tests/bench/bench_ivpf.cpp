// The controller step: 9 link bodies (fine hand) x 16 obstacles (2 boxes), the median time of one
// full IVPF step, its breakdown (kinematics, distances, fields, DLS), and the plain VPF step run
// side by side as the anchor. Prints the share of a 1 kHz cycle the IVPF step costs.
#include <benchmark/benchmark.h>

#include "bench_args.hpp"
#include "bench_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "ivpf/controller.hpp"

namespace {

using ivpf::Vec3;
namespace geo = ivpf::geometry;
constexpr double kDeg = std::numbers::pi / 180.0;

ivpf::Model model(bool vpf) {
  ivpf::Model m;
  if (!ivpf::make_model(kinematics::j2n6s200(), vpf ? ivpf::vpf_baseline() : ivpf::tuned(), m)) std::abort();
  return m;
}

// The scenes of bench_scenes.hpp (crowded: every obstacle within 20 cm of the arm, none closer
// than 1 cm; about 44 link-obstacle pairs in range).
ivpf::StepInput scene(bool crowded = true) {
  static const ivpf::Model m = model(false);
  return bench::scene(m, crowded ? bench::Scene::kCrowded : bench::Scene::kTypical);
}

void BM_IvpfStep(benchmark::State& st) {
  const ivpf::Model m = model(false);
  ivpf::Data d;
  ivpf::StepOutput out;
  const ivpf::StepInput in = scene(st.range(0) != 0);
  int pairs = 0;
  for (auto _ : st) {
    ivpf::step(m, d, in, out);
    benchmark::DoNotOptimize(out.qdot);
  }
  for (int j = 0; j < out.num_obstacles; ++j) pairs += out.obstacles[static_cast<std::size_t>(j)].pairs_in_range;
  st.counters["pairs_in_range"] = pairs;
}
BENCHMARK(BM_IvpfStep)->Arg(0)->Arg(1)->ReportAggregatesOnly(true);

// Scaling (docs/performance.md): the crowded scene's first n obstacles, n = 1..16.
void BM_StepScaling(benchmark::State& st) {
  const ivpf::Model m = model(false);
  ivpf::Data d;
  ivpf::StepOutput out;
  ivpf::StepInput in = scene(true);
  in.num_obstacles = static_cast<int>(st.range(0));
  int pairs = 0;
  for (auto _ : st) {
    ivpf::step(m, d, in, out);
    benchmark::DoNotOptimize(out.qdot);
  }
  for (int j = 0; j < out.num_obstacles; ++j) pairs += out.obstacles[static_cast<std::size_t>(j)].pairs_in_range;
  st.counters["pairs_in_range"] = pairs;
}
BENCHMARK(BM_StepScaling)->DenseRange(1, 16, 1)->ReportAggregatesOnly(true);

void BM_VpfStep(benchmark::State& st) {
  const ivpf::Model m = model(true);
  ivpf::Data d;
  ivpf::StepOutput out;
  const ivpf::StepInput in = scene(st.range(0) != 0);
  for (auto _ : st) {
    ivpf::step(m, d, in, out);
    benchmark::DoNotOptimize(out.qdot);
  }
}
BENCHMARK(BM_VpfStep)->Arg(0)->Arg(1)->ReportAggregatesOnly(true);

// Breakdown 1: forward kinematics, link bodies in world, tool Jacobian.
void BM_PartKinematics(benchmark::State& st) {
  const ivpf::Model m = model(false);
  ivpf::Data d;
  const ivpf::StepInput in = scene();
  for (auto _ : st) {
    kinematics::forward_kinematics(m.robot, in.q, d.kin);
    ivpf::update_link_bodies(m, d);
    kinematics::tool_jacobian(d.kin, d.jac_tool);
    benchmark::DoNotOptimize(d.jac_tool);
  }
}
BENCHMARK(BM_PartKinematics)->ReportAggregatesOnly(true);

// Breakdown 2: every body against every obstacle.
void BM_PartDistances(benchmark::State& st) {
  const ivpf::Model m = model(false);
  ivpf::Data d;
  const ivpf::StepInput in = scene();
  kinematics::forward_kinematics(m.robot, in.q, d.kin);
  ivpf::update_link_bodies(m, d);
  for (auto _ : st) {
    double s = 0.0;
    for (int j = 0; j < in.num_obstacles; ++j) {
      for (int b = 0; b < m.robot.num_bodies; ++b) {
        s += geo::distance(d.arm.shape[static_cast<std::size_t>(b)], in.obstacles[static_cast<std::size_t>(j)].shape).distance;
      }
    }
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_PartDistances)->ReportAggregatesOnly(true);

// Breakdown 3: the fields of one cycle (attraction, angular attraction, 16 repulsive pairs).
void BM_PartFields(benchmark::State& st) {
  const ivpf::Parameters p = ivpf::tuned();
  ivpf::RepulsiveGeometry g;
  g.o_j = Vec3(0.3, -0.1, 0.45);
  g.p_j = Vec3(0.33, -0.08, 0.44);
  g.n_hat = (g.o_j - g.p_j).normalized();
  g.rho_b = (g.o_j - g.p_j).norm();
  const geo::Shape sphere = geo::Sphere{Vec3(0.36, -0.06, 0.43), 0.04};
  for (auto _ : st) {
    Vec3 acc = ivpf::attractive_linear_velocity(p, Vec3(0.2, -0.25, 0.5), Vec3(0.45, 0, 0.4));
    acc += ivpf::attractive_angular_velocity(p, Eigen::Matrix3d::Identity(), Vec3(0.1, -0.2, 0.5),
                                             Vec3(0.45, 0, 0.4), {});
    for (int j = 0; j < 16; ++j) {
      g.dn_do = ivpf::obstacle_direction_jacobian(sphere, g.p_j, g.n_hat, g.rho_b);
      acc += ivpf::repulsive_field(p, g, Vec3(0.45, 0, 0.4), Vec3(0.01 * j, -0.1, 0.0)).velocity;
    }
    benchmark::DoNotOptimize(acc);
  }
}
BENCHMARK(BM_PartFields)->ReportAggregatesOnly(true);

// Breakdown 4: the tool solve and 16 link-point solves.
void BM_PartDls(benchmark::State& st) {
  const ivpf::Model m = model(false);
  ivpf::Data d;
  const ivpf::StepInput in = scene();
  kinematics::forward_kinematics(m.robot, in.q, d.kin);
  kinematics::tool_jacobian(d.kin, d.jac_tool);
  kinematics::Twist x;
  x << 0.1, 0.05, -0.02, 0.1, 0.0, 0.2;
  for (auto _ : st) {
    kinematics::JointVector acc = ivpf::dls_twist(m.params, d.jac_tool, x).qdot;
    for (int j = 0; j < 16; ++j) {
      const int link = 2 + j % 5;
      kinematics::point_jacobian(d.kin, link, d.kin.frames[static_cast<std::size_t>(link)].translation(), d.jac_point);
      acc += ivpf::dls_point(m.params, d.jac_point, link, Eigen::Vector3d(0.01, 0.02, 0.0)).qdot;
    }
    benchmark::DoNotOptimize(acc);
  }
}
BENCHMARK(BM_PartDls)->ReportAggregatesOnly(true);

// Collects the medians to print the summary after the run.
class Collect : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> median_ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") {
        std::string name = r.run_name.function_name;
        if (!r.run_name.args.empty()) {
          name += "/" + r.run_name.args;
        }
        median_ns[name] = r.GetAdjustedCPUTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, 7);
  if (!args.initialize()) {
    return 1;
  }
  Collect rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  const auto get = [&](const char* n) { return rep.median_ns.count(n) ? rep.median_ns[n] : 0.0; };
  const double typical = get("BM_IvpfStep/0");
  const double crowded = get("BM_IvpfStep/1");
  const int bodies = model(false).robot.num_bodies;
  std::printf("\nIVPF step, %d link bodies x 16 obstacles (2 boxes), median CPU time:\n", bodies);
  std::printf("  typical scene %.2f us (plain VPF %.2f us), crowded scene %.2f us (plain VPF %.2f us)\n",
              typical / 1e3, get("BM_VpfStep/0") / 1e3, crowded / 1e3, get("BM_VpfStep/1") / 1e3);
  std::printf("  breakdown of the crowded scene's parts: kinematics %.0f ns, all %d distances %.0f ns, "
              "16 repulsive fields %.0f ns, 17 DLS solves %.0f ns\n",
              get("BM_PartKinematics"), 16 * bodies, get("BM_PartDistances"), get("BM_PartFields"), get("BM_PartDls"));
  if (get("BM_VpfStep/0") > 0.0) {
    std::printf("ivpf/vpf ratio = %.2f (typical), %.2f (crowded)\n", typical / get("BM_VpfStep/0"),
                crowded / std::max(1.0, get("BM_VpfStep/1")));
  }
  std::printf("share of a 1 kHz cycle = %.2f %% (typical), %.2f %% (crowded) of a core (goal: < 1 %%, i.e. < 10 us)\n",
              typical / 1e4, crowded / 1e4);
  benchmark::Shutdown();
  return 0;
}
