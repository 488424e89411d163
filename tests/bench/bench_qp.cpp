// The safety layer's QP (ivpf/qp.hpp) on random feasible problems with m = 8, 32 and 128 rows,
// against an anchor run in the same process on the same problems: the unconstrained solve
// (Eigen LLT of G, then solve) that the dual method starts from. Prints min / median / max over
// the repetitions (default 9; --benchmark_repetitions=N to change) and the ratio of the medians
// with its range (min/max against max/min).
#include <benchmark/benchmark.h>

#include "bench_args.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "ivpf/safety/qp.hpp"

namespace {

namespace qp = ivpf::safety::qp;
constexpr int kProblems = 64;

// Random feasible problems like the KKT test's: G with condition up to 1e4, a known feasible
// point x_f, one row in ten through x_f, the unconstrained optimum pushed out of the feasible set.
std::vector<qp::Problem> make_problems(int m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const auto vec = [&](double s) {
    qp::Vec v;
    for (int k = 0; k < qp::kN; ++k) v[k] = s * nd(rng);
    return v;
  };
  std::vector<qp::Problem> ps(static_cast<std::size_t>(kProblems));
  for (qp::Problem& p : ps) {
    qp::Mat a;
    for (int i = 0; i < qp::kN; ++i)
      for (int j = 0; j < qp::kN; ++j) a(i, j) = nd(rng);
    const qp::Mat q = Eigen::HouseholderQR<qp::Mat>(a).householderQ();
    qp::Vec eig;
    for (int k = 0; k < qp::kN; ++k) eig[k] = std::pow(1e4, ud(rng));
    p.G = q * eig.asDiagonal() * q.transpose();
    p.G = 0.5 * (p.G + p.G.transpose()).eval();
    const qp::Vec xf = vec(1.0);
    p.a = -(p.G * (xf + vec(3.0)));
    for (int i = 0; i < m; ++i) {
      const qp::Vec c = vec(std::pow(10.0, 2.0 * ud(rng) - 1.0));
      const double slack = ud(rng) < 0.1 ? 0.0 : c.norm() * ud(rng);
      p.add(c, c.dot(xf) + slack);
    }
  }
  return ps;
}

void BM_Qp(benchmark::State& st) {
  const std::vector<qp::Problem> ps = make_problems(static_cast<int>(st.range(0)), 2026);
  qp::Workspace w;
  qp::Result r;
  std::size_t i = 0;
  long iterations = 0;
  long active = 0;
  long solves = 0;
  for (auto _ : st) {
    qp::solve(ps[i], w, r);
    benchmark::DoNotOptimize(r.x);
    iterations += r.iterations;
    active += r.active_count;
    ++solves;
    i = (i + 1) % ps.size();
  }
  st.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(std::max(1L, solves));
  st.counters["active"] = static_cast<double>(active) / static_cast<double>(std::max(1L, solves));
}

void BM_UnconstrainedLlt(benchmark::State& st) {
  const std::vector<qp::Problem> ps = make_problems(static_cast<int>(st.range(0)), 2026);
  std::size_t i = 0;
  for (auto _ : st) {
    const qp::Problem& p = ps[i];
    qp::Vec x = p.G.llt().solve(-p.a);
    benchmark::DoNotOptimize(x);
    i = (i + 1) % ps.size();
  }
}

double stat_min(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }
double stat_max(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

BENCHMARK(BM_Qp)->Arg(8)->Arg(32)->Arg(128)->ComputeStatistics("min", stat_min)->ComputeStatistics("max", stat_max);
BENCHMARK(BM_UnconstrainedLlt)->Arg(8)->Arg(32)->Arg(128)->ComputeStatistics("min", stat_min)->ComputeStatistics("max", stat_max);

struct Spread {
  double min = 0.0;
  double median = 0.0;
  double max = 0.0;
};

// Collects min / median / max CPU time per benchmark for the summary.
class Collect : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, Spread> ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Aggregate) continue;
      std::string name = r.run_name.function_name;
      if (!r.run_name.args.empty()) name += "/" + r.run_name.args;
      Spread& s = ns[name];
      if (r.aggregate_name == "median") s.median = r.GetAdjustedCPUTime();
      if (r.aggregate_name == "min") s.min = r.GetAdjustedCPUTime();
      if (r.aggregate_name == "max") s.max = r.GetAdjustedCPUTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  bench::Args args(argc, argv, 9);
  if (!args.initialize()) {
    return 1;
  }
  Collect rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  std::printf("\nQP solve vs unconstrained LLT solve of the same %d problems, CPU ns min / median / max:\n",
              kProblems);
  for (const char* m : {"8", "32", "128"}) {
    const Spread q = rep.ns[std::string("BM_Qp/") + m];
    const Spread a = rep.ns[std::string("BM_UnconstrainedLlt/") + m];
    if (q.median <= 0.0 || a.median <= 0.0) continue;
    std::printf("  m = %3s: qp %.0f / %.0f / %.0f, llt %.1f / %.1f / %.1f\n", m, q.min, q.median, q.max, a.min,
                a.median, a.max);
    std::printf("  m = %3s: qp/llt ratio = %.1f (range %.1f .. %.1f)\n", m, q.median / a.median,
                q.min / std::max(a.max, 1e-9), q.max / std::max(a.min, 1e-9));
  }
  benchmark::Shutdown();
  return 0;
}
