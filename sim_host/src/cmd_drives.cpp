// ivpf-sim drives: six emulated CiA 402 drives (node ids 1-6) on a SocketCAN interface.
#include <poll.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "can_io.hpp"
#include "commands.hpp"
#include "sim/drive_emulator.hpp"

namespace sim::cli {
namespace {

struct DrivesOptions {
  std::string can = "vcan0";
  std::vector<std::string> faults;  // NODE:KIND
  std::string log;
  double duration_s = 0.0;          // 0: until SIGINT/SIGTERM or `quit` on stdin
  bool no_stdin = false;
  std::string eds;                  // the drives' dictionary (default: the shipped EDS, compiled in)
};

bool parse_fault_spec(const std::string& spec, int& node, DriveFault& f) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos) return false;
  try {
    node = std::stoi(spec.substr(0, colon));
  } catch (...) {
    return false;
  }
  return node >= 0 && node <= DriveBank::kDrives && parse_fault(spec.substr(colon + 1).c_str(), f);
}

// stdin command: "fault NODE KIND" | "clear NODE" | "quit". Returns false on quit.
bool handle_command(const char* line, DriveBank& bank, std::uint64_t now, can::FrameSink& out) {
  char verb[16] = {};
  char kind[32] = {};
  int node = -1;
  const int n = std::sscanf(line, "%15s %d %31s", verb, &node, kind);
  if (n >= 1 && std::strcmp(verb, "quit") == 0) return false;
  DriveFault f = DriveFault::kNone;
  if (n == 3 && std::strcmp(verb, "fault") == 0 && parse_fault(kind, f) && bank.inject(node, f, now, out)) {
    std::fprintf(stderr, "ivpf-sim drives: node %d: fault %s\n", node, kind);
  } else if (n == 2 && std::strcmp(verb, "clear") == 0 && bank.inject(node, DriveFault::kNone, now, out)) {
    std::fprintf(stderr, "ivpf-sim drives: node %d: fault cleared\n", node);
  } else {
    std::fprintf(stderr, "ivpf-sim drives: unknown command '%s' (fault N KIND | clear N | quit)\n", line);
  }
  return true;
}

int run_drives(const DrivesOptions& o) {
  std::vector<std::pair<int, DriveFault>> faults;
  for (const auto& s : o.faults) {
    int node = 0;
    DriveFault f{};
    if (!parse_fault_spec(s, node, f)) {
      std::fprintf(stderr,
                   "ivpf-sim drives: bad --fault '%s' (NODE:KIND, NODE 0-6, KIND none|silent|fault|corrupt-pdo|"
                   "freeze-position|pre-operational|stopped|local)\n",
                   s.c_str());
      return kExitUsage;
    }
    faults.emplace_back(node, f);
  }
  auto bank = std::make_unique<DriveBank>(1);
  if (!o.eds.empty()) {
    can::eds::Dictionary dict;
    std::string error;
    bool ok = can::eds::load(o.eds, dict, error);
    for (int j = 0; ok && j < DriveBank::kDrives; ++j) ok = bank->drive(j).load_dictionary(dict, error);
    if (!ok) {
      std::fprintf(stderr, "ivpf-sim drives: --eds: %s\n", error.c_str());
      return kExitUsage;
    }
  }
  can::Socket sock;
  can::SocketOptions opts;
  opts.error_frames = false;
  if (!sock.open(o.can.c_str(), opts)) {
    std::fprintf(stderr, "ivpf-sim drives: %s: %s\n", o.can.c_str(), sock.error());
    return kExitFailure;
  }
  std::FILE* logf = nullptr;
  if (!o.log.empty()) {
    logf = std::fopen(o.log.c_str(), "w");
    if (logf == nullptr) {
      std::fprintf(stderr, "ivpf-sim drives: cannot write %s\n", o.log.c_str());
      return kExitFailure;
    }
  }
  can::CandumpLog log{logf, o.can.c_str()};
  SocketSink sink{sock, log};
  hal::SteadyClock clock;
  install_stop_handlers();
  const std::uint64_t t0 = clock.now_us();
  bank->power_on(t0, sink);
  for (const auto& [node, f] : faults) bank->inject(node, f, t0, sink);
  std::fprintf(stderr, "ivpf-sim drives: nodes 1-6 on %s (commands on stdin: fault N KIND | clear N | quit)\n",
               o.can.c_str());
  bool use_stdin = !o.no_stdin;
  std::string pending;
  for (;;) {
    if (g_stop != 0) break;
    const std::uint64_t now = clock.now_us();
    if (o.duration_s > 0.0 && static_cast<double>(now - t0) * 1e-6 >= o.duration_s) break;
    pollfd fds[2] = {{sock.fd(), POLLIN, 0}, {0, POLLIN, 0}};
    const int nfds = use_stdin ? 2 : 1;
    const int r = ::poll(fds, static_cast<nfds_t>(nfds), 5);
    const std::uint64_t t = clock.now_us();
    if (r > 0 && (fds[0].revents & POLLIN) != 0) {
      can::Frame f;
      std::uint64_t stamp = 0;
      while (sock.receive(f, stamp, 0) == can::RecvResult::kFrame) {
        log.log(f, stamp);
        bank->on_frame(f, t, sink);
      }
    }
    if (use_stdin && r > 0 && (fds[1].revents & (POLLIN | POLLHUP)) != 0) {
      char buf[256];
      const ssize_t n = ::read(0, buf, sizeof buf);
      if (n <= 0) {
        use_stdin = false;  // EOF: keep running
      } else {
        pending.append(buf, static_cast<std::size_t>(n));
        std::size_t nl;
        while ((nl = pending.find('\n')) != std::string::npos) {
          const std::string line = pending.substr(0, nl);
          pending.erase(0, nl + 1);
          if (!line.empty() && !handle_command(line.c_str(), *bank, t, sink)) {
            g_stop = 1;
          }
        }
      }
    }
    bank->process(clock.now_us(), sink);
    sock.flush();
  }
  if (logf != nullptr) std::fclose(logf);
  std::fprintf(stderr, "ivpf-sim drives: stopped (%u SYNCs seen by node 1, %lu send failures)\n",
               bank->drive(0).syncs(), sink.failures);
  return kExitOk;
}

}  // namespace

void add_drives_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<DrivesOptions>();
  CLI::App* c = app.add_subcommand(
      "drives",
      "Six emulated CiA 402 drives (node ids 1-6) on a SocketCAN interface: NMT, SDO, heartbeat,\n"
      "CSV mode 9 with the J2N6S200's speed/acceleration/position limits, TPDO1 on SYNC, EMCY.\n"
      "Fault injection with --fault or on stdin: `fault N KIND`, `clear N`, `quit`.");
  c->add_option("--can", o->can, "CAN interface")->capture_default_str();
  c->add_option("--fault", o->faults,
                "NODE:KIND from the start (NODE 1-6, 0 = all; KIND none|silent|fault|corrupt-pdo|freeze-position|pre-operational|stopped|local)");
  c->add_option("--log", o->log, "Write a candump log of every frame sent and received");
  c->add_option("--duration", o->duration_s, "Stop after this many seconds (default: run until stopped)");
  c->add_flag("--no-stdin", o->no_stdin, "Do not read commands from stdin");
  c->add_option("--eds", o->eds, "The drives' object dictionary (default: can/eds/ivpf_cia402_drive.eds, built in)");
  c->callback([o, &exit_code]() { exit_code = run_drives(*o); });
}

}  // namespace sim::cli
