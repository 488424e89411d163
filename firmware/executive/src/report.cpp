// The run's report: fault events, exit counters, timing, the --summary JSON (firmware/executive/report.hpp).
#include "firmware/executive/report.hpp"

#include <algorithm>

#include "firmware/executive/log.hpp"

namespace firmware::executive {

using cycle::ControlCycle;
using cycle::CycleCounters;
using cycle::FaultEvent;

void Histogram::add(std::int64_t us) noexcept {
  const std::int64_t b = us < 0 ? 0 : (us >= kBins ? kBins - 1 : us);
  ++bins_[static_cast<std::size_t>(b)];
  ++n_;
  sum_ += static_cast<double>(us);
  max_ = std::max(max_, us);
  min_ = std::min(min_, us);
}

std::int64_t Histogram::percentile(double p) const noexcept {
  if (n_ == 0) return 0;
  const auto target = static_cast<std::uint64_t>(p * static_cast<double>(n_));
  std::uint64_t acc = 0;
  for (int i = 0; i < kBins; ++i) {
    acc += bins_[static_cast<std::size_t>(i)];
    if (acc > target) return i;
  }
  return kBins - 1;
}

void print_event(std::FILE* out, const FaultEvent& e, double t0_s, std::uint64_t period_us, int quick_stop_delay_cycles,
                 ServiceLink& service) {
  if (e.recovery) {
    std::fprintf(out, "%sivpf-fw: cycle %llu: recovery requested by the operator (from %s): re-enabling\n",
                 prio(Priority::kNotice), static_cast<unsigned long long>(e.cycle), to_string(e.state_before));
    char status[96];
    std::snprintf(status, sizeof status, "STATUS=recovering from %s", to_string(e.state_before));
    service.send(status);
    return;
  }
  if (e.late_list) {
    std::fprintf(out,
                 "%sivpf-fw: cycle %llu (t=%.3f s): warning: obstacle list %.0f ms old > bound %.0f ms: sensor.latency_s "
                 "or sensor.rate_hz too optimistic (%u late lists so far; its tracks are held, stale, until a newer "
                 "one)\n",
                 prio(Priority::kWarning), static_cast<unsigned long long>(e.cycle),
                 static_cast<double>(e.t_us) * 1e-6 - t0_s, static_cast<double>(e.detail) * 1e-3,
                 static_cast<double>(e.bound_us) * 1e-3, e.count);
    return;
  }
  const int qs = quick_stop_delay_cycles;
  char joint[32] = "";
  if (e.joint >= 0) std::snprintf(joint, sizeof joint, ", joint %d", e.joint + 1);
  if (e.state_before == cycle::State::kStartup && cycle::refuses_start(e.cause)) {
    // A refused start: nothing to recover in this process, which ends (exit 1).
    std::fprintf(out, "%sivpf-fw: cycle %llu (t=%.3f s): START REFUSED: %s%s, detail 0x%X; drives to quick stop, exit 1\n",
                 prio(Priority::kErr), static_cast<unsigned long long>(e.cycle), static_cast<double>(e.t_us) * 1e-6 - t0_s,
                 to_string(e.cause), joint, e.detail);
    char status[160];
    std::snprintf(status, sizeof status, "STATUS=start refused: %s%s, detail 0x%X", to_string(e.cause), joint, e.detail);
    service.send(status);
    return;
  }
  std::fprintf(out,
               "%sivpf-fw: cycle %llu (t=%.3f s): STOP: %s%s, detail 0x%X; zero velocity now, quick stop in %d "
               "cycles (%.1f ms); recover with `recover` on stdin, SIGUSR1 (systemctl kill -s USR1 --kill-whom=main "
               "ivpf-fw) or a restart\n",
               prio(Priority::kErr), static_cast<unsigned long long>(e.cycle), static_cast<double>(e.t_us) * 1e-6 - t0_s,
               to_string(e.cause), joint, e.detail, qs, static_cast<double>(qs) * static_cast<double>(period_us) * 1e-3);
  char status[160];
  std::snprintf(status, sizeof status, "STATUS=STOPPED: %s%s, detail 0x%X (latched; SIGUSR1 recovers)", to_string(e.cause),
                joint, e.detail);
  service.send(status);
}

void print_counters(std::FILE* out, const ControlCycle& cc, std::uint64_t telemetry_dropped) {
  const CycleCounters& k = cc.counters();
  std::fprintf(out,
               "ivpf-fw: exit: state %s, last fault: %s\n"
               "ivpf-fw:   cycles %llu (running %llu), overruns %llu (longest gap %.2f ms), obstacle lists %llu, "
               "stale-track cycles %llu, envelope-limited cycles %llu (min scale %.3f), faults %u, recoveries %u, "
               "telemetry dropped %llu\n",
               to_string(cc.state()), to_string(cc.cause()), static_cast<unsigned long long>(k.cycles),
               static_cast<unsigned long long>(k.running_cycles), static_cast<unsigned long long>(k.overruns),
               static_cast<double>(k.max_gap_us) * 1e-3, static_cast<unsigned long long>(k.obstacle_lists),
               static_cast<unsigned long long>(k.stale_obstacle_cycles),
               static_cast<unsigned long long>(k.envelope_limited_cycles), k.min_envelope_scale, k.faults, k.recoveries,
               static_cast<unsigned long long>(telemetry_dropped));
  if (k.late_lists > 0) {
    std::fprintf(out, "ivpf-fw:   late obstacle lists %llu (older than the stale bound on arrival; the oldest %.1f ms)\n",
                 static_cast<unsigned long long>(k.late_lists), static_cast<double>(k.max_list_age_us) * 1e-3);
  }
}

void print_timing(std::FILE* out, const Timing& t) {
  const auto ll = [](std::int64_t v) { return static_cast<long long>(v); };
  std::fprintf(out,
               "ivpf-fw:   timing (us, running cycles): period mean %.1f min %lld max %lld; wake-up late p50 %lld p99 %lld "
               "max %lld; step p50 %lld p99 %lld max %lld; SYNC->last TPDO p50 %lld p99 %lld max %lld (%llu incomplete); "
               "SYNC->last RPDO p50 %lld p99 %lld max %lld\n",
               t.period.mean(), ll(t.period.min()), ll(t.period.max()), ll(t.wake_late.percentile(0.5)),
               ll(t.wake_late.percentile(0.99)), ll(t.wake_late.max()), ll(t.step.percentile(0.5)),
               ll(t.step.percentile(0.99)), ll(t.step.max()), ll(t.feedback.percentile(0.5)),
               ll(t.feedback.percentile(0.99)), ll(t.feedback.max()), static_cast<unsigned long long>(t.feedback_incomplete),
               ll(t.sync_to_command.percentile(0.5)), ll(t.sync_to_command.percentile(0.99)), ll(t.sync_to_command.max()));
}

bool write_summary(const std::string& path, const ControlCycle& cc, const Timing& t) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  const auto hist = [f](const char* name, const Histogram& h, bool comma) {
    std::fprintf(f, "\"%s\":{\"n\":%llu,\"mean\":%.1f,\"min\":%lld,\"p50\":%lld,\"p99\":%lld,\"max\":%lld}%s", name,
                 static_cast<unsigned long long>(h.count()), h.mean(), static_cast<long long>(h.min()),
                 static_cast<long long>(h.percentile(0.5)), static_cast<long long>(h.percentile(0.99)),
                 static_cast<long long>(h.max()), comma ? "," : "");
  };
  const CycleCounters& k = cc.counters();
  std::fprintf(f,
               "{\"state\":\"%s\",\"fault\":\"%s\",\"cycles\":%llu,\"running_cycles\":%llu,\"overruns\":%llu,"
               "\"stale_track_cycles\":%llu,\"envelope_limited_cycles\":%llu,\"min_envelope_scale\":%.4f,"
               "\"faults\":%u,\"arrived\":%s,\"arrival_s\":%.4f,\"feedback_incomplete\":%llu,\"timing_us\":{",
               to_string(cc.state()), to_string(cc.cause()), static_cast<unsigned long long>(k.cycles),
               static_cast<unsigned long long>(k.running_cycles), static_cast<unsigned long long>(k.overruns),
               static_cast<unsigned long long>(k.stale_obstacle_cycles),
               static_cast<unsigned long long>(k.envelope_limited_cycles), k.min_envelope_scale, k.faults,
               cc.arrived() ? "true" : "false", cc.arrival_time_s(), static_cast<unsigned long long>(t.feedback_incomplete));
  hist("period", t.period, true);
  hist("wake_late", t.wake_late, true);
  hist("step", t.step, true);
  hist("sync_to_last_tpdo", t.feedback, true);
  hist("sync_to_last_rpdo", t.sync_to_command, false);
  std::fprintf(f, "}}\n");
  return std::fclose(f) == 0;
}

}  // namespace firmware::executive
