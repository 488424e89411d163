// `ivpf-sim e2e` with a task (sim_host/cli/src/e2e.hpp): the firmware's configuration without a
// target and with the command socket, the goals file for ivpf-ctl, ivpf-ctl's lines read back
// (the legs' events, a refusal by name, bad lines named), the legs' metrics from the telemetry
// counted from the first goal's start, and the per-leg comparison with its tolerances.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "e2e.hpp"
#include "firmware/config/config_file.hpp"
#include "result_text.hpp"
#include "sim/scenario.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

namespace {

// Three goals in front of the home pose's tool, one sphere out of the way.
const char* kTask = R"(name: e2e_task
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
targets:
  - position: [0.3, -0.2, 0.4]
    dwell_s: 0.3
  - position: [0.4, 0.0, 0.35]
    orientation: [0.7071067811865476, 0.0, 0.7071067811865476, 0.0]
    tolerance: 0.02
    speed_scale: 0.5
  - position: [0.35, 0.1, 0.35]
obstacles:
  - name: A
    type: sphere
    position: [-0.4, 0.4, 0.4]
    radius: 0.05
simulation:
  duration: 4
)";

const char* kMovingGoal = R"(name: moving
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
targets:
  - position: [0.3, -0.2, 0.4]
  - waypoints:
      - {t: 0.0, position: [0.35, 0.1, 0.35]}
      - {t: 2.0, position: [0.35, 0.2, 0.35]}
)";

// What `ivpf-ctl --json queue goals.yaml --wait` prints for kTask: the reply, then the events of
// its goals (ids 4-6, after three goals of another client), a state change and another client's goal.
const char* kCtlLines = R"({"v":1,"ok":true,"cmd":"queue","goals":[4,5,6]}
{"v":1,"event":"state","state":"running","fault":null,"cycle":30}
{"v":1,"event":"started","goal":4,"cycle":31,"t_s":0,"d0_m":0.2}
{"v":1,"event":"arrived","goal":4,"cycle":281,"t_s":1,"d0_m":0.0099}
{"v":1,"event":"done","goal":4,"cycle":356,"t_s":1.3,"d0_m":0.005}
{"v":1,"event":"started","goal":5,"cycle":356,"t_s":1.3,"d0_m":0.2}
{"v":1,"event":"started","goal":9,"cycle":400,"t_s":1.5,"d0_m":0.1}
{"v":1,"event":"arrived","goal":5,"cycle":606,"t_s":2.3,"d0_m":0.019}
{"v":1,"event":"done","goal":5,"cycle":606,"t_s":2.3,"d0_m":0.019}
{"v":1,"event":"started","goal":6,"cycle":606,"t_s":2.3,"d0_m":0.1}
{"v":1,"event":"arrived","goal":6,"cycle":731,"t_s":2.8,"d0_m":0.0098}
)";

// yaml-cpp allocates some statics lazily (first parse, flow mappings, the first error paths);
// exercise them once before CppUTest's per-test leak detector starts counting.
const bool g_warm = [] {
  sim::Scenario s;
  std::string err;
  (void)passed(sim::parse_scenario(kTask, "w.yaml", s), err);
  (void)passed(sim::parse_scenario(kMovingGoal, "w.yaml", s), err);
  firmware::cycle::Config c;
  (void)passed(firmware::config::parse_config("can: vcan0\ncommand_socket: {path: /x, group: \"\"}\n", "w.yaml", c), err);
  (void)passed(firmware::config::parse_config("can: [", "w.yaml", c), err);
  return true;
}();

