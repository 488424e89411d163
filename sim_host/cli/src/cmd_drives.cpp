// ivpf-sim drives: six emulated CiA 402 drives (node ids 1-6) on a SocketCAN interface.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sim/standins/drive_emulator.hpp"
#include "sim/standins/drive_loop.hpp"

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

int run_drives(const DrivesOptions& o) {
  standins::DriveLoopOptions loop;
  for (const auto& s : o.faults) {
    int node = 0;
    can::device::DriveFault f{};
    if (!standins::parse_fault_spec(s, node, f)) {
      std::fprintf(stderr,
                   "ivpf-sim drives: bad --fault '%s' (NODE:KIND, NODE 0-6, KIND none|silent|fault|corrupt-pdo|"
                   "freeze-position|pre-operational|stopped|local)\n",
                   s.c_str());
      return kExitUsage;
    }
    loop.faults.emplace_back(node, f);
  }
  auto bank = std::make_unique<standins::DriveBank>(1);
  if (!o.eds.empty()) {
    can::config::EdsDictionary dict;
    hal::Result<> r = can::config::load_eds(o.eds, dict);
    for (int j = 0; r && j < standins::DriveBank::kDrives; ++j) r = bank->drive(j).load_dictionary(dict);
    if (!r) {
      std::fprintf(stderr, "ivpf-sim drives: %s\n", r.error().within("--eds").message().c_str());
      return kExitUsage;
    }
  }
  loop.can = o.can;
  loop.log = o.log;
  loop.duration_s = o.duration_s;
  loop.commands_on_stdin = !o.no_stdin;
  return standins::run_drive_loop(*bank, loop);
}

}  // namespace

void add_drives_command(CLI::App& app, int& exit_code) {
  const auto [c, o] = add_command<DrivesOptions>(
      app, exit_code, "drives", run_drives,
      "Six emulated CiA 402 drives (node ids 1-6) on a SocketCAN interface: NMT, SDO, heartbeat,\n"
      "CSV mode 9 with the J2N6S200's speed/acceleration/position limits, TPDO1 on SYNC, EMCY.\n"
      "Fault injection with --fault or on stdin: `fault N KIND`, `clear N`, `quit`.");
  add_can_option(*c, o->can);
  c->add_option("--fault", o->faults,
                "NODE:KIND from the start (NODE 1-6, 0 = all; KIND none|silent|fault|corrupt-pdo|freeze-position|pre-operational|stopped|local)");
  c->add_option("--log", o->log, "Write a candump log of every frame sent and received");
  c->add_option("--duration", o->duration_s, "Stop after this many seconds (default: run until stopped)");
  c->add_flag("--no-stdin", o->no_stdin, "Do not read commands from stdin");
  c->add_option("--eds", o->eds, "The drives' object dictionary (default: can/eds/ivpf_cia402_drive.eds, built in)");
}

}  // namespace sim::cli
