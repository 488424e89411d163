// The firmware's whole control cycle (firmware::cycle::ControlCycle::cycle over hal's in-memory bus and
// feed: watchdogs, tracker, IVPF field, safety layer, separation monitor), for the typical and
// the crowded scene of bench_ivpf, with its parts timed in the same process: the field alone
// (ivpf::step, the anchor), the safety layer alone, the monitor alone. Every figure is printed as
// the median of the repetitions with its min and max, and the full cycle as a ratio against the
// field step measured beside it (docs/safety.md, "Cost").
#include <benchmark/benchmark.h>

#include "bench_args.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "firmware/cycle/control_cycle.hpp"
#include "hal/memory.hpp"
#include "ivpf/controller.hpp"
#include "ivpf/safety/safety_filter.hpp"

namespace {

using ivpf::Vec3;
namespace geo = ivpf::geometry;
constexpr double kDeg = std::numbers::pi / 180.0;

kinematics::JointVector home() {
  kinematics::JointVector q;
  q << 275 * kDeg, 167.5 * kDeg, 57 * kDeg, 240 * kDeg, 82.5 * kDeg, 75 * kDeg;
  return q;
}

// The scenes of bench_ivpf: 16 obstacles, 2 of them boxes; crowded: all within 20 cm of the arm.
hal::ObstacleList sensor_list(bool crowded) {
  hal::ObstacleList l{};
  l.count = 16;
  for (int j = 0; j < 16; ++j) {
    hal::Obstacle& o = l.items[static_cast<std::size_t>(j)];
    o.id = static_cast<std::uint8_t>(j);
    const double a = 0.39 * j;
    const Vec3 c = crowded ? Vec3(0.3 + 0.18 * std::cos(a), -0.2 + 0.2 * std::sin(a), 0.35 + 0.015 * j)
                           : Vec3(0.55 * std::cos(a), 0.55 * std::sin(a), 0.15 + 0.04 * j);
    o.position_m = {c.x(), c.y(), c.z()};
    o.velocity_m_s = {0.02 * (j % 3), -0.05, 0.01};
    if (j == 4 || j == 11) {
      o.shape = hal::ObstacleShape::kBox;
      o.size_m = {0.005, 0.12, 0.12};
      const Eigen::Quaterniond q(Eigen::AngleAxisd(a, Vec3::UnitZ()));
      o.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
    } else {
      o.shape = hal::ObstacleShape::kSphere;
      o.size_m = {0.04, 0.0, 0.0};
    }
  }
  return l;
}

ivpf::StepInput step_input(bool crowded) {
  ivpf::StepInput in;
  in.q = home();
  in.target.position = Vec3(0.45, 0.0, 0.4);
  const hal::ObstacleList l = sensor_list(crowded);
  in.num_obstacles = l.count;
  for (int j = 0; j < l.count; ++j) {
    const hal::Obstacle& h = l.items[static_cast<std::size_t>(j)];
    const Vec3 c(h.position_m[0], h.position_m[1], h.position_m[2]);
    ivpf::Obstacle& o = in.obstacles[static_cast<std::size_t>(j)];
    o.id = h.id;
    o.velocity = Vec3(h.velocity_m_s[0], h.velocity_m_s[1], h.velocity_m_s[2]);
    if (h.shape == hal::ObstacleShape::kBox) {
      const Eigen::Quaterniond q(h.orientation_wxyz[0], h.orientation_wxyz[1], h.orientation_wxyz[2], h.orientation_wxyz[3]);
      o.shape = geo::Box{c, q.toRotationMatrix(), Vec3(h.size_m[0], h.size_m[1], h.size_m[2])};
    } else {
      o.shape = geo::Sphere{c, h.size_m[0]};
    }
  }
  return in;
}

ivpf::Model model() {
  ivpf::Model m;
  if (!ivpf::make_model(kinematics::j2n6s200(), ivpf::tuned(), m)) std::abort();
  return m;
}

// The anchor: the field alone.
void BM_FieldStep(benchmark::State& st) {
  const ivpf::Model m = model();
  ivpf::Data d;
  ivpf::StepOutput out;
  const ivpf::StepInput in = step_input(st.range(0) != 0);
  for (auto _ : st) {
    ivpf::step(m, d, in, out);
    benchmark::DoNotOptimize(out.qdot);
  }
}
BENCHMARK(BM_FieldStep)->Arg(0)->Arg(1)->ReportAggregatesOnly(true);

// The safety layer alone, after the field's step (kinematics and bodies in place).
void BM_SafetyLayer(benchmark::State& st) {
  const ivpf::Model m = model();
  ivpf::Data d;
  ivpf::StepOutput out;
  const ivpf::StepInput in = step_input(st.range(0) != 0);
  ivpf::step(m, d, in, out);
  const ivpf::safety::SafetyParameters sp;
  auto filter = std::make_unique<ivpf::safety::SafetyFilter>();
  kinematics::JointVector qdot = kinematics::JointVector::Zero();
  ivpf::safety::SafetyResult r;
  for (auto _ : st) {
    r = filter->filter(sp, m, d, in, out.qdot, out.qdot, 0.004, qdot);
    benchmark::DoNotOptimize(qdot);
  }
  st.counters["pairs"] = r.pairs;
  st.counters["active"] = r.active;
  st.counters["qp_iterations"] = r.iterations;
}
BENCHMARK(BM_SafetyLayer)->Arg(0)->Arg(1)->ReportAggregatesOnly(true);

void BM_SeparationMonitor(benchmark::State& st) {
  const ivpf::Model m = model();
  ivpf::Data d;
  ivpf::StepOutput out;
  const ivpf::StepInput in = step_input(st.range(0) != 0);
  ivpf::step(m, d, in, out);
  const firmware::cycle::EnvelopeConfig e;
  firmware::cycle::SeparationMonitor mon;
  for (auto _ : st) {
    const firmware::cycle::EnvelopeResult r = mon.evaluate(e, d, in, out, out.qdot);
    benchmark::DoNotOptimize(r.scale);
  }
}
BENCHMARK(BM_SeparationMonitor)->Arg(0)->Arg(1)->ReportAggregatesOnly(true);

// The whole cycle as ivpf-fw runs it, every layer on (Layers::kFull of the simulator).
void BM_ControlCycle(benchmark::State& st) {
  static const ivpf::Model m = model();
  firmware::cycle::Config cfg;
  cfg.has_target = true;
  cfg.target.position = Vec3(0.45, 0.0, 0.4);
  cfg.safety.enabled = st.range(1) != 0;
  auto bus = std::make_unique<hal::MemoryJointBus>();
  auto feed = std::make_unique<hal::MemoryObstacleFeed>();
  auto cycle = std::make_unique<firmware::cycle::ControlCycle>(cfg, m, *bus, *feed);
  const kinematics::JointVector q = home();
  for (int j = 0; j < hal::kJoints; ++j) {
    hal::JointFeedback& f = bus->feedback.joints[static_cast<std::size_t>(j)];
    f.position_rad = q[j];
    f.state = hal::DriveState::kOperationEnabled;
    f.fresh = true;
  }
  feed->list = sensor_list(st.range(0) != 0);
  std::uint64_t now = 1'000'000;
  const std::uint64_t period = cycle->period_us();
  feed->list.stamp_us = now;
  for (auto& o : feed->list.items) o.stamp_us = now;
  cycle->start(now);
  for (int k = 0; k < 3; ++k) {  // start-up: Running from here on
    now += period;
    for (auto& f : bus->feedback.joints) f.stamp_us = now;
    feed->list.stamp_us = now;
    cycle->cycle(now);
  }
  int safety_cycles = 0;
  std::uint64_t k = 0;
  for (auto _ : st) {
    now += period;
    for (auto& f : bus->feedback.joints) f.stamp_us = now;
    if (++k % 8 == 0) {  // a new sensor list every 8 cycles (about 30 Hz at 250 Hz)
      feed->list.stamp_us = now;
      for (auto& o : feed->list.items) o.stamp_us = now;
    }
    const firmware::cycle::CycleRecord& r = cycle->cycle(now);
    safety_cycles += r.safety != 0 ? 1 : 0;
    benchmark::DoNotOptimize(r.qdot_cmd);
  }
  if (cycle->state() != firmware::cycle::State::kRunning) st.SkipWithError("the cycle left Running");
  st.counters["safety_active"] = benchmark::Counter(safety_cycles, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_ControlCycle)
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({0, 0})
    ->Args({1, 0})
    ->ReportAggregatesOnly(true);

struct Spread {
  double median = 0.0;
  double cv = 0.0;  // coefficient of variation over the repetitions (stddev / mean)
};

class Collect : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, Spread> ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      std::string name = r.run_name.function_name;
      if (!r.run_name.args.empty()) name += "/" + r.run_name.args;
      Spread& s = ns[name];
      if (r.run_type == Run::RT_Aggregate) {
        if (r.aggregate_name == "median") s.median = r.GetAdjustedCPUTime();
        if (r.aggregate_name == "cv") s.cv = r.cpu_accumulated_time;  // a ratio, stored raw
      }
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
  const auto get = [&](const std::string& n) { return rep.ns.count(n) != 0 ? rep.ns[n] : Spread{}; };
  const auto us = [](const Spread& s) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.2f us (cv %.0f %%)", s.median / 1e3, 100.0 * s.cv);
    return std::string(buf);
  };
  std::printf("\nFirmware control cycle, 8 link bodies x 16 obstacles, median CPU time of 9 repetitions (cv: their spread):\n");
  for (int crowded = 0; crowded < 2; ++crowded) {
    const std::string a = crowded != 0 ? "1" : "0";
    const Spread full = get("BM_ControlCycle/" + a + "/1");
    const Spread nolayer = get("BM_ControlCycle/" + a + "/0");
    const Spread field = get("BM_FieldStep/" + a);
    std::printf("  %s scene: full cycle %s; without the safety layer %s; parts: field %s, safety layer %s, "
                "monitor %s\n",
                crowded != 0 ? "crowded" : "typical", us(full).c_str(), us(nolayer).c_str(), us(field).c_str(),
                us(get("BM_SafetyLayer/" + a)).c_str(), us(get("BM_SeparationMonitor/" + a)).c_str());
    if (field.median > 0.0) {
      std::printf("  %s full-cycle/field-step ratio = %.2f (goal: full cycle <= %s us)\n",
                  crowded != 0 ? "crowded" : "typical", full.median / field.median, crowded != 0 ? "20" : "10");
    }
  }
  benchmark::Shutdown();
  return 0;
}
