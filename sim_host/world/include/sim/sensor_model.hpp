#pragma once
// sim::SensorModel: the simulated obstacle sensor, imperfect on request (the scenario's
// `simulation.sensor_*` keys, docs/scenarios.md "The sensor"). Every 1/rate s it captures the
// scenario's obstacles and schedules the list's arrival latency +- jitter later (uniform; never
// before the previous list's arrival: one pipeline, in order). Each reported position and velocity
// carries a Gaussian error of the declared standard deviation per axis, clipped at 3 sigma (the
// bound the firmware is told); a whole list is lost with probability `dropout`; each obstacle
// starts a burst of `miss_burst` lists on average (geometric) in which it is not reported with
// probability `miss` per list. Everything is drawn from `seed`: the same scenario gives the same
// lists in the software-in-the-loop run and on the bus (`ivpf-sim sensor`, `ivpf-sim e2e`).
// The lists in flight are a fixed ring; capture() and deliver() allocate nothing.
#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "hal/obstacle_feed.hpp"
#include "sim/scenario.hpp"

namespace sim {

// Lists in flight at once: latency x rate below this (the scenario reader checks).
inline constexpr int kSensorInFlight = 64;
inline constexpr double kSensorErrorBound = 3.0;  // errors are clipped at this many sigma

// What the firmware is told of the simulated sensor (its `sensor:` declaration, docs/firmware.md):
// the truth, the errors by their bounds (kSensorErrorBound sigma), the obstacles' acceleration as
// the scenario declares it. The software-in-the-loop run and `ivpf-sim e2e` both use it.
struct SensorDeclaration {
  double rate_hz = 30.0;
  double latency_s = 0.0;
  double latency_jitter_s = 0.0;
  double noise_m = 0.0;
  double velocity_noise_m_s = 0.0;
  double max_accel_m_s2 = 0.0;
  // Lists in a row it may lose: enough that a longer run of losses has a chance below 1e-6 per
  // list at its dropout (at least the firmware's default, 2): 4 at 5 %, 5 at 10 %.
  int lost_lists = 2;
};
SensorDeclaration sensor_declaration(const Scenario& s) noexcept;

class SensorModel {
 public:
  // `workspace_radius`: an obstacle farther from the base is not reported (the firmware refuses it).
  SensorModel(const Scenario& s, double workspace_radius);

  // Captures the list of scene time `t_s` at clock time `capture_us`; its arrival is scheduled
  // (or it is lost). Returns false when it was dropped.
  bool capture(double t_s, std::uint64_t capture_us) noexcept;
  // The oldest list arrived by `now_us` into `out` (stamp_us = its arrival, capture_us its
  // capture); false when none has.
  bool deliver(std::uint64_t now_us, hal::ObstacleList& out) noexcept;
  [[nodiscard]] bool in_flight() const noexcept { return count_ > 0; }
  // The oldest list's arrival (UINT64_MAX with none in flight).
  [[nodiscard]] std::uint64_t next_arrival_us() const noexcept;

  [[nodiscard]] std::uint32_t dropped() const noexcept { return dropped_; }
  [[nodiscard]] std::uint32_t missed() const noexcept { return missed_; }

 private:
  double gauss_clipped(double sigma) noexcept;
  const Scenario& s_;
  double workspace_radius_;
  std::mt19937_64 rng_;
  std::array<hal::ObstacleList, kSensorInFlight> ring_{};
  int head_ = 0;   // the oldest in flight
  int count_ = 0;
  std::uint64_t last_arrival_us_ = 0;
  std::vector<int> miss_left_;  // per scenario obstacle: lists still missed in its burst
  std::uint32_t dropped_ = 0;
  std::uint32_t missed_ = 0;
};

}  // namespace sim
