// ivpf-sim e2e: the whole system on a CAN bus, as separate processes: the six emulated drives
// (e2e-drives, starting at the scenario's pose with its acceleration limit), the obstacle sensor
// (e2e-sensor, the scenario's obstacles at 30 Hz) and the firmware (ivpf-fw, configured with the
// scenario's target and controller parameters). The metrics come from the firmware's telemetry
// (joint feedback per cycle) measured against the scenario's true obstacles, in the format of
// `ivpf-sim run`; --compare also runs the in-process simulation and checks the tolerances of
// docs/firmware.md.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "can/mapping.hpp"
#include "can_io.hpp"
#include "commands.hpp"
#include "firmware/config.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "sim/drive_emulator.hpp"
#include "sim/scenario.hpp"
#include "sim/sensor.hpp"
#include "sim/simulation.hpp"

extern char** environ;

namespace sim::cli {
namespace {

struct E2eOptions {
  std::string scenario;
  std::string can = "vcan0";
  std::string fw;        // path of ivpf-fw (default: next to ivpf-sim)
  std::string workdir;   // where the config, telemetry and logs go (default: a temp dir)
  bool compare = false;
  bool json = false;
  double overrun_gap_periods = 4.0;  // the firmware defaults
  int overrun_fault_cycles = 3;
  double sensor_rate = 30.0;
  double time_scale = 1.0;  // > 1 in a slow VM: docs/firmware.md, "Timing"
  double duration = 0.0;    // > 0: overrides the scenario's duration (both runs)
};

std::string self_dir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = '\0';
  std::string p(buf);
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? "." : p.substr(0, slash);
}

std::string self_exe() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "ivpf-sim";
  buf[n] = '\0';
  return buf;
}

pid_t spawn(const std::vector<std::string>& args, bool null_stdin) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (null_stdin) posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = -1;
  const int e = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (e != 0) {
    std::fprintf(stderr, "ivpf-sim e2e: cannot start %s: %s\n", argv[0], std::strerror(e));
    return -1;
  }
  return pid;
}

bool load(const std::string& path, Scenario& s) {
  std::string err;
  if (!load_scenario(path, s, err)) {
    std::fprintf(stderr, "ivpf-sim e2e: %s\n", err.c_str());
    return false;
  }
  if (s.obstacles.size() > static_cast<std::size_t>(hal::kMaxObstacles)) {
    std::fprintf(stderr, "ivpf-sim e2e: %s: at most %d obstacles fit the sensor frames\n", path.c_str(), hal::kMaxObstacles);
    return false;
  }
  return true;
}

// --- e2e-drives ------------------------------------------------------------------------------
int run_drives(const std::string& path, const std::string& ifname, double duration, double scale) {
  Scenario s;
  if (!load(path, s)) return kExitUsage;
  can::Socket sock;
  can::SocketOptions opts;
  opts.error_frames = false;
  if (!sock.open(ifname.c_str(), opts)) {
    std::fprintf(stderr, "ivpf-sim e2e-drives: %s: %s\n", ifname.c_str(), sock.error());
    return kExitFailure;
  }
  can::CandumpLog log{nullptr, ifname.c_str()};
  SocketSink sink{sock, log};
  install_stop_handlers();
  const auto limits = j2n6s200_plant_limits(s.max_accel);
  auto drives = std::make_unique<std::array<DriveEmulator, hal::kJoints>>();
  for (int j = 0; j < hal::kJoints; ++j) {
    (*drives)[static_cast<std::size_t>(j)] =
        DriveEmulator(static_cast<std::uint8_t>(j + 1), limits[static_cast<std::size_t>(j)], s.start_q[j]);
  }
  hal::SteadyClock wall;
  const hal::ScaledClock clock{wall, scale};  // the drives in scene time, as the firmware
  const std::uint64_t t0 = wall.now_us();
  for (auto& d : *drives) d.power_on(clock.now_us(), sink);
  while (g_stop == 0) {
    if (duration > 0.0 && static_cast<double>(wall.now_us() - t0) * 1e-6 >= duration) break;
    pollfd p{sock.fd(), POLLIN, 0};
    ::poll(&p, 1, 2);
    can::Frame f;
    std::uint64_t stamp = 0;
    while (sock.receive(f, stamp, 0) == can::RecvResult::kFrame) {
      const std::uint64_t t = clock.now_us();
      for (auto& d : *drives) d.on_frame(f, t, sink);
    }
    for (auto& d : *drives) d.process(clock.now_us(), sink);
    sock.flush();
  }
  return kExitOk;
}

