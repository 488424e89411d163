// ivpf-fw: the control program of the arm's onboard computer (docs/firmware.md).
//
//   ivpf-fw --can vcan0 [--rate 250] [--config FILE] [--target x,y,z[,qw,qx,qy,qz]] [--rt]
//           [--csv FILE] [--duration S] [--exit-on-arrival] [--summary FILE]
//
// Start-up brings the six drives to Operation enabled through the CiA 402 master and checks the
// feedback; then the cyclic executive: sleep to an absolute CLOCK_MONOTONIC deadline, SYNC,
// collect the drives' TPDOs and the obstacle frames until the in-cycle deadline, ControlCycle
// (watchdogs, IVPF step, separation monitor), RPDOs. Telemetry and logging run in a second
// thread off the hot path. Operator commands: stdin `recover`, `stop`, `quit`, or the signals
// SIGUSR1 (recover), SIGUSR2 (stop), SIGTERM/SIGINT (quit), taken by a thread of their own so
// that no handler ever interrupts the cycle. Under systemd (docs/deploy.md): READY=1 when the
// drives are enabled, WATCHDOG=1 from the cyclic executive, "<N>" priorities on the journal's
// lines. Exit codes: 0 done, 1 refused to start / I/O failure (the CAN interface missing), 2 usage
// or configuration error, 3 ended in a latched fault stop.
#include <getopt.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <thread>

#ifdef IVPF_HAVE_BUS_FILE
#include "can/bus_file.hpp"
#endif
#include "can/bus_load.hpp"
#include "can/netlink.hpp"
#include "can/socket_bus.hpp"
#include "firmware/config.hpp"
#include "firmware/control_cycle.hpp"
#include "firmware/service.hpp"
#include "ivpf/route.hpp"
#include "firmware/telemetry.hpp"
#include "firmware/version.hpp"

