// ivpf-fw: the control program of the arm's onboard computer (docs/firmware.md).
//
//   ivpf-fw --can vcan0 [--rate 250] [--config FILE] [--target x,y,z[,qw,qx,qy,qz]] [--rt]
//           [--csv FILE] [--duration S] [--exit-on-arrival] [--summary FILE] [--bus FILE] [--check-bus]
//
// main() parses, wires and runs. Start-up (startup.cpp) makes everything the run needs and
// checks the bus, the interface and the configuration; the cyclic executive
// (firmware/executive/executive.hpp) brings the six drives to Operation enabled through the CiA 402 master
// and runs the cycle over the clock it is given (scene time: hal::ScaledClock) until its exit
// policy ends it; the report (firmware/executive/report.hpp) follows. Telemetry, logging, route planning
// and the operator's commands (stdin `recover`, `stop`, `quit`; SIGUSR1 recover, SIGUSR2 stop,
// SIGTERM/SIGINT quit) run in threads of their own (workers.cpp). Under systemd
// (docs/deploy.md): READY=1 when the drives are enabled, WATCHDOG=1 from the cyclic executive,
// "<N>" priorities on the journal's lines. Exit codes: 0 done, 1 refused to start / I/O failure
// (the CAN interface missing), 2 usage or configuration error, 3 ended in a latched fault stop.
#include <unistd.h>

#include <cstdlib>

#include "app.hpp"

int main(int argc, char** argv) {
  namespace app = firmware::app;
  namespace executive = firmware::executive;
  const sigset_t operator_signals = app::block_operator_signals();
  // Under systemd stderr is a journal stream: lines carry "<N>" priorities (journald reads them).
  // NOLINTNEXTLINE(concurrency-mt-unsafe): before any thread starts
  executive::set_journal_prefixes(app::journal_stream(std::getenv("JOURNAL_STREAM"), STDERR_FILENO));
  app::Options o;
  if (const int rc = app::parse_command_line(argc, argv, o); rc != app::kGoOn) return rc;
  if (o.check_bus) return app::check_bus(o);
  const firmware::cycle::Config& cfg = o.cfg;
  app::Rig rig;
  if (const int rc = app::start_up(o, rig); rc != app::kGoOn) return rc;

  // Static: the detached stdin and signal threads may outlive main's frame.
  static executive::OperatorCommands commands;
  executive::Executive exec(*rig.clock, *rig.port, *rig.cc, *rig.ring, *rig.timing, commands, rig.notifier,
                            *rig.watchdog);
  app::Workers workers(rig, cfg, exec, commands, operator_signals);
  if (cfg.rt) app::go_realtime(cfg.rt_priority);
  if (cfg.has_target) {
    std::fprintf(stderr, "ivpf-fw: %s at %.0f Hz, target (%.3f, %.3f, %.3f)%s; bringing up drives 1-6\n", cfg.can.c_str(),
                 cfg.rate_hz, cfg.target.position.x(), cfg.target.position.y(), cfg.target.position.z(),
                 cfg.target.has_orientation ? " with orientation" : "");
  } else {
    std::fprintf(stderr, "ivpf-fw: %s at %.0f Hz, no target: holding for goals on the command socket; bringing up drives 1-6\n",
                 cfg.can.c_str(), cfg.rate_hz);
  }
  char status[64];
  std::snprintf(status, sizeof status, "STATUS=bringing up drives 1-6 on %s", cfg.can.c_str());
  rig.notifier.send(status);

  const executive::ExitReason why = exec.run(app::exit_policy(cfg, *rig.clock), executive::executive_timing(cfg));
  workers.stop();

  executive::print_counters(stderr, *rig.cc, rig.ring->dropped());
  rig.port->print_counters(stderr);
  executive::print_timing(stderr, *rig.timing);
  if (!o.summary_path.empty()) executive::write_summary(o.summary_path, *rig.cc, *rig.timing);
  return executive::exit_status(why, rig.cc->state());
}
