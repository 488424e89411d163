// ivpf-fw's command line: flags over the configuration file, then validated (docs/firmware.md).
#include <getopt.h>

#include <cstdlib>

#include "app.hpp"
#include "firmware/app/version.hpp"

namespace firmware::app {
namespace {

using executive::Priority;
using executive::prio;

void usage(std::FILE* f) {
  std::fputs(
      "usage: ivpf-fw --can IFACE [--rate HZ] [--config FILE] [--target x,y,z[,qw,qx,qy,qz]] [--rt]\n"
      "               [--csv FILE] [--duration S] [--exit-on-arrival] [--summary FILE]\n"
      "  --can IFACE        SocketCAN interface of the drives and the sensor (default vcan0)\n"
      "  --bus FILE         bus configuration (YAML, ros2_canopen bus.yml style, with EDS files;\n"
      "                     docs/can.md); default: can/bus/default.yml's values, built in\n"
      "  --check-bus        print every drive's plan from its EDS/DCF (mode, units, what is written,\n"
      "                     checked or skipped) and every problem, then exit (0: all accepted, 2: not)\n"
      "  --rate HZ          control rate, 10..1000 (default 250)\n"
      "  --config FILE      YAML configuration (docs/firmware.md); flags override it\n"
      "  --target ...       end-effector target position (m) and optional unit quaternion\n"
      "  --rt               SCHED_FIFO, mlockall and a pre-faulted stack (warns when not permitted)\n"
      "  --csv FILE         per-cycle telemetry as CSV\n"
      "  --duration S       stop after S seconds of control\n"
      "  --exit-on-arrival  leave settle_s after the target is reached\n"
      "  --summary FILE     write the exit summary (counters, timing) as JSON\n"
      "  --socket PATH      the command socket (docs/operate.md; default /run/ivpf/ivpf-fw.sock,\n"
      "                     'none': no socket)\n"
      "  --version          print the version and exit\n"
      "operator commands: stdin recover | stop | quit, or signals SIGUSR1 (recover), SIGUSR2 (stop),\n"
      "                   SIGTERM or SIGINT (quit)\n",
      f);
}

// What the flags say; applied over the file's configuration.
struct Flags {
  std::string config_path, target_text, csv_path, can_if, socket_path;
  bool socket_given = false;
  double rate = -1.0, duration = -1.0;
  bool rt = false, exit_on_arrival = false, rate_given = false;
};

hal::Result<double> number(const char* name, const char* text) {
  char* end = nullptr;
  const double x = std::strtod(text, &end);
  if (end == text || *end != '\0') return hal::Error{name, "", std::string("'") + text + "' is not a number"};
  return x;
}

}  // namespace

int fail(int exit_code, const hal::Error& e) {
  std::fprintf(stderr, "%sivpf-fw: error: %s\n", prio(Priority::kErr), e.message().c_str());
  return exit_code;
}

int parse_command_line(int argc, char** argv, Options& out) {
  Flags f;
  static const option opts[] = {
      {"can", required_argument, nullptr, 'c'},      {"rate", required_argument, nullptr, 'r'},
      {"config", required_argument, nullptr, 'f'},   {"target", required_argument, nullptr, 't'},
      {"rt", no_argument, nullptr, 'R'},             {"csv", required_argument, nullptr, 'o'},
      {"duration", required_argument, nullptr, 'd'}, {"exit-on-arrival", no_argument, nullptr, 'a'},
      {"summary", required_argument, nullptr, 's'},  {"help", no_argument, nullptr, 'h'},
      {"bus", required_argument, nullptr, 'b'},      {"version", no_argument, nullptr, 'V'},
      {"check-bus", no_argument, nullptr, 'C'},     {"socket", required_argument, nullptr, 'S'},
      {nullptr, 0, nullptr, 0}};
  opterr = 0;
  for (;;) {
    // NOLINTNEXTLINE(concurrency-mt-unsafe): the command line is parsed before any thread starts.
    const int c = getopt_long(argc, argv, "", opts, nullptr);
    if (c == -1) break;
    hal::Result<double> x = 0.0;
    switch (c) {
      case 'c': f.can_if = optarg; break;
      case 'b': out.bus_path = optarg; break;
      case 'C': out.check_bus = true; break;
      case 'r': x = number("--rate", optarg); f.rate = x ? x.value() : 0.0; f.rate_given = true; break;
      case 'f': f.config_path = optarg; break;
      case 't': f.target_text = optarg; break;
      case 'R': f.rt = true; break;
      case 'o': f.csv_path = optarg; break;
      case 'd': x = number("--duration", optarg); f.duration = x ? x.value() : 0.0; break;
      case 'a': f.exit_on_arrival = true; break;
      case 's': out.summary_path = optarg; break;
      case 'S': f.socket_path = optarg; f.socket_given = true; break;
      case 'h': usage(stdout); return kExitOk;
      case 'V': std::printf("ivpf-fw %s\n", IVPF_VERSION); return kExitOk;
      default:
        std::fprintf(stderr, "%sivpf-fw: error: unknown or incomplete option '%s'\n", prio(Priority::kErr), argv[optind - 1]);
        usage(stderr);
        return kExitUsage;
    }
    if (!x) return fail(kExitUsage, x.error());
  }
  if (optind < argc) {
    std::fprintf(stderr, "%sivpf-fw: error: unexpected argument '%s'\n", prio(Priority::kErr), argv[optind]);
    return kExitUsage;
  }
  if (out.check_bus) return kGoOn;  // the bus alone: no target, no control configuration
  cycle::Config& cfg = out.cfg;
  if (!f.config_path.empty()) {
    if (const hal::Result<> r = config::load_config(f.config_path, cfg); !r) return fail(kExitUsage, r.error());
  }
  if (!f.can_if.empty()) cfg.can = f.can_if;
  if (f.rate_given) cfg.rate_hz = f.rate;
  if (f.rt) cfg.rt = true;
  if (!f.csv_path.empty()) cfg.telemetry.csv_path = f.csv_path;
  if (f.duration != -1.0) cfg.duration_s = f.duration;
  if (f.exit_on_arrival) cfg.exit_on_arrival = true;
  if (f.socket_given) cfg.command_socket.path = f.socket_path == "none" ? "" : f.socket_path;
  if (!f.target_text.empty()) {
    hal::Result<ivpf::Target> t = config::parse_target(f.target_text);
    if (!t) return fail(kExitUsage, t.error());
    cfg.target = std::move(t).value();
    cfg.has_target = true;
  }
  if (const hal::Result<> r = cycle::validate(cfg); !r) return fail(kExitUsage, r.error());
  return kGoOn;
}

}  // namespace firmware::app
