// ivpf-sim e2e: the whole system on a CAN bus, as separate processes: the six emulated drives
// (e2e-drives, starting at the scenario's pose with its acceleration limit), the obstacle sensor
// (e2e-sensor, the scenario's obstacles at 30 Hz) and the firmware (ivpf-fw, configured with the
// scenario's target and controller parameters). The metrics come from the firmware's telemetry
// (joint feedback per cycle) measured against the scenario's true obstacles, in the format of
// `ivpf-sim run`; --compare also runs the in-process simulation and checks the tolerances of
// docs/firmware.md. A task (targets:) runs as an operator would run it: the firmware starts
// without a target, holding, and `ivpf-ctl queue FILE --wait` hands it the goals over its command
// socket and reports each goal's events; the run ends when the task does. This file starts and
// stops the processes; the drive and sensor loops are those of `ivpf-sim drives` and `ivpf-sim
// sensor` (drive_loop.hpp, sensor_loop.hpp), the files and the metrics are e2e.hpp's.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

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
  std::string ctl;       // path of ivpf-ctl, for a task (default: next to ivpf-sim)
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

// ivpf-ctl: --ctl, or next to ivpf-sim (the build's bin/, the VM's /tests).
std::string ctl_path(const E2eOptions& o) { return o.ctl.empty() ? self_dir() + "/ivpf-ctl" : o.ctl; }

// Starts args[0] with args; stdin from /dev/null when `null_stdin`, stdout and stderr into the
// files named (empty: inherited). -1 when it cannot be started.
pid_t spawn(const std::vector<std::string>& args, bool null_stdin, const std::string& out = "",
            const std::string& err = "") {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (null_stdin) posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  if (!out.empty()) posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!err.empty()) posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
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

int exit_status(int st) { return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st); }

// The exit status of child `pid` if it has ended (reaped), else -1.
int reap(pid_t pid) {
  int st = 0;
  if (::waitpid(pid, &st, WNOHANG) != pid) return -1;
  return exit_status(st);
}

int wait_for(pid_t pid) {
  int st = 0;
  if (::waitpid(pid, &st, 0) != pid) return -1;
  return exit_status(st);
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

// A task's processes' outcome: the firmware's and ivpf-ctl's exit statuses, what ended it early.
struct TaskRun {
  int ctl_status = -1;  // ivpf-ctl queue --wait (-1: not started); kCtl* of firmware/ctl/ctl.hpp
  std::string why;      // why the goals never went in, or the backstop that ended the run
};

using Clock = std::chrono::steady_clock;

double wall_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool is_socket(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode);
}

// A task's goals while the firmware runs: waits until the firmware answers `status` on its
// socket (the cycle has run: a goal can be checked), then `ivpf-ctl --json queue FILE --wait`
// with its lines in dir/ctl.jsonl. The task ends when ivpf-ctl does: after every arrival the
// firmware ends itself (exit on arrival, settle_s later); after a refusal, an abandonment or a
// stop e2e ends it (SIGTERM: quit). The firmware ending first (its duration) ends ivpf-ctl (the
// socket closes). Backstops in wall time: the start-up, and the task's duration in scene time.
// Returns the firmware's exit status.
int run_task(const E2eOptions& o, const Scenario& s, pid_t firmware, const std::string& ctl, const std::string& dir,
             const std::string& goals, TaskRun& run) {
  const std::string sock = task_socket_path(dir);
  const double scale = o.firmware.time_scale;
  const Clock::time_point t0 = Clock::now();
  // The firmware's start-up timeout (10 s of scene time, write_firmware_config) and a minute.
  const double ready_limit_s = 10.0 * scale + 60.0;
  int fw_status = -1;
  bool ready = false;
  while (!ready) {
    fw_status = reap(firmware);
    if (fw_status >= 0) {
      run.why = "the firmware ended before it answered on its command socket " + sock;
      return fw_status;
    }
    if (wall_since(t0) > ready_limit_s) {
      run.why = "no answer on the command socket " + sock + " within " + std::to_string(ready_limit_s) + " s";
      break;
    }
    if (is_socket(sock)) {
      const pid_t p = spawn({ctl, "--socket", sock, "--json", "status"}, true, "/dev/null", "/dev/null");
      ready = p > 0 && wait_for(p) == 0;
    }
    if (!ready) ::usleep(100000);
  }
  pid_t client = -1;
  if (ready) {
    client = spawn({ctl, "--socket", sock, "--json", "queue", goals, "--wait"}, true, dir + "/ctl.jsonl");
    if (client < 0) run.why = "cannot start " + ctl;
  }
  // Until both have ended. A process sent SIGTERM that is still there 30 s later gets SIGKILL.
  const double task_limit_s = (s.duration + kTaskHoldMarginS) * scale + 60.0;
  const Clock::time_point started = Clock::now();
  Clock::time_point ended{};     // when the first of the two ended
  Clock::time_point fw_term{};   // when the firmware was sent SIGTERM
  Clock::time_point ctl_term{};  // and ivpf-ctl
  const auto term = [](pid_t pid, Clock::time_point& at) {
    if (at == Clock::time_point{}) {
      ::kill(pid, SIGTERM);
      at = Clock::now();
    } else if (wall_since(at) > 30.0) {
      ::kill(pid, SIGKILL);
    }
  };
  if (client < 0 && fw_status < 0) {  // no task: the firmware is ended
    term(firmware, fw_term);
    ended = Clock::now();
  }
  while (fw_status < 0 || (client > 0 && run.ctl_status < 0)) {
    if (fw_status < 0) fw_status = reap(firmware);
    if (client > 0 && run.ctl_status < 0) run.ctl_status = reap(client);
    const bool ctl_done = client < 0 || run.ctl_status >= 0;
    if ((fw_status >= 0 || ctl_done) && ended == Clock::time_point{}) ended = Clock::now();
    if (fw_status < 0 && ctl_done) {
      // All arrived: the firmware's own exit, settle_s after the last arrival (and 30 s of wall
      // time); otherwise the task is over now.
      const bool arrived = run.ctl_status == 0;
      if (!arrived || fw_term != Clock::time_point{} || wall_since(ended) > s.settle_time * scale + 30.0) {
        term(firmware, fw_term);
      }
    }
    if (fw_status >= 0 && !ctl_done && (ctl_term != Clock::time_point{} || wall_since(ended) > 10.0)) {
      term(client, ctl_term);  // the socket closed and ivpf-ctl did not notice
    }
    if (fw_status < 0 && (fw_term != Clock::time_point{} || wall_since(started) > task_limit_s)) {
      if (fw_term == Clock::time_point{}) {
        run.why = "the task did not end within " + std::to_string(task_limit_s) + " s of wall time";
      }
      term(firmware, fw_term);
    }
    ::usleep(50000);
  }
  return fw_status;
}

