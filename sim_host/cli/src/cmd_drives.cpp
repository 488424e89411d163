// ivpf-sim drives: six emulated CiA 402 drives (node ids 1-6) on a SocketCAN interface.
#include <cstdio>
#include <cstdlib>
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
  double time_scale = 1.0;          // scene time, this many times slower (as ivpf-fw's time_scale, in a slow VM)
  bool no_stdin = false;
  std::string eds;                  // the drives' dictionary (default: the shipped EDS, compiled in)
  std::string units;                // INC,REV,GEAR_MOTOR,GEAR_SHAFT,SI: the fixed factor group
};

// "131072,1,160,1,0xFC410300": 0x608F:1/2, 0x6091:1/2, 0x60A9 (decimal or 0x hex).
bool parse_units(const std::string& text, can::co::FactorGroup& out) {
  std::uint32_t v[5] = {};
  std::size_t pos = 0;
  for (int i = 0; i < 5; ++i) {
    const std::size_t end = text.find(',', pos);
    const std::string part = text.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    char* stop = nullptr;
    const unsigned long x = std::strtoul(part.c_str(), &stop, 0);
    if (part.empty() || *stop != '\0' || x > 0xFFFFFFFFUL || (i < 4 && x == 0)) return false;
    v[i] = static_cast<std::uint32_t>(x);
    if ((end == std::string::npos) != (i == 4)) return false;
    pos = end + 1;
  }
  out = {v[0], v[1], v[2], v[3], v[4]};
  double unit = 0.0;
  return can::co::si_velocity_unit(out.si_unit_velocity, unit);
}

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
  can::co::FactorGroup fixed{};
  if (!o.units.empty() && !parse_units(o.units, fixed)) {
    std::fprintf(stderr, "ivpf-sim drives: bad --units '%s' (INC,REV,GEAR_MOTOR,GEAR_SHAFT,SI: four non-zero counts and a "
                         "CiA 303-2 velocity unit, e.g. 131072,1,160,1,0xFC410300)\n", o.units.c_str());
    return kExitUsage;
  }
  if (!o.eds.empty()) {
    can::config::EdsDictionary dict;
    hal::Result<> r = can::config::load_eds(o.eds, dict);
    for (int j = 0; r && j < standins::DriveBank::kDrives; ++j) r = bank->drive(j).load_dictionary(dict);
    if (!r) {
      std::fprintf(stderr, "ivpf-sim drives: %s\n", r.error().within("--eds").message().c_str());
      return kExitUsage;
    }
  }
  for (int j = 0; !o.units.empty() && j < standins::DriveBank::kDrives; ++j) bank->drive(j).set_factor_defaults(fixed);
  loop.can = o.can;
  loop.log = o.log;
  loop.duration_s = o.duration_s;
  loop.time_scale = o.time_scale;
  loop.commands_on_stdin = !o.no_stdin;
  return standins::run_drive_loop(*bank, loop);
}

}  // namespace

void add_drives_command(CLI::App& app, int& exit_code) {
  const auto [c, o] = add_command<DrivesOptions>(
      app, exit_code, "drives", run_drives,
      "Six emulated CiA 402 drives (node ids 1-6) on a SocketCAN interface: NMT, SDO, heartbeat, the\n"
      "modes of their 0x6502 (CSV 9, CSP 8, IP 7, PV 3) with the J2N6S200's speed/acceleration/position\n"
      "limits, PDOs as mapped, EMCY. --eds makes them another drive (a vendor's EDS/DCF).\n"
      "Fault injection with --fault or on stdin: `fault N KIND`, `clear N`, `quit`.");
  add_can_option(*c, o->can);
  c->add_option("--fault", o->faults,
                "NODE:KIND from the start (NODE 1-6, 0 = all; KIND none|silent|fault|corrupt-pdo|freeze-position|pre-operational|stopped|local)");
  c->add_option("--log", o->log, "Write a candump log of every frame sent and received");
  c->add_option("--duration", o->duration_s, "Stop after this many seconds (default: run until stopped)");
  c->add_flag("--no-stdin", o->no_stdin, "Do not read commands from stdin");
  c->add_option("--time-scale", o->time_scale,
                "Run the drives' clock this many times slower (heartbeats, timeouts, the plants), as ivpf-fw's "
                "time_scale in a slow VM")
      ->check(CLI::Range(1.0, 1000.0));
  c->add_option("--eds", o->eds, "The drives' object dictionary (default: can/eds/ivpf_cia402_drive.eds, built in)");
  c->add_option("--units", o->units,
                "The drives' fixed factor group INC,REV,GEAR_MOTOR,GEAR_SHAFT,SI for the objects their EDS lacks "
                "(0x608F:1/2, 0x6091:1/2, 0x60A9), e.g. 131072,1,160,1,0xFC410300");
}

}  // namespace sim::cli
