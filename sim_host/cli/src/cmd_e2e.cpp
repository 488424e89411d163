// ivpf-sim e2e: the whole system on a CAN bus, as separate processes: the six emulated drives
// (e2e-drives, starting at the scenario's pose with its acceleration limit), the obstacle sensor
// (e2e-sensor, the scenario's obstacles at 30 Hz) and the firmware (ivpf-fw, configured with the
// scenario's target and controller parameters). The metrics come from the firmware's telemetry
// (joint feedback per cycle) measured against the scenario's true obstacles, in the format of
// `ivpf-sim run`; --compare also runs the in-process simulation and checks the tolerances of
// docs/firmware.md. This file starts and stops the processes; the drive and sensor loops are
// those of `ivpf-sim drives` and `ivpf-sim sensor` (drive_loop.hpp, sensor_loop.hpp), the files
// and the metrics are e2e.hpp's.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "e2e.hpp"
#include "sim/report/result_json.hpp"
#include "sim/standins/drive_emulator.hpp"
#include "sim/standins/drive_loop.hpp"
#include "sim/standins/sensor_loop.hpp"
#include "sim/scenario.hpp"
#include "sim/sitl/simulation.hpp"

extern char** environ;

namespace sim::cli {
namespace {

struct E2eOptions {
  std::string scenario;
  std::string fw;        // path of ivpf-fw (default: next to ivpf-sim)
  std::string workdir;   // where the config, telemetry and logs go (default: a temp dir)
  FirmwareRunOptions firmware;  // the bus, time_scale (> 1 in a slow VM: docs/firmware.md, "Timing"), watchdog
  double sensor_rate = 0.0;  // 0: the scenario's simulation.sensor_rate
  double duration = 0.0;    // > 0: overrides the scenario's duration (both runs)
  bool compare = false;
  bool json = false;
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
    char msg[128];
    std::fprintf(stderr, "ivpf-sim e2e: cannot start %s: %s\n", argv[0], strerror_r(e, msg, sizeof msg));
    return -1;
  }
  return pid;
}

// The stand-ins e2e starts (hidden subcommands): the scenario, the interface, how long and how
// much slower than real time; the sensor's rate.
struct StandInOptions {
  std::string scenario;
  std::string can = "vcan0";
  double duration = 0.0;
  double time_scale = 1.0;
  double rate = 0.0;  // e2e-sensor (0: the scenario's simulation.sensor_rate)
  bool commands = false;  // e2e-drives: fault injection on stdin (fault N KIND | clear N | quit)
};
using StandIn = Command<StandInOptions>;

StandIn add_stand_in(CLI::App& app, int& exit_code, const std::string& name, int (*run)(const StandInOptions&),
                     const std::string& description) {
  const StandIn c = add_command<StandInOptions>(app, exit_code, name, run, description);
  c.app->group("");
  c.app->add_option("scenario", c.options->scenario)->required();
  c.app->add_option("--can", c.options->can);
  c.app->add_option("--duration", c.options->duration);
  c.app->add_option("--time-scale", c.options->time_scale);
  return c;
}

// --- e2e-drives: the drive loop with the scenario's start pose and acceleration limit ---------
int run_drives(const StandInOptions& in) {
  Scenario s;
  if (!standins::load_sensor_scenario("ivpf-sim e2e-drives", in.scenario, s)) return kExitUsage;
  std::array<double, standins::DriveBank::kDrives> q0{};
  for (int j = 0; j < standins::DriveBank::kDrives; ++j) q0[static_cast<std::size_t>(j)] = s.start_q[j];
  auto bank = std::make_unique<standins::DriveBank>(1, j2n6s200_plant_limits(s.max_accel), q0);
  standins::DriveLoopOptions o;
  o.who = "ivpf-sim e2e-drives";
  o.can = in.can;
  o.duration_s = in.duration;
  o.time_scale = in.time_scale;  // the drives in scene time, as the firmware
  o.poll_ms = 2;
  o.commands_on_stdin = in.commands;
  return standins::run_drive_loop(*bank, o);
}

// --- e2e-sensor: the sensor loop, the obstacles held at t = 0 until the first motion command --
// (the firmware's first running cycle): the sensor's clock and the firmware's control time agree
// to within one step.
int run_sensor(const StandInOptions& in) {
  Scenario s;
  if (!standins::load_sensor_scenario("ivpf-sim e2e-sensor", in.scenario, s)) return kExitUsage;
  standins::SensorLoopOptions o;
  o.who = "ivpf-sim e2e-sensor";
  o.can = in.can;
  o.rate_hz = in.rate > 0.0 ? in.rate : s.sensor_rate;
  o.duration_s = in.duration;
  o.time_scale = in.time_scale;
  o.wait_for_motion = true;
  return standins::run_sensor_loop(s, o);
}

// The firmware's exit status (-1: it did not start) after the stand-ins were stopped.
int run_processes(const E2eOptions& o, const Scenario& s, const std::string& cfg, const std::string& fw,
                  const std::string& summary) {
  const std::string me = self_exe();
  const std::string& can = o.firmware.can;
  const std::string limit = std::to_string(s.duration * o.firmware.time_scale + 60.0);
  const pid_t drives = spawn({me, "e2e-drives", o.scenario, "--can", can, "--duration", limit, "--time-scale",
                              std::to_string(o.firmware.time_scale)},
                             true);
  const pid_t sensor =
      spawn({me, "e2e-sensor", o.scenario, "--can", can, "--rate", std::to_string(o.sensor_rate), "--duration", limit,
             "--time-scale", std::to_string(o.firmware.time_scale)},
            true);
  ::usleep(200000);  // the stand-ins are listening before the firmware resets the bus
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
  return fw_status;
}

int run_e2e(const E2eOptions& o) {
  Scenario s;
  if (!standins::load_sensor_scenario("ivpf-sim e2e", o.scenario, s)) return kExitUsage;
  if (!s.targets.empty()) {
    // The firmware's configuration holds one target; a task's goals go over its command socket
    // (ivpf-ctl queue), which this run does not drive yet.
    std::fprintf(stderr, "ivpf-sim e2e: %s: a task (targets:) does not run on the bus yet; use ivpf-sim run\n",
                 o.scenario.c_str());
    return kExitUsage;
  }
  if (o.duration > 0.0) s.duration = o.duration;
  if (o.sensor_rate > 0.0) s.sensor_rate = o.sensor_rate;  // both runs and the firmware's declaration
  std::string dir = o.workdir;
  if (dir.empty()) {
    char tmpl[] = "/tmp/ivpf-e2e.XXXXXX";
    if (::mkdtemp(tmpl) == nullptr) {
      std::fprintf(stderr, "ivpf-sim e2e: cannot create a temporary directory\n");
      return kExitFailure;
    }
    dir = tmpl;
  }
  const std::string cfg = write_firmware_config(s, o.firmware, dir);
  if (cfg.empty()) {
    std::fprintf(stderr, "ivpf-sim e2e: cannot write the firmware configuration in %s\n", dir.c_str());
    return kExitFailure;
  }
  const std::string fw = o.fw.empty() ? self_dir() + "/ivpf-fw" : o.fw;
  if (::access(fw.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "ivpf-sim e2e: firmware %s not found (build ivpf-fw or give --fw)\n", fw.c_str());
    return kExitUsage;
  }
  std::fprintf(stderr, "ivpf-sim e2e: %s on %s: drives, sensor and firmware as separate processes (work dir %s)\n",
               s.name.c_str(), o.firmware.can.c_str(), dir.c_str());
  const std::string summary = dir + "/summary.json";
  const int fw_status = run_processes(o, s, cfg, fw, summary);
  if (fw_status != 0) {
    std::fprintf(stderr, "ivpf-sim e2e: the firmware ended with exit status %d\n", fw_status);
  }
  std::vector<TelemetryRow> rows;
  if (const hal::Result<> read = read_telemetry(dir + "/telemetry.csv", rows); !read) {
    std::fprintf(stderr, "ivpf-sim e2e: %s\n", read.message().c_str());
    return kExitFailure;
  }
  RunResult r = metrics_from_telemetry(s, rows);
  std::string timing;
  {
    std::ifstream f(summary);
    std::getline(f, timing);
  }
  if (fw_status != 0) r.metrics.note = "firmware exit status " + std::to_string(fw_status);
  const std::string mj = report::metrics_json(r);
  if (o.json) {
    std::printf("{\"e2e\":%s,\"firmware\":%s}\n", mj.c_str(), timing.empty() ? "null" : timing.c_str());
  } else {
    std::printf("e2e metrics:   %s\nfirmware:      %s\n", mj.c_str(), timing.c_str());
  }
  // The run itself succeeds when the firmware ran to its end (arrival is the controller's
  // business and is compared, not required: the parameters are the scenario's).
  int rc = fw_status == 0 ? kExitOk : kExitFailure;
  if (o.compare) {
    sitl::RunOptions ro;
    ro.record = false;
    const RunResult ref = sitl::run_controller(s, Planner::kIvpf, ro);
    std::printf("in-process:    %s\n", report::metrics_json(ref).c_str());
    if (!compare_with_in_process(r.metrics, ref.metrics, stdout)) rc = kExitFailure;
  }
  return rc;
}

}  // namespace

