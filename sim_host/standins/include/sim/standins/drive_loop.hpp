#pragma once
// The one drive loop of the CAN stand-ins: six emulated CiA 402 drives (DriveBank) on a
// SocketCAN interface, answering the bus until stopped (SIGINT/SIGTERM, `quit` on stdin) or for a
// duration. `ivpf-sim drives` runs it with the default pose and the fault commands on stdin;
// `ivpf-sim e2e` (its e2e-drives process) with the scenario's start pose and acceleration limit.
#include <string>
#include <utility>
#include <vector>

#include "sim/standins/drive_emulator.hpp"

namespace sim::standins {

struct DriveLoopOptions {
  const char* who = "ivpf-sim drives";  // the messages' prefix
  std::string can = "vcan0";
  std::string log;                      // candump log of every frame sent and received (empty: none)
  std::vector<std::pair<int, can::device::DriveFault>> faults;  // (node, fault) injected at power-on
  double duration_s = 0.0;              // wall-clock seconds; 0: until stopped
  double time_scale = 1.0;              // the drives' clock: scene time, this many times slower (e2e in a VM)
  int poll_ms = 5;                      // longest wait for a frame between the drives' timers
  bool commands_on_stdin = false;       // fault N KIND | clear N | quit
};

// "NODE:KIND" (NODE 0-6, 0 = all) as given to --fault.
bool parse_fault_spec(const std::string& spec, int& node, can::device::DriveFault& f);

// Runs the bank on the bus; returns EXIT_SUCCESS, or EXIT_FAILURE when the bus or the log cannot be
// opened.
int run_drive_loop(DriveBank& bank, const DriveLoopOptions& o);

}  // namespace sim::standins