// The firmware's exit status (-1: it did not start) after the stand-ins were stopped. A task
// (`goals` given) goes through run_task.
int run_processes(const E2eOptions& o, const Scenario& s, const std::string& cfg, const std::string& fw,
                  const std::string& summary, const std::string& goals, const std::string& dir, TaskRun& task) {
  const std::string me = self_exe();
  const std::string& can = o.firmware.can;
  const double scene = goals.empty() ? s.duration : s.duration + kTaskHoldMarginS;
  const std::string limit = std::to_string(scene * o.firmware.time_scale + 60.0);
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
    fw_status = goals.empty() ? wait_for(firmware) : run_task(o, s, firmware, ctl_path(o), dir, goals, task);
  }
  for (pid_t p : {drives, sensor}) {
    if (p > 0) {
      ::kill(p, SIGTERM);
      ::waitpid(p, nullptr, 0);
    }
  }
  return fw_status;
}

// A task's goals from ivpf-ctl's lines: the refusal or the stop by name. False when the task did
// not run (nothing to compare).
bool report_task(const Scenario& s, const std::string& dir, const TaskRun& run, TaskLog& log) {
  if (!run.why.empty()) std::fprintf(stderr, "ivpf-sim e2e: %s\n", run.why.c_str());
  std::ifstream f(dir + "/ctl.jsonl");
  if (const hal::Result<> read = parse_ctl_output(f, dir + "/ctl.jsonl", s.targets.size(), log); !read) {
    std::fprintf(stderr, "ivpf-sim e2e: ivpf-ctl's output: %s\n", read.message().c_str());
    return false;
  }
  if (!log.replied) {
    std::fprintf(stderr, "ivpf-sim e2e: the task's goals were not handed in (ivpf-ctl queue exit status %d)\n",
                 run.ctl_status);
    return false;
  }
  if (!log.accepted) {
    std::fprintf(stderr, "ivpf-sim e2e: %s: the firmware rejected the task: %s: %s\n", s.file.c_str(),
                 log.error.c_str(), log.message.c_str());
    return false;
  }
  std::fprintf(stderr, "ivpf-sim e2e: %zu goals queued over the command socket (ivpf-ctl exit status %d)\n",
               log.ids.size(), run.ctl_status);
  if (!log.stopped.empty()) std::fprintf(stderr, "ivpf-sim e2e: the firmware stopped during the task: %s\n", log.stopped.c_str());
  return true;
}

