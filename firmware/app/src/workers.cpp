// ivpf-fw's threads off the hot path, the operator's signals and --rt (app.hpp).
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "app.hpp"
#include "ivpf/route/route.hpp"

namespace firmware::app {
namespace {

using executive::Priority;
using executive::prio;

void prefault_stack() {
  constexpr std::size_t kBytes = std::size_t{512} * 1024;
  volatile unsigned char buf[kBytes];
  for (std::size_t i = 0; i < kBytes; i += 4096) buf[i] = 0;
  asm volatile("" : : "r"(buf) : "memory");
}

// The operator's signals, taken synchronously by one thread (they are blocked in every other).
void signal_commands(sigset_t set, executive::OperatorCommands& commands) {
  for (;;) {
    siginfo_t info{};
    const int sig = sigwaitinfo(&set, &info);
    if (sig == SIGUSR1) {
      commands.recover = 1;
    } else if (sig == SIGUSR2) {
      commands.stop = 1;
    } else if (sig == SIGTERM || sig == SIGINT) {
      commands.quit = 1;
      return;
    }
  }
}

// Operator commands on stdin, a line each. End of input (stdin /dev/null, a closed pipe) is no
// command: the reader ends and the signals remain.
void stdin_commands(executive::OperatorCommands& commands) {
  char line[64];
  while (commands.quit.load() == 0 && std::fgets(line, sizeof line, stdin) != nullptr) {
    if (std::strncmp(line, "recover", 7) == 0) commands.recover = 1;
    else if (std::strncmp(line, "stop", 4) == 0) commands.stop = 1;
    else if (std::strncmp(line, "quit", 4) == 0) commands.quit = 1;
    else std::fprintf(stderr, "%sivpf-fw: unknown command (recover | stop | quit)\n", prio(Priority::kWarning));
  }
}

}  // namespace

sigset_t block_operator_signals() {
  // Blocked first, before any thread exists, so every thread inherits the mask and only
  // signal_commands() takes them (sigwaitinfo), once the cycle is about to start; one sent
  // during start-up waits for it (SIGUSR1's default action would otherwise end the process).
  sigset_t set;
  sigemptyset(&set);
  for (const int sig : {SIGINT, SIGTERM, SIGUSR1, SIGUSR2}) sigaddset(&set, sig);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

void go_realtime(int priority) {
  sched_param sp{};
  sp.sched_priority = priority;
  const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (e != 0) {
    char why[128];
    std::fprintf(stderr, "%sivpf-fw: warning: --rt: SCHED_FIFO %d not permitted (%s); normal scheduling\n",
                 prio(Priority::kWarning), priority, strerror_r(e, why, sizeof why));
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    char why[128];
    std::fprintf(stderr, "%sivpf-fw: warning: --rt: mlockall failed (%s); pages may fault in the cycle\n",
                 prio(Priority::kWarning), strerror_r(errno, why, sizeof why));
  }
  prefault_stack();
  if (e == 0) std::fprintf(stderr, "ivpf-fw: --rt: SCHED_FIFO priority %d, memory locked, stack pre-faulted\n", priority);
}

Workers::Workers(Rig& rig, const cycle::Config& cfg, const executive::Executive& exec,
                 executive::OperatorCommands& commands, sigset_t signals) {
  std::signal(SIGPIPE, SIG_IGN);
  std::thread(signal_commands, signals, std::ref(commands)).detach();
  // Telemetry and logging.
  telemetry_ = std::thread([this, &rig, &cfg, &exec]() {
    const auto every = static_cast<std::uint64_t>(cfg.telemetry.every);
    const std::uint64_t period_us = executive::executive_timing(cfg).period_us;
    cycle::CycleRecord r;
    cycle::FaultEvent e;
    for (;;) {
      const bool last = !telemetry_run_.load();
      while (rig.cc->pop_event(e)) {
        executive::print_event(stderr, e, static_cast<double>(exec.t0_us()) * 1e-6, period_us,
                              cfg.watchdog.quick_stop_delay_cycles, rig.notifier);
      }
      while (rig.ring->pop(r)) {
        if (rig.csv != nullptr && r.cycle % every == 0) cycle::write_csv_record(rig.csv, r);
      }
      if (last) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  // The way round a stall (docs/route.md): plans off the hot path, at normal priority.
  planner_ = std::thread([this, &rig, &cfg]() {
    executive::RouteService service(cfg.route, *rig.model, 1U);
    service.make_planner();
    while (planner_run_.load()) {
      const auto t_plan = std::chrono::steady_clock::now();
      if (!service.plan_next(*rig.cc)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_plan).count();
      const ivpf::route::PlanStats& ps = service.stats();
      const unsigned id = service.request().id;
      if (!service.deliver(*rig.cc)) std::fprintf(stderr, "ivpf-fw: route %u: answer dropped (queue full)\n", id);
      if (ps.status == ivpf::route::RouteStatus::kFound) {
        std::fprintf(stderr, "ivpf-fw: stall %u: route of %d waypoints (%.2f rad) in %.1f ms, %d samples\n", id,
                     service.route().count, ps.length, ms, ps.samples);
      } else {
        std::fprintf(stderr, "ivpf-fw: stall %u: no route: %s (%.1f ms, %d samples, %d goals)\n", id,
                     ivpf::route::to_string(ps.status), ms, ps.samples, ps.goals);
      }
    }
  });
  std::thread(stdin_commands, std::ref(commands)).detach();
#ifdef IVPF_HAVE_COMMAND_SOCKET
  if (!cfg.command_socket.path.empty()) {
    server_ = std::make_unique<command::CommandServer>(*rig.cc, commands, rig.model->robot, stderr, &rig.model->cell);
    command::ServerOptions so;
    so.path = cfg.command_socket.path;
    so.group = cfg.command_socket.group;
    if (const hal::Result<> opened = server_->open(so); !opened) {
      std::fprintf(stderr, "%sivpf-fw: %s; running without it (stdin and signals only)\n", prio(Priority::kWarning),
                   opened.message().c_str());
      server_.reset();
    } else {
      std::fprintf(stderr, "ivpf-fw: command socket %s (protocol %d, docs/operate.md)\n", so.path.c_str(),
                   command::kProtocolVersion);
      server_thread_ = std::thread([this]() { server_->run(server_run_); });
    }
  }
#endif
}

void Workers::stop() {
#ifdef IVPF_HAVE_COMMAND_SOCKET
  server_run_ = false;
  if (server_thread_.joinable()) server_thread_.join();
  server_.reset();
#endif
  telemetry_run_ = false;
  if (telemetry_.joinable()) telemetry_.join();
  planner_run_ = false;
  if (planner_.joinable()) planner_.join();
}

Workers::~Workers() { stop(); }

}  // namespace firmware::app
