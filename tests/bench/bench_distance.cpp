// Distance queries per shape pair: this engine, FCL 0.7 distance (GST_LIBCCD and GST_INDEP, default
// tolerance 1e-6), libccd's ccdGJKIntersect and ccdMPRPenetration (boolean / penetration only, on
// our support mappings), side by side. Prints fcl/ours ratios at the end.
#include <benchmark/benchmark.h>

#include "bench_args.hpp"

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fcl_oracle.hpp"
#include "ivpf/geometry/detail/mpr.hpp"
#include "ivpf/geometry/detail/support.hpp"
#include "ivpf/geometry/distance.hpp"
#include "oracles.hpp"

namespace {

using namespace ivpf::geometry;
namespace d = ivpf::geometry::detail;

constexpr std::size_t kPairs = 1024;  // cycled through, so no single pair stays in the predictor

// Scenes like the controller's: arm-link capsules and obstacles within about a metre; most pairs
// separated (about 10-20 % overlap).
template <class A, class B>
struct Pool {
  std::vector<A> a;
  std::vector<B> b;
  std::vector<fcl_oracle::Placed> fa;
  std::vector<fcl_oracle::Placed> fb;
};

void gen(oracle::Rng& g, Sphere& s) { s = g.sphere(1.0); }
void gen(oracle::Rng& g, Capsule& c) { c = g.capsule(1.0); }
void gen(oracle::Rng& g, Box& b) { b = g.box(1.0); }

template <class A, class B>
const Pool<A, B>& pool() {
  static const Pool<A, B> p = [] {
    Pool<A, B> q;
    oracle::Rng g(4242);
    q.a.resize(kPairs);
    q.b.resize(kPairs);
    q.fa.resize(kPairs);
    q.fb.resize(kPairs);
    for (std::size_t i = 0; i < kPairs; ++i) {
      gen(g, q.a[i]);
      gen(g, q.b[i]);
      fcl_oracle::place(q.fa[i], q.a[i]);
      fcl_oracle::place(q.fb[i], q.b[i]);
    }
    return q;
  }();
  return p;
}

template <class A, class B>
void bm_ours(benchmark::State& st) {
  const auto& p = pool<A, B>();
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(distance(p.a[i], p.b[i]));
    i = (i + 1) % kPairs;
  }
}

template <class A, class B>
void bm_fcl(benchmark::State& st, fcl::GJKSolverType solver) {
  const auto& p = pool<A, B>();
  fcl::DistanceRequestd req;
  req.enable_nearest_points = true;
  req.gjk_solver_type = solver;
  std::size_t i = 0;
  for (auto _ : st) {
    fcl::DistanceResultd res;
    fcl::distance(p.fa[i].geom, p.fa[i].tf, p.fb[i].geom, p.fb[i].tf, req, res);
    benchmark::DoNotOptimize(res.min_distance);
    i = (i + 1) % kPairs;
  }
}

// Full (radius-included) support mappings for libccd.
d::Swept<d::PointCore> full(const Sphere& s) { return {{s.center}, s.radius}; }
d::Swept<d::SegmentCore> full(const Capsule& c) { return {{c.a, c.b}, c.radius}; }
d::BoxCore full(const Box& b) { return d::core_of(b); }

template <class A, class B>
void bm_ccd_gjk(benchmark::State& st) {
  const auto& p = pool<A, B>();
  using SA = decltype(full(p.a[0]));
  using SB = decltype(full(p.b[0]));
  std::vector<SA> sa;
  std::vector<SB> sb;
  for (std::size_t k = 0; k < kPairs; ++k) {
    sa.push_back(full(p.a[k]));
    sb.push_back(full(p.b[k]));
  }
  ccd_t ccd;
  d::ccd_setup<SA, SB>(ccd, 100, 1e-6);
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(ccdGJKIntersect(&sa[i], &sb[i], &ccd));
    i = (i + 1) % kPairs;
  }
}