// --- e2e-sensor ------------------------------------------------------------------------------
// Publishes the obstacles at t = 0 until the first non-zero velocity command (the firmware's first
// running cycle), then as they move: the sensor's clock and the firmware's control time agree to
// within one step.
int run_sensor(const std::string& path, const std::string& ifname, double rate, double duration, double scale) {
  Scenario s;
  if (!load(path, s)) return kExitUsage;
  can::Socket sock;
  can::SocketOptions opts;
  opts.filters[0] = {can::co::kRpdo1Base, 0x7F8};  // 0x200-0x207: the drives' RPDO1
  opts.filter_count = 1;
  opts.error_frames = false;
  if (!sock.open(ifname.c_str(), opts)) {
    std::fprintf(stderr, "ivpf-sim e2e-sensor: %s: %s\n", ifname.c_str(), sock.error());
    return kExitFailure;
  }
  can::CandumpLog log{nullptr, ifname.c_str()};
  SocketSink sink{sock, log};
  install_stop_handlers();
  hal::SteadyClock wall;
  const hal::ScaledClock clock{wall, scale};  // scene time, as the firmware's
  std::uint64_t t_start = 0;
  std::uint64_t wall_start = 0;
  const auto period_us = static_cast<std::uint64_t>(1e6 / rate);
  std::uint64_t next_us = clock.now_us();
  std::uint8_t seq = 0;
  while (g_stop == 0) {
    can::Frame f;
    std::uint64_t stamp = 0;
    while (t_start == 0 && sock.receive(f, stamp, 0) == can::RecvResult::kFrame) {
      std::uint8_t node = 0;
      can::map::Rpdo1 r{};
      if (can::map::decode_rpdo1(f, node, r) == can::co::Status::kOk && r.target_velocity != 0) {
        t_start = clock.now_us();
        wall_start = wall.now_us();
        std::fprintf(stderr, "ivpf-sim e2e-sensor: first motion command seen: obstacles start moving\n");
      }
    }
    const std::uint64_t now = clock.now_us();
    const double t = t_start == 0 ? 0.0 : static_cast<double>(now - t_start) * 1e-6;
    if (duration > 0.0 && t_start != 0 && static_cast<double>(wall.now_us() - wall_start) * 1e-6 > duration) break;
    if (now >= next_us) {
      int count = 0;
      for (const auto& o : s.obstacles) {
        can::Frame frames[4];
        // Velocities in scene time (m per scene second), as the controller uses them: the
        // firmware's tracker extrapolates over ages in its clock's scene time.
        const hal::Obstacle h = sensor_obstacle(o, t);
        const int n = can::map::encode_obstacle(count, seq, h, frames);
        if (n == 0) continue;
        for (int k = 0; k < n; ++k) sink.send(frames[k]);
        ++count;
      }
      sink.send(can::map::encode_obstacle_end(seq, static_cast<std::uint8_t>(count), static_cast<std::uint32_t>(t * 1000.0)));
      ++seq;
      sock.flush();
      next_us += period_us;
      if (next_us < now) next_us = now + period_us;
    }
    if (t_start == 0) {
      pollfd p{sock.fd(), POLLIN, 0};
      ::poll(&p, 1, 1);  // notice the first command within a millisecond
    } else {
      clock.sleep_until_us(next_us);
    }
  }
  return kExitOk;
}