namespace {

using firmware::Priority;
using firmware::prio;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr int kExitFaultStop = 3;

std::atomic<int> g_quit{0};
std::atomic<int> g_recover{0};
std::atomic<int> g_stop{0};

void usage(std::FILE* f) {
  std::fputs(
      "usage: ivpf-fw --can IFACE [--rate HZ] [--config FILE] [--target x,y,z[,qw,qx,qy,qz]] [--rt]\n"
      "               [--csv FILE] [--duration S] [--exit-on-arrival] [--summary FILE]\n"
      "  --can IFACE        SocketCAN interface of the drives and the sensor (default vcan0)\n"
      "  --bus FILE         bus configuration (YAML, ros2_canopen bus.yml style, with EDS files;\n"
      "                     docs/can.md); default: can/bus/default.yml's values, built in\n"
      "  --rate HZ          control rate, 10..1000 (default 250)\n"
      "  --config FILE      YAML configuration (docs/firmware.md); flags override it\n"
      "  --target ...       end-effector target position (m) and optional unit quaternion\n"
      "  --rt               SCHED_FIFO, mlockall and a pre-faulted stack (warns when not permitted)\n"
      "  --csv FILE         per-cycle telemetry as CSV\n"
      "  --duration S       stop after S seconds of control\n"
      "  --exit-on-arrival  leave settle_s after the target is reached\n"
      "  --summary FILE     write the exit summary (counters, timing) as JSON\n"
      "  --version          print the version and exit\n"
      "operator commands: stdin recover | stop | quit, or signals SIGUSR1 (recover), SIGUSR2 (stop),\n"
      "                   SIGTERM or SIGINT (quit)\n",
      f);
}

// Timing statistics without heap: a histogram with 1 us bins up to 50 ms.
class Histogram {
 public:
  static constexpr int kBins = 50000;
  void add(std::int64_t us) noexcept {
    const std::int64_t b = us < 0 ? 0 : (us >= kBins ? kBins - 1 : us);
    ++bins_[static_cast<std::size_t>(b)];
    ++n_;
    sum_ += static_cast<double>(us);
    max_ = std::max(max_, us);
    min_ = std::min(min_, us);
  }
  [[nodiscard]] std::int64_t percentile(double p) const noexcept {
    if (n_ == 0) return 0;
    const auto target = static_cast<std::uint64_t>(p * static_cast<double>(n_));
    std::uint64_t acc = 0;
    for (int i = 0; i < kBins; ++i) {
      acc += bins_[static_cast<std::size_t>(i)];
      if (acc > target) return i;
    }
    return kBins - 1;
  }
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

struct Timing {
  Histogram period;          // start-to-start of consecutive cycles
  Histogram wake_late;       // wake-up minus deadline
  Histogram step;            // ControlCycle::cycle
  Histogram feedback;        // SYNC to the last TPDO
  Histogram sync_to_command; // SYNC to the last RPDO
  std::uint64_t feedback_incomplete = 0;
};

void prefault_stack() {
  constexpr std::size_t kBytes = std::size_t{512} * 1024;
  volatile unsigned char buf[kBytes];
  for (std::size_t i = 0; i < kBytes; i += 4096) buf[i] = 0;
  asm volatile("" : : "r"(buf) : "memory");
}

void go_realtime(int priority) {
  sched_param sp{};
  sp.sched_priority = priority;
  const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (e != 0) {
    char why[128];
    std::fprintf(stderr, "%sivpf-fw: warning: --rt: SCHED_FIFO %d not permitted (%s); normal scheduling\n",
                 prio(Priority::kWarning), priority,
                 strerror_r(e, why, sizeof why));
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    char why[128];
    std::fprintf(stderr, "%sivpf-fw: warning: --rt: mlockall failed (%s); pages may fault in the cycle\n",
                 prio(Priority::kWarning), strerror_r(errno, why, sizeof why));
  }
  prefault_stack();
  if (e == 0) std::fprintf(stderr, "ivpf-fw: --rt: SCHED_FIFO priority %d, memory locked, stack pre-faulted\n", priority);
}

void print_event(const firmware::FaultEvent& e, double t0_s, double scale, std::uint64_t period_us, int qs_delay,
                 firmware::Notifier& notifier) {
  if (e.recovery) {
    std::fprintf(stderr, "%sivpf-fw: cycle %llu: recovery requested by the operator (from %s): re-enabling\n",
                 prio(Priority::kNotice), static_cast<unsigned long long>(e.cycle), firmware::to_string(e.state_before));
    char status[96];
    std::snprintf(status, sizeof status, "STATUS=recovering from %s", firmware::to_string(e.state_before));
    notifier.send(status);
    return;
  }
  char joint[32] = "";
  if (e.joint >= 0) std::snprintf(joint, sizeof joint, ", joint %d", e.joint + 1);
  std::fprintf(stderr,
               "%sivpf-fw: cycle %llu (t=%.3f s): STOP: %s%s, detail 0x%X; zero velocity now, quick stop in %d "
               "cycles (%.1f ms); recover with `recover` on stdin, SIGUSR1 (systemctl kill -s USR1 --kill-whom=main "
               "ivpf-fw) or a restart\n",
               prio(Priority::kErr), static_cast<unsigned long long>(e.cycle), (static_cast<double>(e.t_us) * 1e-6 - t0_s) / scale,
               firmware::to_string(e.cause), joint, e.detail, qs_delay,
               static_cast<double>(qs_delay) * static_cast<double>(period_us) * 1e-3);
  char status[160];
  std::snprintf(status, sizeof status, "STATUS=STOPPED: %s%s, detail 0x%X (latched; SIGUSR1 recovers)",
                firmware::to_string(e.cause), joint, e.detail);
  notifier.send(status);
}

// The operator's signals, taken synchronously by one thread (they are blocked in every other).
void signal_commands(sigset_t set) {
  for (;;) {
    siginfo_t info{};
    const int sig = sigwaitinfo(&set, &info);
    if (sig == SIGUSR1) {
      g_recover = 1;
    } else if (sig == SIGUSR2) {
      g_stop = 1;
    } else if (sig == SIGTERM || sig == SIGINT) {
      g_quit = 1;
      return;
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Operator signals: blocked first, before any thread exists, so every thread inherits the mask and
  // only signal_commands() takes them (sigwaitinfo), once the cycle is about to start; one sent
  // during start-up waits for it (SIGUSR1's default action would otherwise end the process).
  sigset_t operator_signals;
  sigemptyset(&operator_signals);
  for (const int sig : {SIGINT, SIGTERM, SIGUSR1, SIGUSR2}) sigaddset(&operator_signals, sig);
  pthread_sigmask(SIG_BLOCK, &operator_signals, nullptr);
  // Under systemd stderr is a journal stream: lines carry "<N>" priorities (journald reads them).
  firmware::set_journal_prefixes(firmware::journal_stream(std::getenv("JOURNAL_STREAM"), STDERR_FILENO));  // NOLINT(concurrency-mt-unsafe): before any thread starts
  firmware::Config cfg;
  std::string config_path, target_text, csv_path, summary_path;
  double rate = -1.0, duration = -1.0;
  bool rt = false, exit_on_arrival = false, rate_given = false;
  std::string can_if, bus_path;
  static const option opts[] = {
      {"can", required_argument, nullptr, 'c'},      {"rate", required_argument, nullptr, 'r'},
      {"config", required_argument, nullptr, 'f'},   {"target", required_argument, nullptr, 't'},
      {"rt", no_argument, nullptr, 'R'},             {"csv", required_argument, nullptr, 'o'},
      {"duration", required_argument, nullptr, 'd'}, {"exit-on-arrival", no_argument, nullptr, 'a'},
      {"summary", required_argument, nullptr, 's'},  {"help", no_argument, nullptr, 'h'},
      {"bus", required_argument, nullptr, 'b'},      {"version", no_argument, nullptr, 'V'},
      {nullptr, 0, nullptr, 0}};
  opterr = 0;
  for (;;) {
    // NOLINTNEXTLINE(concurrency-mt-unsafe): the command line is parsed before any thread starts.
    const int c = getopt_long(argc, argv, "", opts, nullptr);
    if (c == -1) break;
    auto number = [&](const char* name, double& out) {
      char* end = nullptr;
      out = std::strtod(optarg, &end);
      if (end == optarg || *end != '\0') {
        std::fprintf(stderr, "%sivpf-fw: error: %s: '%s' is not a number\n", prio(Priority::kErr), name, optarg);
        std::exit(kExitUsage);  // NOLINT(concurrency-mt-unsafe): before any thread starts
      }
    };
    switch (c) {
      case 'c': can_if = optarg; break;
      case 'b': bus_path = optarg; break;
      case 'r': number("--rate", rate); rate_given = true; break;
      case 'f': config_path = optarg; break;
      case 't': target_text = optarg; break;
      case 'R': rt = true; break;
      case 'o': csv_path = optarg; break;
      case 'd': number("--duration", duration); break;
      case 'a': exit_on_arrival = true; break;
      case 's': summary_path = optarg; break;
      case 'h': usage(stdout); return kExitOk;
      case 'V': std::printf("ivpf-fw %s\n", IVPF_VERSION); return kExitOk;
      default:
        std::fprintf(stderr, "%sivpf-fw: error: unknown or incomplete option '%s'\n", prio(Priority::kErr), argv[optind - 1]);
        usage(stderr);
        return kExitUsage;
    }
  }
  if (optind < argc) {
    std::fprintf(stderr, "%sivpf-fw: error: unexpected argument '%s'\n", prio(Priority::kErr), argv[optind]);
    return kExitUsage;
  }
  std::string err;
  if (!config_path.empty() && !firmware::load_config(config_path, cfg, err)) {
    std::fprintf(stderr, "%sivpf-fw: error: %s\n", prio(Priority::kErr), err.c_str());
    return kExitUsage;
  }
  if (!can_if.empty()) cfg.can = can_if;
  if (rate_given) cfg.rate_hz = rate;
  if (rt) cfg.rt = true;
  if (!csv_path.empty()) cfg.telemetry.csv_path = csv_path;
  if (duration != -1.0) cfg.duration_s = duration;
  if (exit_on_arrival) cfg.exit_on_arrival = true;
  if (!target_text.empty()) {
    if (!firmware::parse_target(target_text, cfg.target, err)) {
      std::fprintf(stderr, "%sivpf-fw: error: %s\n", prio(Priority::kErr), err.c_str());
      return kExitUsage;
    }
    cfg.has_target = true;
  }
  if (const char* bad = firmware::validate(cfg)) {
    std::fprintf(stderr, "%sivpf-fw: error: %s\n", prio(Priority::kErr), bad);
    return kExitUsage;
  }

  // --- start-up: everything allocated here, nothing after -------------------------------------
  // Wall-clock period; the drives integrate the nominal period per SYNC (time_scale, Config).
  const auto period_us = static_cast<std::uint64_t>(std::llround(1e6 * cfg.time_scale / cfg.rate_hz));
  const auto nominal_us = static_cast<std::uint32_t>(std::llround(1e6 / cfg.rate_hz));
  can::BusConfig bus_cfg = can::default_bus_config();
  std::uint32_t bitrate = can::load::kDefaultBitrate;  // bit/s; master.bitrate of the bus file
  can::load::SensorTraffic sensor_traffic{};
  const std::string bus_name = bus_path.empty() ? std::string{"built-in bus configuration"} : bus_path;
  kinematics::Model robot = kinematics::j2n6s200(cfg.hand);
  if (!bus_path.empty()) {
#ifdef IVPF_HAVE_BUS_FILE
    can::BusFile bus_file;
    if (!can::load_bus_file(bus_path, bus_file, err)) {
      std::fprintf(stderr, "%sivpf-fw: error: %s\n", prio(Priority::kErr), err.c_str());
      return kExitUsage;
    }
    if (bus_file.bus.cycle_us != nominal_us) {
      std::fprintf(stderr, "%sivpf-fw: error: %s: master.sync_period is %u us but the control rate gives %u us\n", prio(Priority::kErr),
                   bus_path.c_str(), bus_file.bus.cycle_us, nominal_us);
      return kExitUsage;
    }
    bus_cfg = bus_file.bus;
    bitrate = bus_file.bitrate;
    sensor_traffic = bus_file.sensor;
    // The bus file's joint limits over the J2N6S200 table, before the controller model is made.
    std::array<firmware::JointLimitOverride, kinematics::kDof> limits{};
    for (std::size_t j = 0; j < limits.size(); ++j) {
      const can::DriveLimits& l = bus_file.limits[j];
      limits[j] = {l.has_max_speed, l.max_speed, l.has_position, l.lower, l.upper};
    }
    if (!firmware::apply_joint_limits(limits, robot, err)) {
      std::fprintf(stderr, "%sivpf-fw: error: %s: %s\n", prio(Priority::kErr), bus_path.c_str(), err.c_str());
      return kExitUsage;
    }
    std::fprintf(stderr, "ivpf-fw: bus %s: master 0x%02X, nodes %u %u %u %u %u %u, EDS checked\n", bus_path.c_str(),
                 bus_cfg.master_node, bus_cfg.drives[0].node, bus_cfg.drives[1].node, bus_cfg.drives[2].node,
                 bus_cfg.drives[3].node, bus_cfg.drives[4].node, bus_cfg.drives[5].node);
#else
    std::fprintf(stderr, "%sivpf-fw: error: --bus: built without the bus file reader (yaml-cpp and inih)\n", prio(Priority::kErr));
    return kExitUsage;
#endif
  }
  auto model = std::make_unique<ivpf::Model>();
  const char* merr = nullptr;
  if (!ivpf::make_model(robot, cfg.params, *model, &merr)) {
    std::fprintf(stderr, "%sivpf-fw: error: controller parameters: %s\n", prio(Priority::kErr), merr != nullptr ? merr : "?");
    return kExitUsage;
  }
  bus_cfg.cycle_us = nominal_us;
  for (auto& d : bus_cfg.drives) {
    d.cycle_us = nominal_us;
    d.feedback_timeout_us = static_cast<std::uint32_t>(static_cast<double>(d.feedback_timeout_us) * cfg.time_scale);
    // A scaled run's cycles are time_scale times longer in wall time: so may be the gaps between
    // the master's heartbeats, which the drives watch in wall time.
    d.consumer_heartbeat_ms = static_cast<std::uint16_t>(std::min(65535.0, d.consumer_heartbeat_ms * cfg.time_scale));
    d.heartbeat_timeout_us = static_cast<std::uint32_t>(static_cast<double>(d.heartbeat_timeout_us) * cfg.time_scale);
  }
  {
    // The busiest single cycle (every heartbeat in it, the sensor's share) at the bus's bit rate.
    const can::load::CycleLoad l = can::load::worst_cycle(bus_cfg, bitrate, sensor_traffic);
    std::fprintf(stderr,
                 "ivpf-fw: bus load at %u bit/s: worst cycle %.0f us of %u us (%.0f us nominal): 6 RPDO1 + SYNC + 6 TPDO1 "
                 "%u bits, %d heartbeats %u bits, %d sensor frames %u bits (worst-case stuffing; a whole sensor list "
                 "at once: %u bits)\n",
                 bitrate, l.worst_us, l.cycle_us, l.nominal_us, l.control.worst, l.heartbeat_frames, l.heartbeats.worst,
                 l.sensor_frames, l.sensor.worst, l.sensor_burst.worst);
    if (!l.fits()) {
      std::fprintf(stderr,
                   "%sivpf-fw: error: bus overload: %s: the worst cycle needs %.0f us at %u bit/s (master.bitrate), more "
                   "than the %u us cycle: raise the bit rate, lower the control rate, or move the sensor to another "
                   "interface (master.sensor_rate: 0); every heartbeat counts in one cycle, as staggered times still "
                   "meet\n",
                   prio(Priority::kErr), bus_name.c_str(), l.worst_us, bitrate, l.cycle_us);
      return kExitUsage;
    }
  }
  if (cfg.time_scale != 1.0) {
    std::fprintf(stderr, "ivpf-fw: time_scale %.1f: cycles every %.1f ms of wall time (simulation only)\n",
                 cfg.time_scale, static_cast<double>(period_us) * 1e-3);
  }
  // The service manager: READY/STATUS/WATCHDOG to $NOTIFY_SOCKET (nothing when not under systemd).
  firmware::Notifier notifier;
  // NOLINTBEGIN(concurrency-mt-unsafe): getenv before any thread starts
  if (!notifier.open(std::getenv("NOTIFY_SOCKET"))) {
    std::fprintf(stderr, "%sivpf-fw: warning: %s; no notifications to the service manager\n", prio(Priority::kWarning),
                 notifier.error());
  }
  firmware::WatchdogSchedule watchdog{
      firmware::watchdog_interval_us(std::getenv("WATCHDOG_USEC"), std::getenv("WATCHDOG_PID"), static_cast<long>(getpid()))};
  // NOLINTEND(concurrency-mt-unsafe)
  if (watchdog.enabled()) {
    std::fprintf(stderr, "ivpf-fw: service watchdog: WATCHDOG=1 every %.3f s from the cycle\n",
                 static_cast<double>(watchdog.every_us()) * 1e-6);
  }
  {
    char why[256];
    if (!firmware::check_can_interface(cfg.can.c_str(), why, sizeof why)) {
      std::fprintf(stderr, "%sivpf-fw: error: %s\n", prio(Priority::kErr), why);
      char status[300];
      std::snprintf(status, sizeof status, "STATUS=error: %s", why);
      notifier.send(status);
      return kExitFailure;
    }
    // The interface's bit rate (rtnetlink) against the bus configuration's; vcan has none.
    can::netlink::LinkInfo link;
    if (!can::netlink::read_link(cfg.can.c_str(), link, why, sizeof why)) {
      std::fprintf(stderr, "%sivpf-fw: warning: %s: bit rate not checked: %s\n", prio(Priority::kWarning), cfg.can.c_str(), why);
    } else {
      const can::netlink::BitrateCheck c = can::netlink::check_bitrate(cfg.can.c_str(), link, bitrate, why, sizeof why);
      if (c == can::netlink::BitrateCheck::kMismatch) {
        std::fprintf(stderr, "%sivpf-fw: error: %s (%s: master.bitrate)\n", prio(Priority::kErr), why, bus_name.c_str());
        char status[300];
        std::snprintf(status, sizeof status, "STATUS=error: %s", why);
        notifier.send(status);
        return kExitFailure;
      }
      std::fprintf(stderr, "ivpf-fw: %s\n", why);
    }
  }
  // The one SocketCAN binding of the master (can::SocketBus), driven through its phases below.
  const hal::SteadyClock clock;
  auto socket = std::make_unique<can::Socket>();
  auto master = std::make_unique<can::BusMaster>(bus_cfg);
  if (!socket->open(cfg.can.c_str(), can::master_socket_options())) {
    std::fprintf(stderr, "%sivpf-fw: error: %s: %s\n", prio(Priority::kErr), cfg.can.c_str(), socket->error());
    return kExitFailure;
  }
  auto port = std::make_unique<can::SocketBus>(*socket, *master, clock);
  const auto monotonic_us = [&clock]() { return clock.now_us(); };
  const auto health = [&master]() {
    firmware::BusHealth h;
    h.bus_off = master->bus_status().bus_off;
    h.error_passive = master->bus_status().error_passive;
    return h;
  };
  std::FILE* csv = nullptr;
  if (!cfg.telemetry.csv_path.empty()) {
    csv = std::fopen(cfg.telemetry.csv_path.c_str(), "w");
    if (csv == nullptr) {
      std::fprintf(stderr, "%sivpf-fw: error: cannot write %s\n", prio(Priority::kErr), cfg.telemetry.csv_path.c_str());
      return kExitUsage;
    }
    firmware::write_csv_header(csv);
  }
  auto cc = std::make_unique<firmware::ControlCycle>(cfg, *model, port->master(), port->master());
  auto ring = std::make_unique<firmware::TelemetryRing>();
  auto timing = std::make_unique<Timing>();
  std::signal(SIGPIPE, SIG_IGN);
  std::thread(signal_commands, operator_signals).detach();

  // Telemetry and logging: off the hot path.
  std::atomic<bool> telemetry_run{true};
  std::atomic<std::uint64_t> t0_us{0};
  const int every = cfg.telemetry.every;
  const int qs_delay = cfg.watchdog.quick_stop_delay_cycles;
  const double scale = cfg.time_scale;
  std::thread telemetry([&]() {
    firmware::CycleRecord r;
    firmware::FaultEvent e;
    for (;;) {
      const bool last = !telemetry_run.load();
      while (cc->pop_event(e)) {
        print_event(e, static_cast<double>(t0_us.load()) * 1e-6, scale, period_us, qs_delay, notifier);
      }
      while (ring->pop(r)) {
        if (csv != nullptr && r.cycle % static_cast<std::uint64_t>(every) == 0) firmware::write_csv_record(csv, r);
      }
      if (last) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  // The way round a stall (docs/route.md): plans off the hot path, at normal priority.
  std::atomic<bool> planner_run{true};
  std::thread planner([&]() {
    auto rp = std::make_unique<ivpf::RoutePlanner>();
    auto req = std::make_unique<ivpf::PlanRequest>();
    auto route = std::make_unique<ivpf::Route>();
    while (planner_run.load()) {
      if (!cc->pop_plan_request(*req)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      const auto t_plan = std::chrono::steady_clock::now();
      const ivpf::PlanStats ps = rp->plan(cfg.route, *model, *req, 1U, *route);
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_plan).count();
      if (!cc->deliver_route(*route)) std::fprintf(stderr, "ivpf-fw: route %u: answer dropped (queue full)\n", req->id);
      if (ps.status == ivpf::RouteStatus::kFound) {
        std::fprintf(stderr, "ivpf-fw: stall %u: route of %d waypoints (%.2f rad) in %.1f ms, %d samples\n", req->id,
                     route->count, ps.length, ms, ps.samples);
      } else {
        std::fprintf(stderr, "ivpf-fw: stall %u: no route: %s (%.1f ms, %d samples, %d goals)\n", req->id,
                     ivpf::to_string(ps.status), ms, ps.samples, ps.goals);
      }
    }
  });
  // Operator commands on stdin.
  std::thread operator_input([]() {
    char line[64];
    while (g_quit.load() == 0 && std::fgets(line, sizeof line, stdin) != nullptr) {
      if (std::strncmp(line, "recover", 7) == 0) g_recover = 1;
      else if (std::strncmp(line, "stop", 4) == 0) g_stop = 1;
      else if (std::strncmp(line, "quit", 4) == 0) g_quit = 1;
      else std::fprintf(stderr, "%sivpf-fw: unknown command (recover | stop | quit)\n", prio(Priority::kWarning));
    }
  });
  operator_input.detach();
  if (cfg.rt) go_realtime(cfg.rt_priority);

  std::fprintf(stderr, "ivpf-fw: %s at %.0f Hz, target (%.3f, %.3f, %.3f)%s; bringing up drives 1-6\n", cfg.can.c_str(),
               cfg.rate_hz, cfg.target.position.x(), cfg.target.position.y(), cfg.target.position.z(),
               cfg.target.has_orientation ? " with orientation" : "");
  {
    char status[64];
    std::snprintf(status, sizeof status, "STATUS=bringing up drives 1-6 on %s", cfg.can.c_str());
    notifier.send(status);
  }
  std::uint64_t now = monotonic_us();
  master->start(now);
  cc->start(now);

  // --- the cyclic executive ------------------------------------------------------------------
  timespec deadline{};
  clock_gettime(CLOCK_MONOTONIC, &deadline);
  const auto collect_us = static_cast<std::uint64_t>(cfg.collect_fraction * static_cast<double>(period_us));
  std::uint64_t prev_wake = 0;
  std::uint64_t arrived_at = 0;
  int exit_code = kExitOk;
  firmware::State announced = firmware::State::kStartup;
  bool ready_sent = false;
  for (;;) {
    deadline.tv_nsec += static_cast<long>(period_us * 1000U);
    while (deadline.tv_nsec >= 1000000000L) {
      deadline.tv_nsec -= 1000000000L;
      ++deadline.tv_sec;
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    }
    const std::uint64_t due = static_cast<std::uint64_t>(deadline.tv_sec) * 1000000U +
                              static_cast<std::uint64_t>(deadline.tv_nsec) / 1000U;
    const std::uint64_t wake = monotonic_us();
    port->drain(wake);
    const bool synced = port->send_sync(wake);
    const std::uint64_t t_sync = monotonic_us();
    bool complete = true;
    std::uint64_t t_fb = t_sync;
    if (synced) {
      complete = port->collect(due + collect_us);
      t_fb = port->last_feedback_us();
    } else {
      port->drain(t_sync);
    }
    if (g_recover.exchange(0) != 0 && !cc->request_recovery(t_sync)) {
      std::fprintf(stderr, "ivpf-fw: recover: nothing to recover from (state %s)\n", firmware::to_string(cc->state()));
    }
    if (g_stop.exchange(0) != 0) cc->operator_stop(t_sync);
    const std::uint64_t t_step0 = monotonic_us();
    firmware::CycleRecord rec = cc->cycle(t_sync, health());
    const std::uint64_t t_step1 = monotonic_us();
    port->send_commands(t_step1);
    const std::uint64_t t_cmd = monotonic_us();

    rec.wake_late_us = static_cast<std::int32_t>(static_cast<std::int64_t>(wake) - static_cast<std::int64_t>(due));
    rec.feedback_us = complete ? static_cast<std::int32_t>(t_fb > t_sync ? t_fb - t_sync : 0) : -1;
    rec.step_us = static_cast<std::int32_t>(t_step1 - t_step0);
    rec.sync_to_command_us = static_cast<std::int32_t>(t_cmd - t_sync);
    if (cc->state() == firmware::State::kRunning) {
      if (t0_us.load() == 0) t0_us = t_sync;
      if (prev_wake != 0) timing->period.add(static_cast<std::int64_t>(wake - prev_wake));
      timing->wake_late.add(rec.wake_late_us);
      timing->step.add(rec.step_us);
      timing->sync_to_command.add(rec.sync_to_command_us);
      if (complete) timing->feedback.add(rec.feedback_us);
      else ++timing->feedback_incomplete;
      prev_wake = wake;
    } else {
      prev_wake = 0;
    }
    ring->push(rec);
    // The service watchdog: one non-blocking datagram every half interval, from the cycle itself,
    // so a stuck executive (not a stuck logger) is what systemd kills and restarts.
    if (watchdog.due(t_cmd)) notifier.send("WATCHDOG=1", 10);

    const firmware::State st = cc->state();
    if (st != announced) {
      if (st == firmware::State::kRunning) {
        std::fprintf(stderr, "%sivpf-fw: running: six drives in Operation enabled, feedback inside the limits, %d obstacle tracks\n",
                     prio(Priority::kNotice), static_cast<int>(cc->record().obstacles));
        // Once (the first time): the service is up. After a recovery only the status changes.
        notifier.send(ready_sent ? "STATUS=running" : "READY=1\nSTATUS=running");
        ready_sent = true;
      }
      announced = st;
    }
    if (st == firmware::State::kStartFailed) {
      std::fprintf(stderr, "%sivpf-fw: refusing to start: %s (joint %d, detail 0x%X)\n", prio(Priority::kErr),
                   firmware::to_string(cc->cause()),
                   cc->last_fault().joint + 1, cc->last_fault().detail);
      for (int j = 0; j < hal::kJoints; ++j) {
        const can::Cia402Drive& d = port->master().drive(j);
        if (d.phase() == can::DrivePhase::kFailed) {
          char why[200];
          can::format(d.bring_up_error(), why, sizeof why);
          std::fprintf(stderr, "%sivpf-fw:   drive %d: bring-up failed: %s\n", prio(Priority::kErr), j + 1, why);
        } else if (d.phase() != can::DrivePhase::kRunning || d.link_fault() != can::LinkFault::kNone) {
          std::fprintf(stderr, "%sivpf-fw:   drive %d: phase %s, link: %s\n", prio(Priority::kErr), j + 1,
                       can::to_string(d.phase()),
                       hal::to_string(d.link_fault()));
        }
      }
      exit_code = kExitFailure;
      break;
    }
    if (master->any_failed() && st == firmware::State::kStartup) {
      cc->operator_stop(t_sync);
    }
    if (g_quit.load() != 0) break;
    if (cfg.duration_s > 0.0 && cc->control_time_s() >= cfg.duration_s) break;
    if (st == firmware::State::kStartup && cfg.duration_s > 0.0 &&
        static_cast<double>(t_sync - now) * 1e-6 > cfg.duration_s * cfg.time_scale + 60.0) break;
    if (cfg.exit_on_arrival && cc->arrived()) {
      if (arrived_at == 0) arrived_at = t_sync;
      if (static_cast<double>(t_sync - arrived_at) * 1e-6 >= cfg.settle_s * cfg.time_scale) break;
    }
    if (cfg.exit_on_arrival && st == firmware::State::kStopped && cfg.duration_s > 0.0 &&
        static_cast<double>(t_sync - cc->last_fault().t_us) * 1e-6 > 0.5 * cfg.time_scale) {
      break;  // unattended run (e2e): a latched stop ends it after half a second
    }
  }
  notifier.send("STOPPING=1\nSTATUS=leaving: drives to quick stop");
  // Leave the drives standing: zero velocity, quick stop.
  port->master().request(hal::DriveRequest::kQuickStop, -1);
  hal::JointCommand zero{};
  port->master().write(zero);
  port->send_commands(monotonic_us());
  telemetry_run = false;
  telemetry.join();
  planner_run = false;
  planner.join();
  if (csv != nullptr) std::fclose(csv);
  if (cc->state() == firmware::State::kStopped || cc->state() == firmware::State::kStopping) exit_code = kExitFaultStop;

  // --- counters ------------------------------------------------------------------------------
  const firmware::CycleCounters& k = cc->counters();
  const can::SocketCounters& sc = port->socket_counters();
  std::fprintf(stderr,
               "ivpf-fw: exit: state %s, last fault: %s\n"
               "ivpf-fw:   cycles %llu (running %llu), overruns %llu (longest gap %.2f ms), obstacle lists %llu, "
               "stale-track cycles %llu, envelope-limited cycles %llu (min scale %.3f), faults %u, recoveries %u, "
               "telemetry dropped %llu\n"
               "ivpf-fw:   CAN: sent %llu, received %llu, error frames %llu, tx retries %llu, tx dropped %llu\n",
               firmware::to_string(cc->state()), firmware::to_string(cc->cause()),
               static_cast<unsigned long long>(k.cycles), static_cast<unsigned long long>(k.running_cycles),
               static_cast<unsigned long long>(k.overruns), static_cast<double>(k.max_gap_us) * 1e-3,
               static_cast<unsigned long long>(k.obstacle_lists), static_cast<unsigned long long>(k.stale_obstacle_cycles),
               static_cast<unsigned long long>(k.envelope_limited_cycles), k.min_envelope_scale, k.faults, k.recoveries,
               static_cast<unsigned long long>(ring->dropped()), static_cast<unsigned long long>(sc.sent),
               static_cast<unsigned long long>(sc.received), static_cast<unsigned long long>(sc.error_frames),
               static_cast<unsigned long long>(sc.retries), static_cast<unsigned long long>(sc.dropped_tx));
  for (int j = 0; j < hal::kJoints; ++j) {
    const can::DriveCounters& d = port->master().drive(j).counters();
    std::fprintf(stderr, "ivpf-fw:   drive %d: emcy %u, heartbeat timeouts %u, feedback timeouts %u, bad frames %u\n", j + 1,
                 d.emcy, d.heartbeat_timeouts, d.feedback_timeouts, d.bad_frames);
  }
  const Timing& t = *timing;
  std::fprintf(stderr,
               "ivpf-fw:   timing (us, running cycles): period mean %.1f min %lld max %lld; wake-up late p50 %lld p99 %lld "
               "max %lld; step p50 %lld p99 %lld max %lld; SYNC->last TPDO p50 %lld p99 %lld max %lld (%llu incomplete); "
               "SYNC->last RPDO p50 %lld p99 %lld max %lld\n",
               t.period.mean(), static_cast<long long>(t.period.min()), static_cast<long long>(t.period.max()),
               static_cast<long long>(t.wake_late.percentile(0.5)), static_cast<long long>(t.wake_late.percentile(0.99)),
               static_cast<long long>(t.wake_late.max()), static_cast<long long>(t.step.percentile(0.5)),
               static_cast<long long>(t.step.percentile(0.99)), static_cast<long long>(t.step.max()),
               static_cast<long long>(t.feedback.percentile(0.5)), static_cast<long long>(t.feedback.percentile(0.99)),
               static_cast<long long>(t.feedback.max()), static_cast<unsigned long long>(t.feedback_incomplete),
               static_cast<long long>(t.sync_to_command.percentile(0.5)),
               static_cast<long long>(t.sync_to_command.percentile(0.99)), static_cast<long long>(t.sync_to_command.max()));
  if (!summary_path.empty()) {
    if (std::FILE* f = std::fopen(summary_path.c_str(), "w")) {
      auto hist = [&](const char* name, const Histogram& h, bool comma) {
        std::fprintf(f, "\"%s\":{\"n\":%llu,\"mean\":%.1f,\"min\":%lld,\"p50\":%lld,\"p99\":%lld,\"max\":%lld}%s", name,
                     static_cast<unsigned long long>(h.count()), h.mean(), static_cast<long long>(h.min()),
                     static_cast<long long>(h.percentile(0.5)), static_cast<long long>(h.percentile(0.99)),
                     static_cast<long long>(h.max()), comma ? "," : "");
      };
      std::fprintf(f,
                   "{\"state\":\"%s\",\"fault\":\"%s\",\"cycles\":%llu,\"running_cycles\":%llu,\"overruns\":%llu,"
                   "\"stale_track_cycles\":%llu,\"envelope_limited_cycles\":%llu,\"min_envelope_scale\":%.4f,"
                   "\"faults\":%u,\"arrived\":%s,\"arrival_s\":%.4f,\"feedback_incomplete\":%llu,\"timing_us\":{",
                   firmware::to_string(cc->state()), firmware::to_string(cc->cause()),
                   static_cast<unsigned long long>(k.cycles), static_cast<unsigned long long>(k.running_cycles),
                   static_cast<unsigned long long>(k.overruns), static_cast<unsigned long long>(k.stale_obstacle_cycles),
                   static_cast<unsigned long long>(k.envelope_limited_cycles), k.min_envelope_scale, k.faults,
                   cc->arrived() ? "true" : "false", cc->arrival_time_s(),
                   static_cast<unsigned long long>(t.feedback_incomplete));
      hist("period", t.period, true);
      hist("wake_late", t.wake_late, true);
      hist("step", t.step, true);
      hist("sync_to_last_tpdo", t.feedback, true);
      hist("sync_to_last_rpdo", t.sync_to_command, false);
      std::fprintf(f, "}}\n");
      std::fclose(f);
    }
  }
  return exit_code;
}
