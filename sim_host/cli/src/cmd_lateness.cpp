// ivpf-sim lateness: how late this machine wakes a process that sleeps to absolute deadlines
// (hal::SteadyClock, CLOCK_MONOTONIC, TIMER_ABSTIME), as the firmware's executive and the drive
// stand-ins do. tests/firmware/app/e2e_vcan.sh derives the VM's watchdog tolerances from it
// (docs/firmware.md, "Timing"). One line: the wake-ups and their lateness in microseconds.
#include <algorithm>
#include <cstdio>
#include <vector>

#include "commands.hpp"
#include "hal/clock.hpp"

namespace sim::cli {

namespace {

struct LatenessOptions {
  double period_ms = 40.0;
  double seconds = 5.0;
};

int run_lateness(const LatenessOptions& o) {
  if (!(o.period_ms >= 0.1 && o.period_ms <= 10000.0) || !(o.seconds > 0.0 && o.seconds <= 600.0)) {
    std::fprintf(stderr, "ivpf-sim lateness: --period-ms in [0.1, 10000], --seconds in (0, 600]\n");
    return kExitUsage;
  }
  const hal::SteadyClock clock;
  const auto period_us = static_cast<std::uint64_t>(o.period_ms * 1000.0);
  const auto n = static_cast<std::size_t>(o.seconds * 1000.0 / o.period_ms);
  std::vector<std::uint64_t> late;
  late.reserve(n);
  std::uint64_t due = clock.now_us();
  for (std::size_t i = 0; i < n; ++i) {
    due += period_us;
    clock.sleep_until_us(due);
    const std::uint64_t now = clock.now_us();
    late.push_back(now > due ? now - due : 0);
    if (now > due + period_us) due = now;  // a stall: the next deadline from now, as a new wait
  }
  std::sort(late.begin(), late.end());
  const auto at = [&late](double p) { return late[std::min(late.size() - 1, static_cast<std::size_t>(p * static_cast<double>(late.size())))]; };
  std::printf("lateness: %zu wake-ups every %.1f ms: p50 %llu p99 %llu max %llu us\n", late.size(), o.period_ms,
              static_cast<unsigned long long>(at(0.5)), static_cast<unsigned long long>(at(0.99)),
              static_cast<unsigned long long>(late.back()));
  return kExitOk;
}

}  // namespace

void add_lateness_command(CLI::App& app, int& exit_code) {
  const auto [c, o] = add_command<LatenessOptions>(
      app, exit_code, "lateness", run_lateness,
      "How late this machine wakes a process sleeping to absolute deadlines (p50, p99, max in us).");
  c->add_option("--period-ms", o->period_ms, "Period of the deadlines (ms)")->capture_default_str();
  c->add_option("--seconds", o->seconds, "How long to measure (s)")->capture_default_str();
}

}  // namespace sim::cli