// --- metrics from the firmware's telemetry ----------------------------------------------------
struct Row {
  double t = 0.0;
  int state = 0;
  kinematics::JointVector q = kinematics::JointVector::Zero();
  kinematics::JointVector v = kinematics::JointVector::Zero();
  kinematics::JointVector qd = kinematics::JointVector::Zero();
};

bool read_telemetry(const std::string& path, std::vector<Row>& rows, std::string& err) {
  std::ifstream f(path);
  if (!f) {
    err = path + ": cannot read";
    return false;
  }
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::vector<double> c;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) c.push_back(std::strtod(item.c_str(), nullptr));
    if (c.size() < 29) continue;
    Row r;
    r.t = c[2];
    r.state = static_cast<int>(c[3]);
    for (int j = 0; j < 6; ++j) {
      r.q[j] = c[static_cast<std::size_t>(5 + j)];
      r.v[j] = c[static_cast<std::size_t>(11 + j)];
      r.qd[j] = c[static_cast<std::size_t>(23 + j)];
    }
    rows.push_back(r);
  }
  return true;
}

// The same bookkeeping as the in-process simulator's (simulation.cpp), over measured rows.
RunResult metrics_from(const Scenario& s, const std::vector<Row>& rows) {
  RunResult res;
  res.scenario = s.name;
  res.planner = Planner::kIvpf;
  Metrics& m = res.metrics;
  const kinematics::Model robot = kinematics::j2n6s200(s.hand);
  kinematics::Data kin;
  const int ia = find_obstacle(s, s.obstacle_a);
  const int ib = find_obstacle(s, s.obstacle_b);
  const double inf = std::numeric_limits<double>::infinity();
  m.min_d1_m = m.min_d2_m = m.min_distance_m = inf;
  const double dt = 1.0 / s.control_rate;
  std::vector<double> per;
  Vec3 prev_ee = Vec3::Zero();
  bool have_prev = false;
  kinematics::JointVector v1 = kinematics::JointVector::Zero(), v2 = v1;
  int nvel = 0;
  bool started = false;
  for (const Row& r : rows) {
    if (!started && r.state != 1) continue;  // before the first running cycle
    started = true;
    kinematics::forward_kinematics(robot, r.q, kin);
    const Vec3 ee = kinematics::tool_pose(kin).translation();
    const double dmin = arm_obstacle_distance(s, robot, r.q, r.t, &per);
    const double d0 = (s.target.position - ee).norm();
    const double d1 = ia >= 0 ? per[static_cast<std::size_t>(ia)] : inf;
    const double d2 = ib >= 0 ? per[static_cast<std::size_t>(ib)] : inf;
    m.min_d1_m = std::min(m.min_d1_m, d1);
    m.min_d2_m = std::min(m.min_d2_m, d2);
    m.min_distance_m = std::min(m.min_distance_m, dmin);
    if (dmin <= 0.0 && !m.collision) {
      m.collision = true;
      m.collision_time_s = r.t;
      for (std::size_t j = 0; j < per.size(); ++j) {
        if (per[j] <= 0.0) {
          m.collision_with = s.obstacles[j].name;
          break;
        }
      }
    }
    if (have_prev) m.path_length_m += (ee - prev_ee).norm();
    m.peak_joint_speed = std::max(m.peak_joint_speed, r.v.cwiseAbs().maxCoeff());
    if (nvel >= 2) m.jerk_cost += ((r.v - 2.0 * v1 + v2) / (dt * dt)).squaredNorm() * dt;
    v2 = v1;
    v1 = r.v;
    ++nvel;
    prev_ee = ee;
    have_prev = true;
    m.final_d0_m = d0;
    if (!m.arrived && d0 < s.tolerance) {
      m.arrived = true;
      m.time_s = r.t;
    }
    Sample smp;
    smp.t = r.t;
    smp.q = r.q;
    smp.qdot = r.qd;
    smp.ee = ee;
    smp.d0 = d0;
    smp.d1 = d1;
    smp.d2 = d2;
    smp.d_min = dmin;
    res.series.push_back(smp);
  }
  return res;
}