sim::Scenario parse(const char* text) {
  sim::Scenario s;
  std::string err;
  CHECK_TEXT(passed(sim::parse_scenario(text, "task.yaml", s), err), err.c_str());
  return s;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A directory of its own, removed with its files at the end of the test.
struct TempDir {
  std::string path;
  TempDir() {
    char tmpl[] = "/tmp/test_e2e.XXXXXX";
    path = ::mkdtemp(tmpl) != nullptr ? tmpl : "/tmp";
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    for (const char* f : {"/firmware.yaml", "/goals.yaml"}) ::unlink((path + f).c_str());
    ::rmdir(path.c_str());
  }
};

sim::cli::TaskLog read_log(const char* text, std::size_t goals, std::string& err) {
  std::istringstream in(text);
  sim::cli::TaskLog log;
  (void)passed(sim::cli::parse_ctl_output(in, "ctl.jsonl", goals, log), err);
  return log;
}

// The telemetry of a run whose arm stands still at the start pose: rows of cycles `from`..`to`,
// in state running from cycle 29 on (control time from there).
std::vector<sim::cli::TelemetryRow> still_rows(const sim::Scenario& s, long long from, long long to) {
  std::vector<sim::cli::TelemetryRow> rows;
  for (long long c = from; c <= to; ++c) {
    sim::cli::TelemetryRow r;
    r.cycle = c;
    r.state = c >= 29 ? 1 : 0;
    r.t = c >= 29 ? static_cast<double>(c - 29) * 0.004 : 0.0;
    r.q = s.start_q;
    rows.push_back(r);
  }
  return rows;
}

// compare_with_in_process's lines for two metrics, and its verdict.
bool compare(const sim::Metrics& a, const sim::Metrics& b, std::string& text) {
  std::FILE* f = std::tmpfile();
  const bool ok = sim::cli::compare_with_in_process(a, b, f);
  std::rewind(f);
  text.clear();
  char buf[512];
  while (std::fgets(buf, sizeof buf, f) != nullptr) text += buf;
  std::fclose(f);
  return ok;
}

// Metrics of a three-leg task: leg k started at start[k] and took time[k].
sim::Metrics task_metrics(const double (&start)[3], const double (&time)[3]) {
  sim::Metrics m;
  m.arrived = true;
  m.time_s = start[2] + time[2];
  m.min_d1_m = m.min_d2_m = m.min_distance_m = 0.1;
  m.final_d0_m = 0.005;
  m.path_length_m = 0.5;
  m.peak_joint_speed = 0.5;
  for (int k = 0; k < 3; ++k) {
    sim::LegMetrics l;
    l.arrived = true;
    l.start_s = start[k];
    l.time_s = time[k];
    l.min_distance_m = 0.1;
    m.legs.push_back(l);
  }
  return m;
}

}  // namespace

// Defined first so that it runs last (CppUTest runs tests in reverse order).
TEST_GROUP(E2eTask){};

TEST(E2eTask, GivenATask_ThenTheFirmwareIsConfiguredWithoutATargetAndWithTheSocketInTheWorkDir) {
  const sim::Scenario s = parse(kTask);
  const TempDir dir;
  sim::cli::FirmwareRunOptions o;
  const std::string path = sim::cli::write_firmware_config(s, o, dir.path);
  CHECK_EQUAL(dir.path + "/firmware.yaml", path);
  const std::string text = read_file(path);
  CHECK(text.find("target:") == std::string::npos);
  // What ivpf-fw reads of it: no target, the socket, the duration with the hold margin.
  firmware::cycle::Config c;
  std::string err;
  CHECK_TEXT(passed(firmware::config::parse_config(text, path, c), err), err.c_str());
  CHECK_FALSE(c.has_target);
  CHECK_EQUAL(sim::cli::task_socket_path(dir.path), c.command_socket.path);
  CHECK_EQUAL(std::string(), c.command_socket.group);
  DOUBLES_EQUAL(4.0 + sim::cli::kTaskHoldMarginS, c.duration_s, 0.0);
  CHECK(c.exit_on_arrival);
}

TEST(E2eTask, GivenATask_ThenTheGoalsFileCarriesEveryGoalInOrder) {
  const sim::Scenario s = parse(kTask);
  CHECK_EQUAL(std::string(), sim::cli::task_refusal(s));
  const TempDir dir;
  const std::string path = sim::cli::write_goals_file(s, dir.path);
  CHECK_EQUAL(dir.path + "/goals.yaml", path);
  const std::string text = read_file(path);
  const std::size_t g1 = text.find("- position: [0.29999999999999999, -0.20000000000000001, 0.40000000000000002]");
  const std::size_t g2 = text.find("- position: [0.40000000000000002, 0, 0.34999999999999998]");
  const std::size_t g3 = text.find("- position: [0.34999999999999998, 0.10000000000000001, 0.34999999999999998]");
  CHECK(g1 != std::string::npos && g2 != std::string::npos && g3 != std::string::npos);
  CHECK(g1 < g2 && g2 < g3);
  STRCMP_CONTAINS("dwell_s: 0.29999999999999999", text.c_str());
  STRCMP_CONTAINS("orientation: [0.70710678118654757, 0, 0.70710678118654757, 0]", text.c_str());
  STRCMP_CONTAINS("tolerance: 0.02", text.c_str());
  STRCMP_CONTAINS("speed_scale: 0.5", text.c_str());
}