void add_e2e_command(CLI::App& app, int& exit_code) {
  const auto [c, o] = add_command<E2eOptions>(
      app, exit_code, "e2e", run_e2e,
      "End to end on a CAN bus: starts the drive emulator, the sensor and ivpf-fw as separate\n"
      "processes, runs the scenario, reports the metrics of `ivpf-sim run` from the firmware's\n"
      "telemetry and its cycle timing (docs/firmware.md).");
  c->add_option("scenario", o->scenario, "Scenario YAML")->required();
  add_can_option(*c, o->firmware.can);
  c->add_option("--fw", o->fw, "ivpf-fw executable (default: next to ivpf-sim)");
  c->add_option("--workdir", o->workdir, "Directory for the firmware config, telemetry and summary");
  c->add_flag("--compare", o->compare, "Also run the in-process simulation and check the tolerances");
  c->add_flag("--json", o->json, "One JSON line: {\"e2e\": metrics, \"firmware\": summary}");
  c->add_option("--overrun-gap-periods", o->firmware.overrun_gap_periods, "Firmware watchdog: longest tolerated cycle gap")
      ->capture_default_str();
  c->add_option("--overrun-fault-cycles", o->firmware.overrun_fault_cycles, "Firmware watchdog: overruns in a row")
      ->capture_default_str();
  c->add_option("--feedback-missing-cycles", o->firmware.feedback_missing_cycles,
                "Firmware watchdog: cycles without a drive's feedback")
      ->capture_default_str();
  c->add_option("--sensor-rate", o->sensor_rate,
                "Sensor publication rate (Hz; default the scenario's simulation.sensor_rate, as its other sensor keys)");
  c->add_option("--time-scale", o->firmware.time_scale, "Run every process this many times slower (slow VMs)")
      ->capture_default_str();
  c->add_option("--duration", o->duration, "Override the scenario's duration (s, both runs)");

  const StandIn drives = add_stand_in(app, exit_code, "e2e-drives", run_drives, "(for e2e) six drives at the scenario's start pose");
  drives.app->add_flag("--commands", drives.options->commands, "Fault injection on stdin: fault N KIND | clear N | quit");
  const StandIn sensor = add_stand_in(app, exit_code, "e2e-sensor", run_sensor,
                                      "(for e2e) the scenario's obstacles from the first motion command");
  sensor.app->add_option("--rate", sensor.options->rate);
}

}  // namespace sim::cli