struct Check {
  const char* name;
  double e2e;
  double sim;
  double tol;
};

std::string write_config(const Scenario& s, const E2eOptions& o, const std::string& dir) {
  std::ostringstream y;
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  y << "# written by ivpf-sim e2e from " << s.file << "\n";
  y << "can: " << o.can << "\ntime_scale: " << num(o.time_scale) << "\nrate_hz: " << num(s.control_rate) << "\nduration_s: " << num(s.duration)
    << "\nexit_on_arrival: true\nsettle_s: " << num(s.settle_time)
    << "\nhand: " << (s.hand == kinematics::HandModel::kFine ? "fine" : "coarse") << "\n";
  y << "target:\n  position: [" << num(s.target.position.x()) << ", " << num(s.target.position.y()) << ", "
    << num(s.target.position.z()) << "]\n";
  if (s.target.has_orientation) {
    const auto& q = s.target.orientation;
    y << "  orientation: [" << num(q.w()) << ", " << num(q.x()) << ", " << num(q.y()) << ", " << num(q.z()) << "]\n";
  }
  y << "  tolerance: " << num(s.tolerance) << "\n";
  y << "ivpf:\n" << firmware::ivpf_parameters_yaml(s.params, "  ");
  y << "safety:\n";
  for (const char* const* n = ivpf::safety_parameter_names(); *n != nullptr; ++n) {
    double v = 0.0;
    ivpf::get_safety_parameter(s.safety, *n, v);
    if (std::string(*n) == "enabled") {
      y << "  enabled: " << (v != 0.0 ? "true" : "false") << "\n";
    } else {
      y << "  " << *n << ": " << num(v) << "\n";
    }
  }
  y << "watchdog:\n  overrun_max_gap_periods: " << num(o.overrun_gap_periods)
    << "\n  overrun_fault_cycles: " << o.overrun_fault_cycles << "\n  startup_timeout_s: 10\n";
  y << "telemetry:\n  csv: " << dir << "/telemetry.csv\n";
  const std::string path = dir + "/firmware.yaml";
  std::ofstream f(path);
  f << y.str();
  return f ? path : std::string();
}

