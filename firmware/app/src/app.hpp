#pragma once
// ivpf-fw's own parts (main.cpp wires them): the command line, the start-up that
// makes everything the run needs (allocated here, nothing after), the CAN binding of the
// executive's port, and the threads off the hot path. docs/firmware.md.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "can/master/master.hpp"
#include "can/linux/socket.hpp"
#include "can/linux/socket_bus.hpp"
#include "firmware/config/config_file.hpp"
#include "firmware/app/service.hpp"
#ifdef IVPF_HAVE_COMMAND_SOCKET
#include "firmware/command/server.hpp"
#endif
#include "firmware/cycle/config.hpp"
#include "firmware/cycle/control_cycle.hpp"
#include "firmware/executive/executive.hpp"
#include "firmware/executive/log.hpp"
#include "firmware/executive/report.hpp"
#include "firmware/executive/route_service.hpp"
#include "hal/clock.hpp"
#include "hal/base/result.hpp"
#include "ivpf/controller.hpp"

namespace firmware::app {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;  // refused to start, I/O failure (the CAN interface missing)
constexpr int kExitUsage = 2;    // usage or configuration error
constexpr int kGoOn = -1;        // not an exit: the next step runs

// Prints "ivpf-fw: error: <message>" and returns `exit_code`.
int fail(int exit_code, const hal::Error& e);

// The command line over the configuration file, validated.
struct Options {
  cycle::Config cfg;
  std::string bus_path;      // --bus: empty for the built-in configuration
  std::string summary_path;  // --summary
  bool check_bus = false;    // --check-bus: print every drive's plan and problems, then exit
};
// --check-bus: every drive's plan from its EDS (the bus file's, or the built-in configuration's
// against the shipped EDS) and every problem, on stdout; 0 when every drive is accepted, else 2.
int check_bus(const Options& o);
// kGoOn, or the exit status (--help, --version, a usage or configuration error).
int parse_command_line(int argc, char** argv, Options& out);

// The executive's port over the CiA 402 master on SocketCAN.
class CanPort final : public executive::CyclePort {
 public:
  explicit CanPort(can::socketcan::SocketBus& bus) noexcept : bus_{bus} {}
  void start(std::uint64_t now_us) noexcept override { bus_.master().start(now_us); }
  void drain(std::uint64_t now_us) noexcept override { bus_.drain(now_us); }
  bool send_sync(std::uint64_t now_us) noexcept override { return bus_.send_sync(now_us); }
  bool collect(std::uint64_t deadline_us) noexcept override { return bus_.collect(deadline_us); }
  [[nodiscard]] std::uint64_t last_feedback_us() const noexcept override { return bus_.last_feedback_us(); }
  void send_commands(std::uint64_t now_us) noexcept override { bus_.send_commands(now_us); }
  [[nodiscard]] cycle::BusHealth health() const noexcept override;
  [[nodiscard]] int failed_bring_up() const noexcept override;
  void leave(std::uint64_t now_us) noexcept override;
  void print_start_failure(std::FILE* out) const override;
  void print_counters(std::FILE* out) const override;
  void print_start_report(std::FILE* out) const override;

 private:
  can::socketcan::SocketBus& bus_;
};

// Everything the run uses, made by start_up(). Members in the order they are made.
struct Rig {
  hal::SteadyClock wall;
  std::unique_ptr<hal::ScaledClock> clock;  // the executive's: scene time (Config::time_scale)
  std::unique_ptr<ivpf::Model> model;
  Notifier notifier;
  std::unique_ptr<executive::WatchdogSchedule> watchdog;
  std::unique_ptr<can::socketcan::Socket> socket;
  std::unique_ptr<can::master::BusMaster> master;
  std::unique_ptr<can::socketcan::SocketBus> bus;
  std::unique_ptr<CanPort> port;
  std::unique_ptr<cycle::ControlCycle> cc;
  std::unique_ptr<cycle::TelemetryRing> ring;
  std::unique_ptr<executive::Timing> timing;
  std::FILE* csv = nullptr;
  Rig() = default;
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;
  Rig(Rig&&) = delete;
  Rig& operator=(Rig&&) = delete;
  ~Rig();
};
// The bus configuration, the controller model, the bus load, the service manager, the CAN
// interface and socket, the cycle. kGoOn, or the exit status after its error line.
int start_up(const Options& o, Rig& rig);
// When the executive leaves, from the configuration (scene seconds of rig.clock).
executive::ExitPolicy exit_policy(const cycle::Config& cfg, const hal::ScaledClock& clock);

// The operator's signals, blocked in the calling thread (and so in every thread made after it).
sigset_t block_operator_signals();
// SCHED_FIFO, mlockall and a pre-faulted stack; a warning for each step not permitted.
void go_realtime(int priority);

// The threads off the hot path: the operator's signals and stdin, telemetry and fault logging,
// the route planner. stop() joins the ones that end.
class Workers {
 public:
  Workers(Rig& rig, const cycle::Config& cfg, const executive::Executive& exec, executive::OperatorCommands& commands,
          sigset_t signals);
  Workers(const Workers&) = delete;
  Workers& operator=(const Workers&) = delete;
  Workers(Workers&&) = delete;
  Workers& operator=(Workers&&) = delete;
  ~Workers();
  void stop();

 private:
  std::atomic<bool> telemetry_run_{true};
  std::atomic<bool> planner_run_{true};
  std::thread telemetry_;
  std::thread planner_;
#ifdef IVPF_HAVE_COMMAND_SOCKET
  // The command socket (docs/operate.md): its own thread, at normal priority.
  std::unique_ptr<command::CommandServer> server_;
  std::atomic<bool> server_run_{true};
  std::thread server_thread_;
#endif
};

}  // namespace firmware::app