TEST(E2eTask, GivenAMovingGoal_ThenTheTaskIsRefusedNamingTheGoal) {
  const sim::Scenario s = parse(kMovingGoal);
  const std::string why = sim::cli::task_refusal(s);
  STRCMP_CONTAINS("targets[1]: a moving goal (waypoints) does not run on the bus", why.c_str());
}

TEST(E2eTask, GivenCtlLines_ThenEachLegHasItsOwnGoalsEvents) {
  std::string err;
  const sim::cli::TaskLog log = read_log(kCtlLines, 3, err);
  CHECK_EQUAL(std::string(), err);
  CHECK(log.replied && log.accepted);
  CHECK_EQUAL(3U, log.ids.size());
  CHECK_EQUAL(5, log.ids[1]);
  CHECK_EQUAL(3U, log.legs.size());
  CHECK_EQUAL(31, log.legs[0].started_cycle);
  CHECK_EQUAL(281, log.legs[0].arrived_cycle);
  CHECK_EQUAL(356, log.legs[1].started_cycle);  // not goal 9's start, another client's
  CHECK_EQUAL(606, log.legs[1].arrived_cycle);
  DOUBLES_EQUAL(2.3, log.legs[2].started_t_s, 0.0);
  DOUBLES_EQUAL(2.8, log.legs[2].arrived_t_s, 0.0);
  CHECK_EQUAL(std::string(), log.stopped);
}

TEST(E2eTask, GivenARefusal_ThenItsNameAndMessageAreKept) {
  std::string err;
  const sim::cli::TaskLog log = read_log(
      R"({"v":1,"ok":false,"error":"unreachable","message":"goals[1]: goal [1.1000,0.0000,0.3000]: unreachable; the closest reachable tool point is [0.9300,0.0000,0.2700], 0.177 m from it"})"
      "\n",
      3, err);
  CHECK_EQUAL(std::string(), err);
  CHECK(log.replied);
  CHECK_FALSE(log.accepted);
  CHECK_EQUAL(std::string("unreachable"), log.error);
  STRCMP_CONTAINS("goals[1]: goal [1.1000,0.0000,0.3000]: unreachable", log.message.c_str());
  CHECK(log.legs.empty());
}

TEST(E2eTask, GivenAStopOrAnAbandonment_ThenTheyAreNamed) {
  std::string err;
  const sim::cli::TaskLog log = read_log(R"({"v":1,"ok":true,"cmd":"queue","goals":[1,2]}
{"v":1,"event":"started","goal":1,"cycle":3,"t_s":0,"d0_m":0.2}
{"v":1,"event":"abandoned","goal":2,"reason":"cancelled","cycle":90,"t_s":0.348,"d0_m":0.1}
{"v":1,"event":"state","state":"stopping","fault":"drive feedback missing","cycle":100}
)",
                                         2, err);
  CHECK_EQUAL(std::string(), err);
  CHECK_EQUAL(std::string("cancelled"), log.legs[1].abandoned);
  CHECK_EQUAL(-1, log.legs[0].arrived_cycle);
  CHECK_EQUAL(std::string("drive feedback missing"), log.stopped);
}

TEST(E2eTask, GivenBadCtlLines_ThenTheErrorNamesTheFileAndTheLine) {
  std::string err;
  (void)read_log("{\"v\":1,\"ok\":true,\"cmd\":\"queue\",\"goals\":[1,2,3]}\nivpf-ctl: oops\n", 3, err);
  STRCMP_CONTAINS("ctl.jsonl:2: not a JSON object: ivpf-ctl: oops", err.c_str());
  (void)read_log("{\"v\":1,\"ok\":true,\"cmd\":\"queue\",\"goals\":[1,2]}\n", 3, err);
  STRCMP_CONTAINS("ctl.jsonl:1: goals: 2 ids for a task of 3 goals", err.c_str());
  (void)read_log("{\"v\":1,\"ok\":true,\"cmd\":\"queue\"}\n", 3, err);
  STRCMP_CONTAINS("ctl.jsonl:1: goals: the queue's reply carries no goal ids", err.c_str());
}

