// The per-cycle kinematics work of the controller: FK of every frame plus the 7 Jacobians (a point
// on each link 1..6 and the tool), ours against the same work with orocos-KDL on the same
// configurations. Prints the KDL/ours time ratio at the end.
//
//   BM_Ours            forward_kinematics + 6 point_jacobian + tool_jacobian
//   BM_Kdl             per frame: ChainFkSolverPos_recursive::JntToCart (7 calls: links 1..6 and
//                      the end effector); per point: ChainJntToJacSolver::JntToJac up to that link
//                      + changeRefPoint to the point (6 calls) and the whole chain (tool)
//   BM_KdlOnePassFk    as BM_Kdl but all frames from one JntToCart(q, std::vector<Frame>&) pass,
//                      KDL's fastest way to get every frame
#include <array>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench_args.hpp"
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>

#include "kinematics/forward_kinematics.hpp"
#include "random_config.hpp"
#include "urdf_chain.hpp"

using namespace kinematics;

namespace {

constexpr std::size_t kConfigs = 1024;  // cycled through, so no single configuration is cached

struct Workload {
  Model model = j2n6s200();
  std::vector<JointVector> q;
  std::vector<KDL::JntArray> kq;
  std::array<Vec3, kDof> local_point{};  // per link: the far end of its first collision body

  Workload() {
    test::RandomConfigs gen(model, 2024);
    for (std::size_t i = 0; i < kConfigs; ++i) {
      q.push_back(gen.next());
      kq.push_back(test::to_kdl(q.back()));
    }
    for (int link = 1; link <= kDof; ++link) {
      for (int b = model.num_bodies - 1; b >= 0; --b) {
        if (model.bodies[static_cast<std::size_t>(b)].link == link) {
          local_point[static_cast<std::size_t>(link - 1)] = model.bodies[static_cast<std::size_t>(b)].b;
        }
      }
    }
  }
};

const Workload& workload() {
  static const Workload w;
  return w;
}

void BM_Ours(benchmark::State& state) {
  const Workload& w = workload();
  Data data;
  std::array<Jacobian, kDof + 1> jac;
  std::size_t i = 0;
  for (auto _ : state) {
    forward_kinematics(w.model, w.q[i], data);
    for (int link = 1; link <= kDof; ++link) {
      const auto l = static_cast<std::size_t>(link);
      point_jacobian(data, link, data.frames[l] * w.local_point[l - 1], jac[l - 1]);
    }
    tool_jacobian(data, jac[kDof]);
    benchmark::DoNotOptimize(jac);
    benchmark::ClobberMemory();
    i = (i + 1) % kConfigs;
  }
}

template <bool kOnePassFk>
void kdl_work(benchmark::State& state) {
  const Workload& w = workload();
  const KDL::Chain chain = test::make_urdf_chain();
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac_solver(chain);
  std::vector<KDL::Frame> all(test::kUrdfSegments);
  std::array<KDL::Frame, kDof + 1> frames;
  std::array<KDL::Jacobian, kDof + 1> jac;
  for (auto& j : jac) {
    j.resize(kDof);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const KDL::JntArray& q = w.kq[i];
    if constexpr (kOnePassFk) {
      fk.JntToCart(q, all);
      for (int link = 1; link <= kDof; ++link) {
        frames[static_cast<std::size_t>(link - 1)] =
            all[static_cast<std::size_t>(test::urdf_link_segments(link) - 1)];
      }
      frames[kDof] = all.back();
    } else {
      for (int link = 1; link <= kDof; ++link) {
        fk.JntToCart(q, frames[static_cast<std::size_t>(link - 1)], test::urdf_link_segments(link));
      }
      fk.JntToCart(q, frames[kDof]);
    }
    for (int link = 1; link <= kDof; ++link) {
      const auto l = static_cast<std::size_t>(link - 1);
      const Vec3& p = w.local_point[l];
      const KDL::Vector p_world = frames[l] * KDL::Vector(p.x(), p.y(), p.z());
      jac_solver.JntToJac(q, jac[l], test::urdf_link_segments(link));
      jac[l].changeRefPoint(p_world - frames[l].p);
    }
    jac_solver.JntToJac(q, jac[kDof]);
    benchmark::DoNotOptimize(jac);
    benchmark::ClobberMemory();
    i = (i + 1) % kConfigs;
  }
}

void BM_Kdl(benchmark::State& state) { kdl_work<false>(state); }
void BM_KdlOnePassFk(benchmark::State& state) { kdl_work<true>(state); }

BENCHMARK(BM_Ours)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_Kdl)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_KdlOnePassFk)->Unit(benchmark::kNanosecond);

// Console output as usual, and the fastest CPU time per iteration of each benchmark kept for the
// ratio (CPU rather than wall time: the machine may be shared).
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      // Single runs, or the medians when only aggregates are reported.
      const bool usable = r.run_type == Run::RT_Iteration || r.aggregate_name == "median";
      if (usable && !r.error_occurred) {
        const std::string name = r.run_name.function_name;
        const double t = r.GetAdjustedCPUTime();  // CPU time: robust to a loaded machine
        auto it = best_.find(name);
        if (it == best_.end() || t < it->second) {
          best_[name] = t;
        }
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }

  void print_ratios() const {
    const auto ours = best_.find("BM_Ours");
    if (ours == best_.end() || !(ours->second > 0.0)) {
      return;
    }
    std::fflush(stdout);
    GetOutputStream().flush();
    std::printf("\nFK of all frames + 7 Jacobians, CPU time per configuration (fastest run):\n");
    std::printf("  ours                        %10.1f ns\n", ours->second);
    for (const char* name : {"BM_Kdl", "BM_KdlOnePassFk"}) {
      const auto kdl = best_.find(name);
      if (kdl != best_.end()) {
        std::printf("  %-27s %10.1f ns   kdl/ours ratio = %.1f\n", name, kdl->second,
                    kdl->second / ours->second);
      }
    }
  }

 private:
  std::map<std::string, double> best_;
};

}  // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, 7);
  if (!args.initialize()) {
    return 1;
  }
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratios();
  std::fflush(stdout);
  benchmark::Shutdown();
  return 0;
}