int run_e2e(const E2eOptions& o) {
  Scenario s;
  if (!standins::load_sensor_scenario("ivpf-sim e2e", o.scenario, s)) return kExitUsage;
  const bool task = !s.targets.empty();
  if (const std::string why = task_refusal(s); !why.empty()) {
    std::fprintf(stderr, "ivpf-sim e2e: %s: %s\n", o.scenario.c_str(), why.c_str());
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
  std::string goals;
  if (task) {
    if (::access(ctl_path(o).c_str(), X_OK) != 0) {
      std::fprintf(stderr, "ivpf-sim e2e: %s: a task needs ivpf-ctl; %s not found (build ivpf-ctl or give --ctl)\n",
                   o.scenario.c_str(), ctl_path(o).c_str());
      return kExitUsage;
    }
    goals = write_goals_file(s, dir);
    if (goals.empty()) {
      std::fprintf(stderr, "ivpf-sim e2e: cannot write the goals file in %s\n", dir.c_str());
      return kExitFailure;
    }
  }
  std::fprintf(stderr, "ivpf-sim e2e: %s on %s: drives, sensor and firmware as separate processes%s (work dir %s)\n",
               s.name.c_str(), o.firmware.can.c_str(), task ? ", the task's goals by ivpf-ctl" : "", dir.c_str());
  const std::string summary = dir + "/summary.json";
  TaskRun run;
  const int fw_status = run_processes(o, s, cfg, fw, summary, goals, dir, run);
  if (fw_status != 0) {
    std::fprintf(stderr, "ivpf-sim e2e: the firmware ended with exit status %d\n", fw_status);
  }
  TaskLog log;
  if (task && !report_task(s, dir, run, log)) return kExitFailure;
  std::vector<TelemetryRow> rows;
  if (const hal::Result<> read = read_telemetry(dir + "/telemetry.csv", rows); !read) {
    std::fprintf(stderr, "ivpf-sim e2e: %s\n", read.message().c_str());
    return kExitFailure;
  }
  RunResult r = metrics_from_telemetry(s, rows, task ? &log : nullptr);
  std::string timing;
  {
    std::ifstream f(summary);
    std::getline(f, timing);
  }
  if (fw_status != 0) r.metrics.note = "firmware exit status " + std::to_string(fw_status);
  // Per leg as the firmware saw it (its goal events), on the in-process run's time axis.
  for (std::size_t k = 0; k < r.metrics.legs.size() && k < log.legs.size(); ++k) {
    const LegMetrics& l = r.metrics.legs[k];
    std::printf("e2e leg %zu:     goal %d", k + 1, log.ids[k]);
    if (l.start_s < 0.0) {
      std::printf(" never started\n");
      continue;
    }
    if (l.arrived) {
      std::printf(" arrived at %.4f s, %.4f s after its start at %.4f s (firmware cycle %lld)", l.start_s + l.time_s,
                  l.time_s, l.start_s, log.legs[k].arrived_cycle);
    } else {
      std::printf(" started at %.4f s, not arrived%s%s", l.start_s, log.legs[k].abandoned.empty() ? "" : ": abandoned, ",
                  log.legs[k].abandoned.c_str());
    }
    std::printf("; min distance %.4f m, %d contacts\n", l.min_distance_m, l.contacts);
  }
  const std::string mj = report::metrics_json(r);
  if (o.json) {
    std::string tj;
    if (task) {
      nlohmann::json t{{"ctl_exit", run.ctl_status}, {"goals", log.ids}, {"stopped", nullptr}};
      if (!log.stopped.empty()) t["stopped"] = log.stopped;
      tj = ",\"task\":" + t.dump();
    }
    std::printf("{\"e2e\":%s,\"firmware\":%s%s}\n", mj.c_str(), timing.empty() ? "null" : timing.c_str(), tj.c_str());
  } else {
    std::printf("e2e metrics:   %s\nfirmware:      %s\n", mj.c_str(), timing.c_str());
  }
  // The run itself succeeds when the firmware ran to its end (arrival is the controller's
  // business and is compared, not required: the parameters are the scenario's). A task also
  // fails when a goal was abandoned or the firmware stopped in it (ivpf-ctl's 1 and 3; 4 is the
  // socket closing at the firmware's duration, whose legs are compared), or a backstop ended it.
  int rc = fw_status == 0 ? kExitOk : kExitFailure;
  if (task && (run.ctl_status == 1 || run.ctl_status == 3 || !log.stopped.empty() || !run.why.empty())) {
    rc = kExitFailure;
  }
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
      "telemetry and its cycle timing (docs/firmware.md). A task (targets:) goes to the firmware\n"
      "over its command socket by `ivpf-ctl queue FILE --wait`, each leg's arrival reported and\n"
      "(--compare) checked; a moving goal (waypoints) is refused: it would need streaming.");
  c->add_option("scenario", o->scenario, "Scenario YAML")->required();
  add_can_option(*c, o->firmware.can);
  c->add_option("--fw", o->fw, "ivpf-fw executable (default: next to ivpf-sim)");
  c->add_option("--ctl", o->ctl, "ivpf-ctl executable, for a task (default: next to ivpf-sim)");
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