int run_e2e(const E2eOptions& o) {
  Scenario s;
  if (!load(o.scenario, s)) return kExitUsage;
  if (o.duration > 0.0) s.duration = o.duration;
  std::string dir = o.workdir;
  if (dir.empty()) {
    char tmpl[] = "/tmp/ivpf-e2e.XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) {
      std::fprintf(stderr, "ivpf-sim e2e: cannot create a temporary directory\n");
      return kExitFailure;
    }
    dir = tmpl;
  }
  const std::string cfg = write_config(s, o, dir);
  if (cfg.empty()) {
    std::fprintf(stderr, "ivpf-sim e2e: cannot write the firmware configuration in %s\n", dir.c_str());
    return kExitFailure;
  }
  const std::string fw = o.fw.empty() ? self_dir() + "/ivpf-fw" : o.fw;
  if (::access(fw.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "ivpf-sim e2e: firmware %s not found (build ivpf-fw or give --fw)\n", fw.c_str());
    return kExitUsage;
  }
  const std::string me = self_exe();
  const std::string limit = std::to_string(s.duration * o.time_scale + 60.0);
  std::fprintf(stderr, "ivpf-sim e2e: %s on %s: drives, sensor and firmware as separate processes (work dir %s)\n",
               s.name.c_str(), o.can.c_str(), dir.c_str());
  const pid_t drives = spawn({me, "e2e-drives", o.scenario, "--can", o.can, "--duration", limit, "--time-scale",
                              std::to_string(o.time_scale)},
                             true);
  const pid_t sensor =
      spawn({me, "e2e-sensor", o.scenario, "--can", o.can, "--rate", std::to_string(o.sensor_rate), "--duration", limit,
             "--time-scale", std::to_string(o.time_scale)},
            true);
  ::usleep(200000);  // the stand-ins are listening before the firmware resets the bus
  const std::string summary = dir + "/summary.json";
  const pid_t firmware = spawn({fw, "--config", cfg, "--summary", summary}, true);
  int fw_status = -1;
  if (firmware > 0) {
    int st = 0;
    ::waitpid(firmware, &st, 0);
    fw_status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  }
  for (pid_t p : {drives, sensor}) {
    if (p > 0) {
      ::kill(p, SIGTERM);
      ::waitpid(p, nullptr, 0);
    }
  }
  if (fw_status != 0) {
    std::fprintf(stderr, "ivpf-sim e2e: the firmware ended with exit status %d\n", fw_status);
  }
  std::vector<Row> rows;
  std::string err;
  if (!read_telemetry(dir + "/telemetry.csv", rows, err)) {
    std::fprintf(stderr, "ivpf-sim e2e: %s\n", err.c_str());
    return kExitFailure;
  }
  RunResult r = metrics_from(s, rows);
  std::string timing;
  {
    std::ifstream f(summary);
    std::getline(f, timing);
  }
  if (fw_status != 0) r.metrics.note = "firmware exit status " + std::to_string(fw_status);
  const std::string mj = metrics_json(r);
  if (o.json) {
    std::printf("{\"e2e\":%s,\"firmware\":%s}\n", mj.c_str(), timing.empty() ? "null" : timing.c_str());
  } else {
    std::printf("e2e metrics:   %s\nfirmware:      %s\n", mj.c_str(), timing.c_str());
  }
  // The run itself succeeds when the firmware ran to its end (arrival is the controller's
  // business and is compared, not required: the parameters are the scenario's).
  int rc = fw_status == 0 ? kExitOk : kExitFailure;
  if (o.compare) {
    RunOptions ro;
    ro.record = false;
    const RunResult ref = run_controller(s, Planner::kIvpf, ro);
    const Metrics& a = r.metrics;
    const Metrics& b = ref.metrics;
    std::printf("in-process:    %s\n", metrics_json(ref).c_str());
    // Tolerances (docs/firmware.md): 5 mm on distances, 0.1 s / 3 % on times and path lengths.
    // The firmware's separation monitor may scale commands down where the in-process run has
    // none; its effect stays inside these.
    const Check checks[] = {
        {"time_s", a.time_s, b.time_s, std::max(0.1, 0.03 * b.time_s)},
        {"min_d1_m", a.min_d1_m, b.min_d1_m, 0.005},
        {"min_d2_m", a.min_d2_m, b.min_d2_m, 0.005},
        {"min_distance_m", a.min_distance_m, b.min_distance_m, 0.005},
        {"final_d0_m", a.final_d0_m, b.final_d0_m, 0.005},
        {"path_length_m", a.path_length_m, b.path_length_m, std::max(0.01, 0.03 * b.path_length_m)},
        {"peak_joint_speed", a.peak_joint_speed, b.peak_joint_speed, 0.02},
    };
    bool ok = a.arrived == b.arrived && a.collision == b.collision;
    std::printf("compare: arrived %s/%s, collision %s/%s%s\n", a.arrived ? "yes" : "no", b.arrived ? "yes" : "no",
                a.collision ? "yes" : "no", b.collision ? "yes" : "no", ok ? "" : "  MISMATCH");
    for (const Check& c : checks) {
      const bool finite = std::isfinite(c.e2e) && std::isfinite(c.sim);
      const bool pass = finite ? std::abs(c.e2e - c.sim) <= c.tol : (std::isfinite(c.e2e) == std::isfinite(c.sim));
      ok = ok && pass;
      std::printf("compare: %-17s e2e %-10.5g in-process %-10.5g |diff| %-9.3g tolerance %-7.3g %s\n", c.name, c.e2e,
                  c.sim, finite ? std::abs(c.e2e - c.sim) : 0.0, c.tol, pass ? "ok" : "OUT");
    }
    std::printf("compare: jerk_cost e2e %.4g in-process %.4g (not compared: the drives report velocity in 0.1 mrad/s)\n",
                a.jerk_cost, b.jerk_cost);
    std::printf("compare: %s\n", ok ? "e2e matches the in-process simulation within the tolerances" : "OUTSIDE the tolerances");
    if (!ok) rc = kExitFailure;
  }
  return rc;
}

}  // namespace