TEST(E2eTask, GivenTheLegsEvents_ThenTheMetricsCountFromTheFirstGoalsStart) {
  const sim::Scenario s = parse(kTask);
  std::string err;
  const sim::cli::TaskLog log = read_log(kCtlLines, 3, err);
  // Running from cycle 29; the first goal started in the cycle of row 30 (event cycle 31),
  // control time 0.004 s, and the task's t = 0 is the cycle before it (as in process, where the
  // first goal starts in the cycle after the first running one). Its arrival's row is 280.
  const std::vector<sim::cli::TelemetryRow> rows = still_rows(s, 0, 2000);
  const sim::RunResult r = sim::cli::metrics_from_telemetry(s, rows, &log);
  const sim::Metrics& m = r.metrics;
  CHECK_EQUAL(3U, m.legs.size());
  DOUBLES_EQUAL(0.004, m.legs[0].start_s, 1e-9);
  DOUBLES_EQUAL(1.0, m.legs[0].time_s, 1e-9);
  DOUBLES_EQUAL(1.304, m.legs[1].start_s, 1e-9);
  DOUBLES_EQUAL(1.0, m.legs[1].time_s, 1e-9);
  DOUBLES_EQUAL(2.304, m.legs[2].start_s, 1e-9);
  DOUBLES_EQUAL(0.5, m.legs[2].time_s, 1e-9);
  CHECK(m.arrived);
  DOUBLES_EQUAL(2.804, m.time_s, 1e-9);
  // The samples from the task's t = 0 to the scenario's duration (4 s) after it, as in process.
  CHECK_EQUAL(1001U, r.series.size());
  DOUBLES_EQUAL(0.0, r.series.front().t, 1e-9);
  DOUBLES_EQUAL(4.0, r.series.back().t, 1e-9);
  // The arm stands still: every leg the same distance from the sphere.
  CHECK(m.legs[0].min_distance_m > 0.1 && m.legs[0].min_distance_m < 2.0);
  DOUBLES_EQUAL(m.legs[0].min_distance_m, m.legs[2].min_distance_m, 0.0);
}

TEST(E2eTask, GivenGoalsQueuedWhileTheArmHeld_ThenTheTimeAxisIsTheSameAsWhenTheyCameFirst) {
  // ivpf-ctl's queue reached the firmware 2 s (500 cycles) after its first running cycle: the
  // same task, every event 500 cycles and 2 s later.
  const sim::Scenario s = parse(kTask);
  std::string err;
  sim::cli::TaskLog log = read_log(kCtlLines, 3, err);
  for (sim::cli::LegEvents& l : log.legs) {
    l.started_cycle += 500;
    l.arrived_cycle += 500;
  }
  const sim::RunResult r = sim::cli::metrics_from_telemetry(s, still_rows(s, 0, 3000), &log);
  DOUBLES_EQUAL(0.004, r.metrics.legs[0].start_s, 1e-9);
  DOUBLES_EQUAL(1.304, r.metrics.legs[1].start_s, 1e-9);
  DOUBLES_EQUAL(2.804, r.metrics.time_s, 1e-9);
  // The held rows before are not the task's: the samples start one cycle before the first goal.
  CHECK_EQUAL(1001U, r.series.size());
  DOUBLES_EQUAL(0.0, r.series.front().t, 1e-9);
}

TEST(E2eTask, GivenADroppedRow_ThenTheEventsTimeFollowsFromTheRowBefore) {
  const sim::Scenario s = parse(kTask);
  std::string err;
  const sim::cli::TaskLog log = read_log(kCtlLines, 3, err);
  std::vector<sim::cli::TelemetryRow> rows = still_rows(s, 0, 279);
  const std::vector<sim::cli::TelemetryRow> later = still_rows(s, 290, 2000);
  rows.insert(rows.end(), later.begin(), later.end());  // rows 280-289 dropped (the telemetry ring full)
  const sim::Metrics m = sim::cli::metrics_from_telemetry(s, rows, &log).metrics;
  CHECK(m.legs[0].arrived);
  // Row 279 (t 1.0 s) and one period: 1.004 s, the task's 1.0 s (the sample is the next row's).
  DOUBLES_EQUAL(1.0, m.legs[0].time_s, 1e-9);
}

