// ivpf-fw's start-up: everything the run needs is made here, nothing after (docs/firmware.md,
// "Start-up"). Each step's error is one "ivpf-fw: error: ..." line and an exit status.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#ifdef IVPF_HAVE_BUS_FILE
#include "can/config/bus_file.hpp"
#endif
#include "can/master/bus_load.hpp"
#include "can/linux/netlink.hpp"
#include "ivpf/world/goal_check.hpp"
#include "app.hpp"

namespace firmware::app {
namespace {

using executive::Priority;
using executive::prio;

// What the bus file (or the built-in configuration) gives.
struct Bus {
  can::master::BusConfig cfg = can::master::default_bus_config();
  std::uint32_t bitrate = can::master::kDefaultBitrate;  // bit/s; master.bitrate of the bus file
  can::master::SensorTraffic sensor{};
};

// --bus FILE: the bus configuration and the drives' limits over the robot's table.
int read_bus_file(const std::string& path, std::uint32_t nominal_us, Bus& bus, kinematics::Model& robot) {
#ifdef IVPF_HAVE_BUS_FILE
  can::config::BusFile file;
  if (const hal::Result<> r = can::config::load_bus_file(path, file); !r) return fail(kExitUsage, r.error());
  if (file.bus.cycle_us != nominal_us) {
    return fail(kExitUsage, {path, "", "master.sync_period is " + std::to_string(file.bus.cycle_us) +
                                           " us but the control rate gives " + std::to_string(nominal_us) + " us"});
  }
  bus.cfg = file.bus;
  bus.bitrate = file.bitrate;
  bus.sensor = file.sensor;
  // The bus file's joint limits over the J2N6S200 table, before the controller model is made.
  if (const hal::Result<> r = cycle::apply_joint_limits(file.limits, robot); !r) {
    return fail(kExitUsage, r.error().within(path));
  }
  const can::master::BusConfig& c = bus.cfg;
  std::fprintf(stderr, "ivpf-fw: bus %s: master 0x%02X, nodes %u %u %u %u %u %u, EDS checked\n", path.c_str(),
               c.master_node, c.drives[0].node, c.drives[1].node, c.drives[2].node, c.drives[3].node,
               c.drives[4].node, c.drives[5].node);
  return kGoOn;
#else
  (void)path, (void)nominal_us, (void)bus, (void)robot;
  return fail(kExitUsage, {"--bus", "", "built without the bus file reader (yaml-cpp and inih)"});
#endif
}

// The built-in configuration planned against the shipped EDS (compiled in), before any frame.
int plan_built_in(Bus& bus) {
#ifdef IVPF_HAVE_BUS_FILE
  can::config::BusFile file;
  if (const hal::Result<> r = can::config::built_in_bus(file, false); !r) return fail(kExitUsage, r.error());
  bus.cfg.drives = file.bus.drives;
  std::fprintf(stderr, "ivpf-fw: built-in bus configuration: plans checked against %s\n", can::config::kShippedEdsName);
#else
  (void)bus;
#endif
  return kGoOn;
}

// The busiest single cycle (every heartbeat in it, the sensor's share) at the bus's bit rate.
int check_bus_load(const Bus& bus, const std::string& bus_name) {
  const can::master::CycleLoad l = can::master::worst_cycle(bus.cfg, bus.bitrate, bus.sensor);
  std::fprintf(stderr,
               "ivpf-fw: bus load at %u bit/s: worst cycle %.0f us of %u us (%.0f us nominal): 6 RPDO1 + SYNC + 6 TPDO1 "
               "%u bits, %d heartbeats %u bits, %d sensor frames %u bits (worst-case stuffing; a whole sensor list "
               "at once: %u bits)\n",
               bus.bitrate, l.worst_us, l.cycle_us, l.nominal_us, l.control.worst, l.heartbeat_frames, l.heartbeats.worst,
               l.sensor_frames, l.sensor.worst, l.sensor_burst.worst);
  if (l.fits()) return kGoOn;
  std::fprintf(stderr,
               "%sivpf-fw: error: bus overload: %s: the worst cycle needs %.0f us at %u bit/s (master.bitrate), more "
               "than the %u us cycle: raise the bit rate, lower the control rate, or move the sensor to another "
               "interface (master.sensor_rate: 0); every heartbeat counts in one cycle, as staggered times still "
               "meet\n",
               prio(Priority::kErr), bus_name.c_str(), l.worst_us, bus.bitrate, l.cycle_us);
  return kExitUsage;
}

// The configured target (`target:` or --target) passes the checks a goal of the command socket
// passes (ivpf/world/goal_check.hpp), against the cell, before anything moves: an unreachable target,
// or one in the cell's shapes, zones or under its plane, refuses the start by name. The drives'
// positions are not known yet: the IK starts from the middle of the joints' ranges (reachability
// does not depend on it; the closest pose given for an unreachable target does).
int check_start_target(const cycle::Config& cfg, const ivpf::Model& model) {
  if (!cfg.has_target) return kGoOn;
  kinematics::JointVector q;
  for (int j = 0; j < kinematics::kDof; ++j) {
    const kinematics::JointLimit& l = model.robot.limits[static_cast<std::size_t>(j)];
    q[j] = l.continuous ? 0.0 : 0.5 * (l.lower + l.upper);
  }
  ivpf::world::GoalPose g;
  g.position = cfg.target.position;
  g.orientation = cfg.target.orientation;
  g.has_orientation = cfg.target.has_orientation;
  g.tolerance = cfg.tolerance;
  ivpf::world::GoalScene scene;
  scene.cell = &model.cell;
  const ivpf::world::GoalCheck c = ivpf::world::check_goal(model.robot, q, g, scene);
  if (c.accepted()) {
    std::fprintf(stderr, "ivpf-fw: target (%.3f, %.3f, %.3f) checked: reachable, clear of the cell\n",
                 g.position.x(), g.position.y(), g.position.z());
    return kGoOn;
  }
  char detail[200] = "";
  if (c.rejection == ivpf::world::GoalRejection::kUnreachable) {
    std::snprintf(detail, sizeof detail, ": the closest reachable tool point is (%.3f, %.3f, %.3f), %.3f m from it",
                  c.closest_position.x(), c.closest_position.y(), c.closest_position.z(), c.closest_error_m);
  } else if (c.rejection == ivpf::world::GoalRejection::kInCell || c.rejection == ivpf::world::GoalRejection::kInKeepOut) {
    std::snprintf(detail, sizeof detail, ": %.4f m from the cell's %s (tolerance %.4f m)", c.distance_m,
                  ivpf::world::cell_element_name(model.cell, c.element), g.tolerance);
  }
  char where[96];
  std::snprintf(where, sizeof where, "(%.3f, %.3f, %.3f)", g.position.x(), g.position.y(), g.position.z());
  return fail(kExitUsage, {"", "target", std::string(where) + " refused: " + ivpf::world::to_string(c.rejection) +
                                             detail + "; nothing moved"});
}

// The service manager: READY/STATUS/WATCHDOG to $NOTIFY_SOCKET (nothing when not under systemd).
void open_service(Rig& rig) {
  // NOLINTBEGIN(concurrency-mt-unsafe): getenv before any thread starts
  if (!rig.notifier.open(std::getenv("NOTIFY_SOCKET"))) {
    std::fprintf(stderr, "%sivpf-fw: warning: %s; no notifications to the service manager\n", prio(Priority::kWarning),
                 rig.notifier.error());
  }
  const std::uint64_t interval_us =
      watchdog_interval_us(std::getenv("WATCHDOG_USEC"), std::getenv("WATCHDOG_PID"), static_cast<long>(getpid()));
  // NOLINTEND(concurrency-mt-unsafe)
  // systemd's interval is wall time; the cycle pings in its clock's.
  rig.watchdog = std::make_unique<executive::WatchdogSchedule>(
      static_cast<std::uint64_t>(std::llround(rig.clock->scene_s(static_cast<double>(interval_us) * 1e-6) * 1e6)));
  if (rig.watchdog->enabled()) {
    // systemd measures wall time: the line says it in wall seconds (scene time at time_scale > 1).
    std::fprintf(stderr, "ivpf-fw: service watchdog: WATCHDOG=1 every %.3f s of wall time from the cycle\n",
                 rig.clock->wall_s(static_cast<double>(rig.watchdog->every_us()) * 1e-6));
  }
}

// The interface exists, is CAN and up; its bit rate (rtnetlink) against the bus configuration's.
int check_interface(const cycle::Config& cfg, std::uint32_t bitrate, const std::string& bus_name,
                    Notifier& notifier) {
  // The error line; the service manager's status says `why` alone.
  const auto refuse = [&notifier](const hal::Error& e, const std::string& why) {
    fail(kExitFailure, e);
    const std::string status = "STATUS=error: " + why;
    notifier.send(status.c_str());
    return kExitFailure;
  };
  if (const hal::Result<> r = check_can_interface(cfg.can.c_str()); !r) return refuse(r.error(), r.error().reason);
  const hal::Result<can::socketcan::LinkInfo> link = can::socketcan::read_link(cfg.can.c_str());
  if (!link) {
    std::fprintf(stderr, "%sivpf-fw: warning: %s: bit rate not checked: %s\n", prio(Priority::kWarning), cfg.can.c_str(),
                 link.message().c_str());
    return kGoOn;
  }
  char msg[256];
  const can::socketcan::BitrateCheck c = can::socketcan::check_bitrate(cfg.can.c_str(), link.value(), bitrate, msg, sizeof msg);
  if (c == can::socketcan::BitrateCheck::kMismatch) {
    return refuse({"", "", std::string(msg) + " (" + bus_name + ": master.bitrate)"}, msg);
  }
  std::fprintf(stderr, "ivpf-fw: %s\n", msg);
  return kGoOn;
}

}  // namespace

Rig::~Rig() {
  if (csv != nullptr) std::fclose(csv);
}

int start_up(const Options& o, Rig& rig) {
  const cycle::Config& cfg = o.cfg;
  rig.clock = std::make_unique<hal::ScaledClock>(rig.wall, cfg.time_scale);
  // The period in the clock's time; the drives integrate it per SYNC.
  const auto nominal_us = static_cast<std::uint32_t>(std::llround(1e6 / cfg.rate_hz));
  const std::string bus_name = o.bus_path.empty() ? std::string{"built-in bus configuration"} : o.bus_path;
  Bus bus;
  kinematics::Model robot = kinematics::j2n6s200(cfg.hand, cfg.fingers);
  if (!o.bus_path.empty()) {
    if (const int rc = read_bus_file(o.bus_path, nominal_us, bus, robot); rc != kGoOn) return rc;
  } else if (const int rc = plan_built_in(bus); rc != kGoOn) {
    return rc;
  }
  rig.model = std::make_unique<ivpf::Model>();
  if (const hal::Result<> made = ivpf::make_model(robot, cfg.params, *rig.model); !made) {
    return fail(kExitUsage, {"", "controller parameters", made.error().reason});
  }
  rig.model->cell = cfg.cell;
  if (const int rc = check_start_target(cfg, *rig.model); rc != kGoOn) return rc;
  bus.cfg.cycle_us = nominal_us;
  for (auto& d : bus.cfg.drives) {
    d.cycle_us = nominal_us;
    d.startup_fault_reset = cfg.startup_fault_reset;
    // CSP/IP: the set-point ramps within the drive's acceleration; not given in the bus file, it
    // is the one the safety layer assumes of the drives.
    if (d.setpoint_accel_rad_s2 <= 0.0) {
      d.setpoint_accel_rad_s2 = cfg.safety.joint_accel;
    } else if (can::master::position_mode(d.mode) && cfg.safety.joint_accel > d.setpoint_accel_rad_s2) {
      std::fprintf(stderr,
                   "%sivpf-fw: warning: node %u: acceleration %.3g rad/s^2 (bus file) is below safety.joint_accel "
                   "%.3g rad/s^2: the joint lags the layer's commands; lower safety.joint_accel to the drives'\n",
                   prio(Priority::kWarning), d.node, d.setpoint_accel_rad_s2, cfg.safety.joint_accel);
    }
  }
  if (const int rc = check_bus_load(bus, bus_name); rc != kGoOn) return rc;
  if (rig.clock->scaled()) {
    std::fprintf(stderr, "ivpf-fw: time_scale %.1f: cycles every %.1f ms of wall time (simulation only)\n",
                 rig.clock->scale(), rig.clock->wall_s(static_cast<double>(nominal_us)) * 1e-3);
  }
  open_service(rig);
  if (const int rc = check_interface(cfg, bus.bitrate, bus_name, rig.notifier); rc != kGoOn) return rc;
  // The one SocketCAN binding of the master (can::socketcan::SocketBus), driven by the executive's phases.
  rig.socket = std::make_unique<can::socketcan::Socket>();
  rig.master = std::make_unique<can::master::BusMaster>(bus.cfg);
  if (const hal::Result<> r = rig.socket->open(cfg.can.c_str(), can::socketcan::master_socket_options()); !r) {
    return fail(kExitFailure, r.error());
  }
  rig.bus = std::make_unique<can::socketcan::SocketBus>(*rig.socket, *rig.master, *rig.clock);
  rig.port = std::make_unique<CanPort>(*rig.bus);
  if (!cfg.telemetry.csv_path.empty()) {
    rig.csv = std::fopen(cfg.telemetry.csv_path.c_str(), "w");
    if (rig.csv == nullptr) return fail(kExitUsage, {"", "", "cannot write " + cfg.telemetry.csv_path});
    cycle::write_csv_header(rig.csv);
  }
  rig.cc = std::make_unique<cycle::ControlCycle>(cfg, *rig.model, *rig.master, *rig.master);
  rig.ring = std::make_unique<cycle::TelemetryRing>();
  rig.timing = std::make_unique<executive::Timing>();
  return kGoOn;
}

executive::ExitPolicy exit_policy(const cycle::Config& cfg, const hal::ScaledClock& clock) {
  executive::ExitPolicy p;
  p.duration_s = cfg.duration_s;
  p.on_arrival = cfg.exit_on_arrival;
  p.settle_s = cfg.settle_s;
  if (cfg.duration_s > 0.0) {
    // A timed run that never gets going: a minute of wall time beyond its duration.
    p.startup_limit_s = cfg.duration_s + clock.scene_s(60.0);
    // Unattended (e2e: a duration and exit on arrival): a latched stop ends it after half a second.
    if (cfg.exit_on_arrival) p.fault_stop_linger_s = 0.5;
  }
  return p;
}

}  // namespace firmware::app
