// The drive loop of `ivpf-sim drives` and `ivpf-sim e2e` (see drive_loop.hpp).
#include "sim/standins/drive_loop.hpp"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "can/linux/socket_bus.hpp"
#include "sim/standins/can_io.hpp"

namespace sim::standins {
namespace {

// stdin command: "fault NODE KIND" | "clear NODE" | "quit". Returns false on quit.
bool handle_command(const char* who, const char* line, DriveBank& bank, std::uint64_t now, can::co::FrameSink& out) {
  char verb[16] = {};
  char kind[32] = {};
  int node = -1;
  const int n = std::sscanf(line, "%15s %d %31s", verb, &node, kind);
  if (n >= 1 && std::strcmp(verb, "quit") == 0) return false;
  can::device::DriveFault f = can::device::DriveFault::kNone;
  if (n == 3 && std::strcmp(verb, "fault") == 0 && can::device::parse_fault(kind, f) && bank.inject(node, f, now, out)) {
    std::fprintf(stderr, "%s: node %d: fault %s\n", who, node, kind);
  } else if (n == 2 && std::strcmp(verb, "clear") == 0 && bank.inject(node, can::device::DriveFault::kNone, now, out)) {
    std::fprintf(stderr, "%s: node %d: fault cleared\n", who, node);
  } else {
    std::fprintf(stderr, "%s: unknown command '%s' (fault N KIND | clear N | quit)\n", who, line);
  }
  return true;
}

// Reads what stdin has; runs every complete line. False at end of file (stdin is then left alone).
bool read_commands(const char* who, std::string& pending, DriveBank& bank, std::uint64_t now, can::co::FrameSink& out) {
  char buf[256];
  const ssize_t n = ::read(0, buf, sizeof buf);
  if (n <= 0) return false;
  pending.append(buf, static_cast<std::size_t>(n));
  std::size_t nl;
  while ((nl = pending.find('\n')) != std::string::npos) {
    const std::string line = pending.substr(0, nl);
    pending.erase(0, nl + 1);
    if (!line.empty() && !handle_command(who, line.c_str(), bank, now, out)) {
      g_stop = 1;
    }
  }
  return true;
}

}  // namespace

bool parse_fault_spec(const std::string& spec, int& node, can::device::DriveFault& f) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos) return false;
  try {
    node = std::stoi(spec.substr(0, colon));
  } catch (...) {
    return false;
  }
  return node >= 0 && node <= DriveBank::kDrives && can::device::parse_fault(spec.substr(colon + 1).c_str(), f);
}

int run_drive_loop(DriveBank& bank, const DriveLoopOptions& o) {
  can::socketcan::Socket sock;
  can::socketcan::SocketOptions opts;
  opts.error_frames = false;
  if (const hal::Result<> r = sock.open(o.can.c_str(), opts); !r) {
    std::fprintf(stderr, "%s: %s\n", o.who, r.message().c_str());
    return EXIT_FAILURE;
  }
  std::FILE* logf = nullptr;
  if (!o.log.empty()) {
    logf = std::fopen(o.log.c_str(), "w");
    if (logf == nullptr) {
      std::fprintf(stderr, "%s: cannot write %s\n", o.who, o.log.c_str());
      return EXIT_FAILURE;
    }
  }
  can::co::CandumpLog log{logf, o.can.c_str()};
  SocketSink sink{sock, log};
  hal::SteadyClock wall;
  const hal::ScaledClock clock{wall, o.time_scale};  // scene time, as the firmware's
  install_stop_handlers();
  const std::uint64_t wall_t0 = wall.now_us();
  const std::uint64_t t0 = clock.now_us();
  bank.power_on(t0, sink);
  for (const auto& [node, f] : o.faults) bank.inject(node, f, t0, sink);
  if (o.commands_on_stdin) {
    std::fprintf(stderr, "%s: nodes 1-6 on %s (commands on stdin: fault N KIND | clear N | quit)\n", o.who,
                 o.can.c_str());
  } else {
    std::fprintf(stderr, "%s: nodes 1-6 on %s\n", o.who, o.can.c_str());
  }
  // What each plant did, in SI at the joint (the truth the master's feedback is compared with, in
  // its own units: docs/can.md, "Interoperability"): start position, path length, peak speed.
  std::array<double, DriveBank::kDrives> q_start{};
  std::array<double, DriveBank::kDrives> q_last{};
  std::array<double, DriveBank::kDrives> path{};
  std::array<double, DriveBank::kDrives> peak{};
  for (int j = 0; j < DriveBank::kDrives; ++j) {
    q_start[static_cast<std::size_t>(j)] = bank.drive(j).plant().position();
    q_last[static_cast<std::size_t>(j)] = q_start[static_cast<std::size_t>(j)];
  }
  bool use_stdin = o.commands_on_stdin;
  std::string pending;
  while (g_stop == 0) {
    if (o.duration_s > 0.0 && static_cast<double>(wall.now_us() - wall_t0) * 1e-6 >= o.duration_s) break;
    pollfd fds[2] = {{sock.fd(), POLLIN, 0}, {0, POLLIN, 0}};
    const int nfds = use_stdin ? 2 : 1;
    const int r = ::poll(fds, static_cast<nfds_t>(nfds), o.poll_ms);
    const std::uint64_t t = clock.now_us();
    if (r > 0 && (fds[0].revents & POLLIN) != 0) {
      can::co::Frame f;
      std::uint64_t stamp = 0;
      std::uint64_t last = 0;
      while (sock.receive(f, stamp, 0) == can::socketcan::RecvResult::kFrame) {
        log.log(f, stamp);
        // Each frame at its own receive time (a heartbeat drained late is not a late heartbeat).
        std::uint64_t at = can::socketcan::receive_time(clock, stamp);
        at = at < last ? last : at;
        last = at;
        bank.on_frame(f, at, sink);
      }
    }
    if (use_stdin && r > 0 && (fds[1].revents & (POLLIN | POLLHUP)) != 0) {
      use_stdin = read_commands(o.who, pending, bank, t, sink);  // EOF: keep running without stdin
    }
    bank.process(clock.now_us(), sink);
    sock.flush();
    for (int j = 0; j < DriveBank::kDrives; ++j) {
      const auto i = static_cast<std::size_t>(j);
      const double q = bank.drive(j).plant().position();
      path[i] += std::abs(q - q_last[i]);
      q_last[i] = q;
      peak[i] = std::max(peak[i], std::abs(bank.drive(j).plant().velocity()));
    }
  }
  if (logf != nullptr) std::fclose(logf);
  for (int j = 0; j < DriveBank::kDrives; ++j) {
    const auto i = static_cast<std::size_t>(j);
    std::fprintf(stderr, "%s: node %d: mode %d, plant start %.6f rad, end %.6f rad, path %.6f rad, peak %.6f rad/s\n", o.who,
                 j + 1, static_cast<int>(bank.drive(j).mode()), q_start[i], q_last[i], path[i], peak[i]);
  }
  std::fprintf(stderr, "%s: stopped (%u SYNCs seen by node 1, %lu send failures)\n", o.who, bank.drive(0).syncs(),
               sink.failures);
  return EXIT_SUCCESS;
}

}  // namespace sim::standins
