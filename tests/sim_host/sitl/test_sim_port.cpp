// sim::sitl::SimPort under firmware::executive::Executive (sim_host/sitl/sim_port.hpp): the run the
// simulator makes of a scenario goes through the firmware's own loop, and once the start-up is
// over that loop, the cycle, the simulated drives and sensor and the recorder (no series kept)
// allocate nothing.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "alloc_counter.hpp"
#include "firmware/executive/executive.hpp"
#include "firmware/executive/route_service.hpp"
#include "hal/memory.hpp"
#include "result_text.hpp"
#include "run_recorder.hpp"
#include "sim/sitl/simulation.hpp"
#include "sim_port.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

namespace {

namespace fwc = firmware::cycle;
namespace fwe = firmware::executive;

// The port the executive sees: the SimPort, with the allocations counted from the cycle
// `from` on.
class CountingPort final : public fwe::CyclePort {
 public:
  CountingPort(fwe::CyclePort& inner, int from) : inner_{inner}, from_{from} {}
  void start(std::uint64_t t) noexcept override { inner_.start(t); }
  void drain(std::uint64_t t) noexcept override { inner_.drain(t); }
  bool send_sync(std::uint64_t t) noexcept override {
    if (++cycles == from_) scope_.emplace();
    return inner_.send_sync(t);
  }
  bool collect(std::uint64_t t) noexcept override { return inner_.collect(t); }
  [[nodiscard]] std::uint64_t last_feedback_us() const noexcept override { return inner_.last_feedback_us(); }
  void send_commands(std::uint64_t t) noexcept override { inner_.send_commands(t); }
  [[nodiscard]] fwc::BusHealth health() const noexcept override { return inner_.health(); }
  [[nodiscard]] int failed_bring_up() const noexcept override { return inner_.failed_bring_up(); }
  void leave(std::uint64_t t) noexcept override {
    if (scope_) counted = scope_->stats();
    scope_.reset();
    inner_.leave(t);
  }
  void print_start_failure(std::FILE* out) const override { inner_.print_start_failure(out); }
  void print_counters(std::FILE* out) const override { inner_.print_counters(out); }

  int cycles = 0;
  ivpf::test::AllocStats counted{};

 private:
  fwe::CyclePort& inner_;
  int from_;
  std::optional<ivpf::test::AllocScope> scope_;
};

}  // namespace

TEST_GROUP(SimPort){};

TEST(SimPort, GivenADynamicPaperScene_ThenTheExecutiveRunsItAndAllocatesNothingAfterStartUp) {
  IGNORE_ALL_LEAKS_IN_TEST();  // yaml-cpp's statics, made by the first scenario read in the process
  sim::Scenario s;
  std::string err;
  CHECK_TEXT(passed(sim::load_scenario(std::string(IVPF_SCENARIO_DIR) + "/paper_dynamic_2.yaml", s), err), err.c_str());
  sim::sitl::RunOptions opt;
  opt.record = false;
  opt.layers = sim::Layers::kFull;
  sim::sitl::RunRecorder rec(s, opt, sim::Planner::kIvpf);
  const fwc::Config cfg = sim::sitl::firmware_config(s, sim::Planner::kIvpf, sim::Layers::kFull);
  CHECK_TEXT(passed(fwc::validate(cfg), err), err.c_str());
  ivpf::Model model;
  CHECK_TEXT(passed(ivpf::make_model(rec.robot(), cfg.params, model), err), err.c_str());
  auto bus = std::make_unique<hal::MemoryJointBus>();
  auto feed = std::make_unique<hal::MemoryObstacleFeed>();
  auto cc = std::make_unique<fwc::ControlCycle>(cfg, model, *bus, *feed);
  auto planner = std::make_unique<fwe::RouteService>(cfg.route, model, s.rrt_seed);
  planner->make_planner();
  fwe::OperatorCommands commands;
  sim::sitl::SimPort sim_port(s, cfg, rec, *cc, *bus, *feed, *planner, commands, 1'000'000);
  CountingPort port(sim_port, 20);
  const fwe::ExecutiveTiming timing = fwe::executive_timing(cfg);
  hal::ManualClock clock(1'000'000 - timing.period_us);
  auto ring = std::make_unique<fwc::TelemetryRing>();
  auto stats = std::make_unique<fwe::Timing>();
  fwe::NullServiceLink service;
  fwe::WatchdogSchedule watchdog{0};
  fwe::Executive exec(clock, port, *cc, *ring, *stats, commands, service, watchdog);
  exec.set_log(nullptr);
  CHECK(exec.run(fwe::ExitPolicy{}, timing) == fwe::ExitReason::kOperatorQuit);  // the port ended the run
  CHECK(sim_port.running_seen());
  CHECK(cc->state() == fwc::State::kRunning);
  CHECK(cc->counters().safety_active_cycles > 0);  // the safety layer worked in the counted cycles
  CHECK(port.cycles > 1000);
  const sim::RunResult res = rec.take();
  CHECK(res.metrics.arrived);
  if (ivpf::test::alloc_counting_available()) CHECK_EQUAL(0U, port.counted.allocations);
}