TEST(E2eTask, GivenATaskThatNeverStarted_ThenNoLegStartsAndNothingArrives) {
  const sim::Scenario s = parse(kTask);
  std::string err;
  const sim::cli::TaskLog log = read_log("{\"v\":1,\"ok\":true,\"cmd\":\"queue\",\"goals\":[1,2,3]}\n", 3, err);
  const sim::Metrics m = sim::cli::metrics_from_telemetry(s, still_rows(s, 0, 500), &log).metrics;
  CHECK_FALSE(m.arrived);
  for (const sim::LegMetrics& l : m.legs) {
    CHECK_FALSE(l.arrived);
    DOUBLES_EQUAL(-1.0, l.start_s, 0.0);
  }
}

TEST(E2eTask, GivenLegsWithinTheirTolerances_ThenTheComparisonPassesLineByLine) {
  // In process: legs of 1.0, 5.0, 2.0 s (tolerances 0.1, 0.15, 0.1 s; sums 0.1, 0.25, 0.35 s).
  const sim::Metrics b = task_metrics({0.0, 1.3, 6.3}, {1.0, 5.0, 2.0});
  // e2e: leg 1 0.08 s late, leg 2 0.14 s late (arrival 0.22 s late), leg 3 0.09 s late (0.31 s).
  const sim::Metrics a = task_metrics({0.0, 1.38, 6.52}, {1.08, 5.14, 2.09});
  std::string text;
  CHECK_TEXT(compare(a, b, text), text.c_str());
  STRCMP_CONTAINS("compare: leg 1 arrived yes/yes ok; time_s e2e 1.0800 in-process 1.0000 |diff| 0.0800 tolerance 0.1 ok",
                  text.c_str());
  STRCMP_CONTAINS("compare: leg 2 arrived yes/yes ok; time_s e2e 5.1400 in-process 5.0000 |diff| 0.1400 tolerance 0.15 ok; "
                  "arrival e2e 6.5200 in-process 6.3000 |diff| 0.2200 tolerance 0.25 ok; "
                  "min_distance_m e2e 0.1 in-process 0.1 |diff| 0 tolerance 0.005 ok",
                  text.c_str());
  STRCMP_CONTAINS("arrival e2e 8.6100 in-process 8.3000 |diff| 0.3100 tolerance 0.35 ok", text.c_str());
  // The task's time_s, its last arrival: the sum of the legs' tolerances.
  STRCMP_CONTAINS("compare: time_s            e2e 8.61       in-process 8.3        |diff| 0.31      tolerance 0.35    ok",
                  text.c_str());
}

TEST(E2eTask, GivenALegOutsideItsTolerance_ThenTheComparisonFailsOnThatLeg) {
  const sim::Metrics b = task_metrics({0.0, 1.3, 6.3}, {1.0, 5.0, 2.0});
  // Leg 3 0.12 s late on its own (tolerance 0.1 s), its arrival within the sum (0.12 of 0.35 s).
  const sim::Metrics a = task_metrics({0.0, 1.3, 6.3}, {1.0, 5.0, 2.12});
  std::string text;
  CHECK_FALSE(compare(a, b, text));
  STRCMP_CONTAINS("compare: leg 3 arrived yes/yes ok; time_s e2e 2.1200 in-process 2.0000 |diff| 0.1200 tolerance 0.1 OUT",
                  text.c_str());
  STRCMP_CONTAINS("compare: OUTSIDE the tolerances", text.c_str());
}

TEST(E2eTask, GivenALegArrivingInOneRunOnly_ThenTheComparisonFails) {
  const sim::Metrics b = task_metrics({0.0, 1.3, 6.3}, {1.0, 5.0, 2.0});
  sim::Metrics a = b;
  a.legs[1].arrived = false;
  a.legs[1].time_s = -1.0;
  std::string text;
  CHECK_FALSE(compare(a, b, text));
  STRCMP_CONTAINS("compare: leg 2 arrived no/yes MISMATCH; min_distance_m", text.c_str());
}

TEST(E2eTask, GivenALegPassingCloserInOneRun_ThenTheComparisonFailsOnItsDistance) {
  const sim::Metrics b = task_metrics({0.0, 1.3, 6.3}, {1.0, 5.0, 2.0});
  sim::Metrics a = b;
  a.legs[0].min_distance_m = 0.094;  // 6 mm closer than in process
  std::string text;
  CHECK_FALSE(compare(a, b, text));
  STRCMP_CONTAINS("compare: leg 1 arrived yes/yes ok; time_s", text.c_str());
  STRCMP_CONTAINS("min_distance_m e2e 0.094 in-process 0.1 |diff| 0.006 tolerance 0.005 OUT", text.c_str());
}
