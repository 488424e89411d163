// The executive's port over can::socketcan::SocketBus (app.hpp).
#include "app.hpp"

namespace firmware::app {

using executive::Priority;
using executive::prio;

cycle::BusHealth CanPort::health() const noexcept {
  const can::master::BusStatus& s = bus_.master().bus_status();
  cycle::BusHealth h;
  h.bus_off = s.bus_off;
  h.error_passive = s.error_passive;
  return h;
}

int CanPort::failed_bring_up() const noexcept {
  for (int j = 0; j < hal::kJoints; ++j) {
    if (bus_.master().drive(j).phase() == can::master::DrivePhase::kFailed) return j;
  }
  return -1;
}

void CanPort::leave(std::uint64_t now_us) noexcept {
  // Leave the drives standing: zero velocity, quick stop.
  bus_.master().request(hal::DriveRequest::kQuickStop, -1);
  const hal::JointCommand zero{};
  bus_.master().write(zero);
  bus_.send_commands(now_us);
}

namespace {

// An old obstacle sensor on the bus: its lists are refused, and this says why.
void print_sensor_protocol(std::FILE* out, const can::master::BusMaster& m) {
  if (m.sensor_v1_list_ends() == 0) return;
  std::fprintf(out,
               "%sivpf-fw:   obstacle sensor: %u list-end frames of sensor protocol v1 (6 bytes, no capture age) "
               "refused: this firmware needs v2 (8 bytes, the list's age at sending: docs/can.md, \"Obstacle sensor "
               "frames\"); update the sensor's publisher\n",
               prio(Priority::kErr), m.sensor_v1_list_ends());
}

}  // namespace

void CanPort::print_start_failure(std::FILE* out) const {
  print_sensor_protocol(out, bus_.master());
  for (int j = 0; j < hal::kJoints; ++j) {
    const can::master::Cia402Drive& d = bus_.master().drive(j);
    if (d.phase() == can::master::DrivePhase::kFailed) {
      char why[200];
      can::master::format(d.bring_up_error(), why, sizeof why);
      std::fprintf(out, "%sivpf-fw:   drive %d: bring-up failed: %s\n", prio(Priority::kErr), j + 1, why);
    } else if (d.phase() != can::master::DrivePhase::kRunning || d.link_fault() != can::master::LinkFault::kNone) {
      std::fprintf(out, "%sivpf-fw:   drive %d: phase %s, link: %s\n", prio(Priority::kErr), j + 1, can::master::to_string(d.phase()),
                   hal::to_string(d.link_fault()));
    }
  }
}

void CanPort::print_start_report(std::FILE* out) const {
  for (int j = 0; j < hal::kJoints; ++j) {
    const can::master::Cia402Drive& d = bus_.master().drive(j);
    const can::master::Cia402Drive::StartupFault& f = d.startup_fault();
    if (!f.found) continue;
    std::fprintf(out, "%sivpf-fw: drive %d: in Fault at start-up: 0x%04X (%s): reset (startup_fault_reset: %s)\n",
                 prio(Priority::kNotice), j + 1, f.code, f.code != 0 ? can::co::emcy_text(f.code) : "no error code given",
                 hal::to_string(d.config().startup_fault_reset));
  }
}

void CanPort::print_counters(std::FILE* out) const {
  const can::socketcan::SocketCounters& sc = bus_.socket_counters();
  std::fprintf(out, "ivpf-fw:   CAN: sent %llu, received %llu, error frames %llu, tx retries %llu, tx dropped %llu\n",
               static_cast<unsigned long long>(sc.sent), static_cast<unsigned long long>(sc.received),
               static_cast<unsigned long long>(sc.error_frames), static_cast<unsigned long long>(sc.retries),
               static_cast<unsigned long long>(sc.dropped_tx));
  for (int j = 0; j < hal::kJoints; ++j) {
    const can::master::DriveCounters& d = bus_.master().drive(j).counters();
    std::fprintf(out, "ivpf-fw:   drive %d: emcy %u, heartbeat timeouts %u, feedback timeouts %u, bad frames %u\n", j + 1,
                 d.emcy, d.heartbeat_timeouts, d.feedback_timeouts, d.bad_frames);
  }
  print_sensor_protocol(out, bus_.master());
}

}  // namespace firmware::app