void add_e2e_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<E2eOptions>();
  CLI::App* c = app.add_subcommand(
      "e2e",
      "End to end on a CAN bus: starts the drive emulator, the sensor and ivpf-fw as separate\n"
      "processes, runs the scenario, reports the metrics of `ivpf-sim run` from the firmware's\n"
      "telemetry and its cycle timing (docs/firmware.md).");
  c->add_option("scenario", o->scenario, "Scenario YAML")->required();
  c->add_option("--can", o->can, "CAN interface")->capture_default_str();
  c->add_option("--fw", o->fw, "ivpf-fw executable (default: next to ivpf-sim)");
  c->add_option("--workdir", o->workdir, "Directory for the firmware config, telemetry and summary");
  c->add_flag("--compare", o->compare, "Also run the in-process simulation and check the tolerances");
  c->add_flag("--json", o->json, "One JSON line: {\"e2e\": metrics, \"firmware\": summary}");
  c->add_option("--overrun-gap-periods", o->overrun_gap_periods, "Firmware watchdog: longest tolerated cycle gap")
      ->capture_default_str();
  c->add_option("--overrun-fault-cycles", o->overrun_fault_cycles, "Firmware watchdog: overruns in a row")
      ->capture_default_str();
  c->add_option("--sensor-rate", o->sensor_rate, "Sensor publication rate (Hz)")->capture_default_str();
  c->add_option("--time-scale", o->time_scale, "Run every process this many times slower (slow VMs)")
      ->capture_default_str();
  c->add_option("--duration", o->duration, "Override the scenario's duration (s, both runs)");
  c->callback([o, &exit_code]() { exit_code = run_e2e(*o); });

  auto d = std::make_shared<std::pair<std::string, std::string>>("", "vcan0");
  auto dd = std::make_shared<std::array<double, 2>>(std::array<double, 2>{0.0, 1.0});
  CLI::App* dc = app.add_subcommand("e2e-drives", "(for e2e) six drives at the scenario's start pose");
  dc->group("");
  dc->add_option("scenario", d->first)->required();
  dc->add_option("--can", d->second);
  dc->add_option("--duration", (*dd)[0]);
  dc->add_option("--time-scale", (*dd)[1]);
  dc->callback([d, dd, &exit_code]() { exit_code = run_drives(d->first, d->second, (*dd)[0], (*dd)[1]); });

  auto sn = std::make_shared<std::pair<std::string, std::string>>("", "vcan0");
  auto sr = std::make_shared<std::array<double, 3>>(std::array<double, 3>{30.0, 0.0, 1.0});
  CLI::App* sc = app.add_subcommand("e2e-sensor", "(for e2e) the scenario's obstacles from the first motion command");
  sc->group("");
  sc->add_option("scenario", sn->first)->required();
  sc->add_option("--can", sn->second);
  sc->add_option("--rate", (*sr)[0]);
  sc->add_option("--duration", (*sr)[1]);
  sc->add_option("--time-scale", (*sr)[2]);
  sc->callback([sn, sr, &exit_code]() { exit_code = run_sensor(sn->first, sn->second, (*sr)[0], (*sr)[1], (*sr)[2]); });
}

}  // namespace sim::cli
