// The firmware's whole control cycle (firmware::cycle::ControlCycle::cycle over hal's in-memory bus and
// feed: watchdogs, tracker, IVPF field, safety layer, separation monitor), for the typical, the
// crowded and the in-contact scene of bench_scenes.hpp, with its parts timed in the same process: the field alone
// (ivpf::step, the anchor), the safety layer alone, the monitor alone. Every figure is printed as
// the median of the repetitions with its min and max, and the full cycle as a ratio against the
// field step measured beside it (docs/safety.md, "Cost").
#include <benchmark/benchmark.h>

#include "bench_args.hpp"
#include "bench_scenes.hpp"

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

ivpf::Model model() {
  ivpf::Model m;
  if (!ivpf::make_model(kinematics::j2n6s200(), ivpf::tuned(), m)) std::abort();
  return m;
}

// The scene of bench_scenes.hpp selected by a benchmark argument (0 typical, 1 crowded, 2 in contact).
ivpf::StepInput step_input(std::int64_t which) {
  static const ivpf::Model m = model();
  return bench::scene(m, static_cast<bench::Scene>(which));
}

// The same scene as the sensor's list.
hal::ObstacleList sensor_list(std::int64_t which) {
  const ivpf::StepInput in = step_input(which);
  hal::ObstacleList l{};
  l.count = in.num_obstacles;
  for (int j = 0; j < in.num_obstacles; ++j) {
    const ivpf::Obstacle& src = in.obstacles[static_cast<std::size_t>(j)];
    hal::Obstacle& o = l.items[static_cast<std::size_t>(j)];
    o.id = static_cast<std::uint8_t>(src.id);
    o.velocity_m_s = {src.velocity.x(), src.velocity.y(), src.velocity.z()};
    if (const auto* box = std::get_if<geo::Box>(&src.shape)) {
      const Eigen::Quaterniond q(box->rotation);
      o.shape = hal::ObstacleShape::kBox;
      o.position_m = {box->center.x(), box->center.y(), box->center.z()};
      o.size_m = {box->half_extents.x(), box->half_extents.y(), box->half_extents.z()};
      o.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
    } else {
      const auto& sphere = std::get<geo::Sphere>(src.shape);
      o.shape = hal::ObstacleShape::kSphere;
      o.position_m = {sphere.center.x(), sphere.center.y(), sphere.center.z()};
      o.size_m = {sphere.radius, 0.0, 0.0};
    }
  }
  return l;
}

// The anchor: the field alone.
void BM_FieldStep(benchmark::State& st) {
  const ivpf::Model m = model();
  ivpf::Data d;
  ivpf::StepOutput out;
  const ivpf::StepInput in = step_input(st.range(0));
  for (auto _ : st) {
    ivpf::step(m, d, in, out);
    benchmark::DoNotOptimize(out.qdot);
  }
}
BENCHMARK(BM_FieldStep)->Arg(0)->Arg(1)->Arg(2)->ReportAggregatesOnly(true);

// The safety layer alone, after the field's step (kinematics and bodies in place).
void BM_SafetyLayer(benchmark::State& st) {
  const ivpf::Model m = model();
  ivpf::Data d;
  ivpf::StepOutput out;
  const ivpf::StepInput in = step_input(st.range(0));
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
  st.counters["self_pairs"] = r.self_pairs;
  st.counters["evading"] = r.outcome == ivpf::safety::SafetyOutcome::kEvade ? 1.0 : 0.0;
  st.counters["min_distance"] = out.min_distance;
}
BENCHMARK(BM_SafetyLayer)->Arg(0)->Arg(1)->Arg(2)->ReportAggregatesOnly(true);

void BM_SeparationMonitor(benchmark::State& st) {
  const ivpf::Model m = model();
  ivpf::Data d;
  ivpf::StepOutput out;
  const ivpf::StepInput in = step_input(st.range(0));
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
  const kinematics::JointVector q = bench::home();
  for (int j = 0; j < hal::kJoints; ++j) {
    hal::JointFeedback& f = bus->feedback.joints[static_cast<std::size_t>(j)];
    f.position_rad = q[j];
    f.state = hal::DriveState::kOperationEnabled;
    f.fresh = true;
  }
  feed->list = sensor_list(st.range(0));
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
    ->Args({2, 1})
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
  std::printf("\nFirmware control cycle, %d link bodies x 16 obstacles, median CPU time of the repetitions (cv: their "
              "spread):\n", model().robot.num_bodies);
  static constexpr const char* kScenes[] = {"typical", "crowded", "in contact"};
  for (int scene = 0; scene < 3; ++scene) {
    const std::string a = std::to_string(scene);
    const Spread full = get("BM_ControlCycle/" + a + "/1");
    const Spread field = get("BM_FieldStep/" + a);
    std::printf("  %s scene: full cycle %s; without the safety layer %s; parts: field %s, safety layer %s, "
                "monitor %s\n",
                kScenes[scene], us(full).c_str(), scene < 2 ? us(get("BM_ControlCycle/" + a + "/0")).c_str() : "-",
                us(field).c_str(), us(get("BM_SafetyLayer/" + a)).c_str(),
                scene < 2 ? us(get("BM_SeparationMonitor/" + a)).c_str() : "-");
    if (field.median > 0.0) {
      static constexpr const char* kGoals[] = {"(goal: full cycle <= 10 us)", "(goal: full cycle <= 20 us)",
                                               "(the evasion's worst case, no goal)"};
      std::printf("  %s full-cycle/field-step ratio = %.2f %s\n", kScenes[scene], full.median / field.median,
                  kGoals[scene]);
    }
  }
  benchmark::Shutdown();
  return 0;
}
