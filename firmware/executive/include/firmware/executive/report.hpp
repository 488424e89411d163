#pragma once
// What ivpf-fw tells about a run: the fault events as they happen (telemetry thread), and on exit
// the counters, the cycle timing from fixed histograms, and the --summary JSON (docs/firmware.md,
// "Telemetry"). Times are the executive's clock's (scene time, hal/clock.hpp).
#include <array>
#include <cstdint>
#include <cstdio>
#include <string>

#include "firmware/cycle/control_cycle.hpp"
#include "firmware/executive/service_link.hpp"

namespace firmware::executive {

// Timing statistics without heap: a histogram with 1 us bins up to 50 ms.
class Histogram {
 public:
  static constexpr int kBins = 50000;
  void add(std::int64_t us) noexcept;
  [[nodiscard]] std::int64_t percentile(double p) const noexcept;
  [[nodiscard]] double mean() const noexcept { return n_ != 0 ? sum_ / static_cast<double>(n_) : 0.0; }
  [[nodiscard]] std::int64_t max() const noexcept { return n_ != 0 ? max_ : 0; }
  [[nodiscard]] std::int64_t min() const noexcept { return n_ != 0 ? min_ : 0; }
  [[nodiscard]] std::uint64_t count() const noexcept { return n_; }

 private:
  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t n_ = 0;
  double sum_ = 0.0;
  std::int64_t max_ = 0;
  std::int64_t min_ = 0x7FFFFFFF;
};

// The running cycles' timing (the executive fills it; about 1 MB: allocate it at start-up).
struct Timing {
  Histogram period;          // start-to-start of consecutive cycles
  Histogram wake_late;       // wake-up minus deadline
  Histogram step;            // ControlCycle::cycle
  Histogram feedback;        // SYNC to the last TPDO
  Histogram sync_to_command; // SYNC to the last RPDO
  std::uint64_t feedback_incomplete = 0;
};

// One fault or recovery event: a log line on `out` and the service manager's STATUS=. t0_s: the
// first running cycle's time; period_us: the cycle's period, to say when the quick stop comes.
void print_event(std::FILE* out, const cycle::FaultEvent& e, double t0_s, std::uint64_t period_us, int quick_stop_delay_cycles,
                 ServiceLink& service);

// The exit lines of the cycle's own counters ("exit: state ..., cycles ..."); the bus's counters
// follow them (CyclePort::print_counters), then print_timing.
void print_counters(std::FILE* out, const cycle::ControlCycle& cc, std::uint64_t telemetry_dropped);
void print_timing(std::FILE* out, const Timing& t);
// The --summary JSON: one line. False when `path` cannot be written.
bool write_summary(const std::string& path, const cycle::ControlCycle& cc, const Timing& t);

}  // namespace firmware::executive
