// The firmware's own cycle (firmware::cycle::ControlCycle) for a few thousand cycles against hal's
// in-memory bus and feed, run under valgrind memcheck by ctest (label valgrind): start-up, running
// with the joints following the command, a fault (a NaN joint position) and its controlled stop,
// the explicit recovery, and running again. memcheck must report no invalid access, no use of
// uninitialised values and no leak.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "../firmware/rig.hpp"

int main(int argc, char** argv) {
  const int cycles = argc > 1 ? std::atoi(argv[1]) : 3000;
  fwtest::Rig rig;
  rig.make();
  int running = 0;
  int stopped = 0;
  bool recovered = false;
  const double dt = static_cast<double>(rig.period) * 1e-6;
  for (int k = 0; k < cycles; ++k) {
    if (k == cycles / 3) {
      rig.bus.feedback.joints[1].position_rad = std::numeric_limits<double>::quiet_NaN();
    }
    if (k == cycles / 3 + 50) {
      rig.bus.feedback.joints[1].position_rad = 167.5 * fwtest::kDeg;
      recovered = rig.cc->request_recovery(rig.now);
      for (auto& f : rig.bus.feedback.joints) {
        f.state = hal::DriveState::kOperationEnabled;
      }
    }
    rig.step();
    // The drives follow the command.
    for (int j = 0; j < 6; ++j) {
      hal::JointFeedback& f = rig.bus.feedback.joints[static_cast<std::size_t>(j)];
      if (std::isfinite(f.position_rad)) {
        f.velocity_rad_s = rig.bus.command.velocity_rad_s[static_cast<std::size_t>(j)];
        f.position_rad += dt * f.velocity_rad_s;
      }
    }
    running += rig.cc->state() == firmware::cycle::State::kRunning ? 1 : 0;
    stopped += rig.cc->state() == firmware::cycle::State::kStopped ? 1 : 0;
  }
  std::printf("firmware_memcheck: %d cycles, %d running, %d stopped, recovery %s\n", cycles, running,
              stopped, recovered ? "accepted" : "refused");
  return running > cycles / 2 && stopped > 0 && recovered ? 0 : 1;
}
