#pragma once
// The command socket of ivpf-fw (docs/operate.md): a Unix stream socket, one JSON object per line
// each way, served by one thread of its own. Every goal is checked (ivpf/world/goal_check.hpp)
// against the cycle's newest status before it is handed to the cycle through its lock-free goal
// ring; stop and recover set the executive's operator flags (a stop always wins); events and
// telemetry go to subscribers through bounded buffers: a client that does not read loses
// messages (counted) and is no longer read from, never holding up the cycle or the others.
// Every command is logged with the client's uid (SO_PEERCRED).
#include <sys/types.h>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "firmware/command/protocol.hpp"
#include "firmware/cycle/control_cycle.hpp"
#include "firmware/executive/executive.hpp"
#include "hal/base/result.hpp"
#include "kinematics/model.hpp"

namespace firmware::command {

struct ServerOptions {
  std::string path = "/run/ivpf/ivpf-fw.sock";
  std::string group = "ivpf";        // the socket's group (mode 0660); empty or absent: left as is
  int max_clients = 8;
  std::size_t max_output = 64 * 1024;  // bytes queued to one client; beyond: messages dropped
};

struct ServerCounters {
  std::uint64_t accepted = 0;
  std::uint64_t refused = 0;           // beyond max_clients
  std::uint64_t commands = 0;          // requests read
  std::uint64_t errors = 0;            // error replies
  std::uint64_t goals_accepted = 0;
  std::uint64_t goals_rejected = 0;    // by the goal check
  std::uint64_t dropped_messages = 0;  // events and telemetry a slow client lost
  std::uint64_t dropped_clients = 0;   // connections closed by the server (line too long, errors)
};

class CommandServer {
 public:
  // The references must outlive the server; `log` may be null (nothing logged). `cell` (may be
  // null: none) is the configuration's: goals in its shapes, zones or under its plane are refused.
  CommandServer(cycle::ControlCycle& cc, executive::OperatorCommands& ops, const kinematics::Model& robot,
                std::FILE* log, const ivpf::world::Cell* cell = nullptr) noexcept;
  CommandServer(const CommandServer&) = delete;
  CommandServer& operator=(const CommandServer&) = delete;
  ~CommandServer();

  // Binds and listens (a stale socket file is replaced; a live one is an error), mode 0660,
  // the group when it exists.
  hal::Result<> open(const ServerOptions& o);
  // One round: the cycle's news (status, events) to subscribers, then up to timeout_ms waiting
  // for clients; `now_us` (a monotonic clock's) paces the telemetry.
  void poll_once(std::uint64_t now_us, int timeout_ms);
  // poll_once every 20 ms until `run` is false (the server thread), then finish().
  void run(const std::atomic<bool>& run);
  // The last round, after the cycle has ended: its news since the last poll (an arrival that ended
  // the run under exit_on_arrival, the last state change) to the subscribers, without waiting for
  // anyone. Without it a client waiting for that arrival (`ivpf-ctl queue --wait`) would see the
  // socket close instead.
  void finish(std::uint64_t now_us);

  [[nodiscard]] const ServerCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] int clients() const noexcept { return static_cast<int>(clients_.size()); }
  [[nodiscard]] const std::string& path() const noexcept { return options_.path; }

 private:
  struct Client;
  void accept_clients();
  void read_client(Client& c);
  void handle(Client& c, std::string_view line);
  void goals(Client& c, const Request& r);
  void send(Client& c, const std::string& line, bool droppable);
  void flush(Client& c);
  void broadcast_news(std::uint64_t now_us);
  void log_command(const Client& c, const Request& r, const char* detail);

  cycle::ControlCycle& cc_;
  executive::OperatorCommands& ops_;
  const kinematics::Model& robot_;
  const ivpf::world::Cell* cell_ = nullptr;
  std::FILE* log_;
  ServerOptions options_;
  int listen_fd_ = -1;
  std::vector<std::unique_ptr<Client>> clients_;
  ServerCounters counters_;
  cycle::CycleStatus status_{};
  bool have_status_ = false;
  std::uint8_t last_state_ = 0xFF;
  std::uint8_t last_cause_ = 0xFF;
  std::uint64_t t0_us_ = 0;       // the first running cycle's time (event times count from it)
  std::uint32_t next_goal_id_ = 1;
};

}  // namespace firmware::command
