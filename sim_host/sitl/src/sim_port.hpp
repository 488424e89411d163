#pragma once
// sim::SimPort: the firmware executive's CyclePort over the simulator, so that software-in-the-loop
// runs run firmware::executive::Executive itself on a hal::ManualClock. Behind the port: six
// simulated CiA 402 drives around the run's plant (sim::RunRecorder, the same plant as the CAN
// drive emulator) on hal's in-memory joint bus, a simulated sensor publishing the scenario's
// obstacles on hal's in-memory feed at the scenario's sensor rate and latency (as `ivpf-sim
// sensor` does on the bus), and the route planner service run between cycles: a request is
// planned after the cycle that made it and its answer delivered planner_latency_s of scene time
// later, so a run is the same on every machine. After each cycle the port records the sample and
// moves the plant one period; it ends the run (OperatorCommands::quit) when the recorder says so,
// after the scenario's duration, or when the start-up lasts too long. No exceptions; the phases
// before the cycle allocate nothing, the recording after it does (the run's series).
#include <cstdint>
#include <cstdio>

#include "firmware/cycle/config.hpp"
#include "firmware/cycle/control_cycle.hpp"
#include "firmware/executive/cycle_port.hpp"
#include "firmware/executive/executive.hpp"
#include "firmware/executive/route_service.hpp"
#include "hal/memory.hpp"
#include "run_recorder.hpp"
#include "sim/scenario.hpp"
#include "sim/sensor_model.hpp"
#include "sim/sitl/simulation.hpp"

namespace sim::sitl {

// The firmware's configuration of a scenario's run: its rate, target, tolerance, hand, the
// planner's parameter set, the safety layer (on only with Layers::kFull), the route.
firmware::cycle::Config firmware_config(const Scenario& s, Planner planner, Layers layers);

// Six drives' CiA 402 power state as the firmware's requests move it (the CAN emulator's
// behaviour without the bus): enable -> Operation enabled in the next cycle; quick stop -> Quick
// stop active, velocity ramped to zero by the plant; fault reset / disable -> Switch on disabled.
struct SimDrives {
  hal::DriveState state = hal::DriveState::kSwitchOnDisabled;
  void take_requests(hal::MemoryJointBus& bus) noexcept;
  [[nodiscard]] bool driving() const noexcept { return state == hal::DriveState::kOperationEnabled; }
};

class SimPort final : public firmware::executive::CyclePort {
 public:
  // The cycle at `first_cycle_us` is the simulated sensor's first measurement. Every reference
  // must outlive the port.
  SimPort(const Scenario& s, const firmware::cycle::Config& cfg, RunRecorder& rec, firmware::cycle::ControlCycle& cc,
          hal::MemoryJointBus& bus, hal::MemoryObstacleFeed& feed, firmware::executive::RouteService& planner,
          firmware::executive::OperatorCommands& commands, std::uint64_t first_cycle_us) noexcept;

  void start(std::uint64_t /*now_us*/) noexcept override {}
  void drain(std::uint64_t /*now_us*/) noexcept override {}
  // The SYNC: the sensor's lists that have arrived, the drives' feedback sampled now, the
  // planner's answer when it is due.
  bool send_sync(std::uint64_t now_us) noexcept override;
  bool collect(std::uint64_t /*deadline_us*/) noexcept override { return true; }
  [[nodiscard]] std::uint64_t last_feedback_us() const noexcept override { return sync_us_; }
  // After the cycle: the planner runs, the sample is recorded, the plant follows the command.
  void send_commands(std::uint64_t now_us) noexcept override;
  [[nodiscard]] firmware::cycle::BusHealth health() const noexcept override { return {}; }
  [[nodiscard]] int failed_bring_up() const noexcept override { return -1; }
  void leave(std::uint64_t /*now_us*/) noexcept override {}
  void print_start_failure(std::FILE* /*out*/) const override {}
  void print_counters(std::FILE* /*out*/) const override {}

  // Whether the firmware reached kRunning.
  [[nodiscard]] bool running_seen() const noexcept { return running_seen_; }

 private:
  [[nodiscard]] double scene_time(std::uint64_t t_us) const noexcept;
  void sense(std::uint64_t now_us) noexcept;
  void record(std::uint64_t now_us, const firmware::cycle::CycleRecord& r, firmware::cycle::State state) noexcept;
  void end_run() noexcept { commands_.quit = 1; }
  // A task (s.targets): a moving leg's pose handed to the cycle before it runs; the cycle's goal
  // events (goal id = leg + 1) into the metrics' legs.
  void move_goal(std::uint64_t now_us) noexcept;
  void take_goal_events(double t) noexcept;

  const Scenario& s_;
  const firmware::cycle::Config& cfg_;
  RunRecorder& rec_;
  firmware::cycle::ControlCycle& cc_;
  hal::MemoryJointBus& bus_;
  hal::MemoryObstacleFeed& feed_;
  firmware::executive::RouteService& planner_;
  firmware::executive::OperatorCommands& commands_;
  SimDrives drives_;
  std::uint64_t sensor_period_us_;
  std::uint64_t planner_latency_us_;
  std::uint64_t next_list_us_;      // the sensor's next measurement
  std::uint64_t control_t0_us_ = 0; // first running cycle: scene time 0
  std::uint64_t sync_us_ = 0;       // this cycle's SYNC
  std::uint64_t reply_at_us_ = 0;
  // The lists in flight: captured at next_list_us_, delivered as the scenario's sensor says.
  SensorModel sensor_;
  std::uint32_t sequence_ = 0;
  int cycle_ = 0;                   // cycles since the start
  int cycles_ = 0;                  // the run's length in cycles (the recorder's)
  int startup_cycles_ = 0;
  int max_startup_cycles_ = 0;
  bool reply_pending_ = false;
  bool running_seen_ = false;
};

}  // namespace sim::sitl