template <class A, class B>
void bm_ccd_mpr(benchmark::State& st) {
  const auto& p = pool<A, B>();
  using SA = decltype(full(p.a[0]));
  using SB = decltype(full(p.b[0]));
  std::vector<SA> sa;
  std::vector<SB> sb;
  for (std::size_t k = 0; k < kPairs; ++k) {
    sa.push_back(full(p.a[k]));
    sb.push_back(full(p.b[k]));
  }
  ccd_t ccd;
  d::ccd_setup<SA, SB>(ccd, 100, 1e-6);
  std::size_t i = 0;
  for (auto _ : st) {
    ccd_real_t depth = 0.0;
    ccd_vec3_t dir;
    ccd_vec3_t pos;
    benchmark::DoNotOptimize(ccdMPRPenetration(&sa[i], &sb[i], &ccd, &depth, &dir, &pos));
    benchmark::DoNotOptimize(depth);
    i = (i + 1) % kPairs;
  }
}

const char* const kPairNames[] = {"capsule-box", "capsule-capsule", "capsule-sphere", "sphere-box",
                                  "box-box"};

template <class A, class B>
void register_pair(const std::string& name) {
  benchmark::RegisterBenchmark(("ours/" + name).c_str(), bm_ours<A, B>);
  benchmark::RegisterBenchmark(("fcl_libccd/" + name).c_str(),
                               [](benchmark::State& s) { bm_fcl<A, B>(s, fcl::GST_LIBCCD); });
  benchmark::RegisterBenchmark(("fcl_indep/" + name).c_str(),
                               [](benchmark::State& s) { bm_fcl<A, B>(s, fcl::GST_INDEP); });
  benchmark::RegisterBenchmark(("ccd_gjk_intersect/" + name).c_str(), bm_ccd_gjk<A, B>);
  benchmark::RegisterBenchmark(("ccd_mpr_penetration/" + name).c_str(), bm_ccd_mpr<A, B>);
}

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      const bool usable = r.run_type == Run::RT_Iteration || r.aggregate_name == "median";
      if (usable && !r.error_occurred) {
        const std::string name = r.run_name.function_name;
        const double t = r.GetAdjustedCPUTime();
        auto it = best_.find(name);
        if (it == best_.end() || t < it->second) {
          best_[name] = t;
        }
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }

  double get(const std::string& k) const {
    const auto it = best_.find(k);
    return it == best_.end() ? -1.0 : it->second;
  }

  void print_ratios() const {
    std::fflush(stdout);
    GetOutputStream().flush();
    std::printf("\nCPU time per query, ns (fastest run); ratio = FCL / ours\n");
    std::printf("  %-16s %8s %11s %10s %9s %9s %13s %12s\n", "pair", "ours", "fcl_libccd",
                "fcl_indep", "ccd_gjk", "ccd_mpr", "libccd/ours", "indep/ours");
    for (const char* pair : kPairNames) {
      const std::string p = pair;
      const double ours = get("ours/" + p);
      if (!(ours > 0.0)) {
        continue;
      }
      const double fl = get("fcl_libccd/" + p);
      const double fi = get("fcl_indep/" + p);
      std::printf("  %-16s %8.1f %11.1f %10.1f %9.1f %9.1f %13.2f %12.2f\n", pair, ours, fl, fi,
                  get("ccd_gjk_intersect/" + p), get("ccd_mpr_penetration/" + p), fl / ours,
                  fi / ours);
    }
    const double o = get("ours/capsule-box");
    if (o > 0.0) {
      const double best_fcl = std::min(get("fcl_libccd/capsule-box"), get("fcl_indep/capsule-box"));
      std::printf("capsule-box fcl/ours ratio = %.2f (goal >= 3)\n", best_fcl / o);
    }
  }

 private:
  std::map<std::string, double> best_;
};

}  // namespace

int main(int argc, char** argv) {
  register_pair<Capsule, Box>("capsule-box");
  register_pair<Capsule, Capsule>("capsule-capsule");
  register_pair<Capsule, Sphere>("capsule-sphere");
  register_pair<Sphere, Box>("sphere-box");
  register_pair<Box, Box>("box-box");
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
