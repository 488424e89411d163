// ivpf-ctl in process (firmware/ctl/ctl.hpp, docs/operate.md) against ivpf-fw's command server on
// a temporary socket path; the arm's cycle runs in its own thread on the in-memory bus, the
// server in another, as in ivpf-fw. Each test checks an exit code and the lines printed.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "firmware/command/server.hpp"
#include "firmware/ctl/ctl.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "rig.hpp"

#include <yaml-cpp/yaml.h>

#include <CppUTest/TestHarness.h>

namespace {

// yaml-cpp allocates some statics lazily (first parse, flow mappings, the first errors); exercise
// them once before CppUTest's per-test leak detector starts counting.
const bool g_warm = [] {
  try {
    (void)YAML::Load("- {position: [0.1, 0.2, 0.3], dwell_s: 0.1}\n- {position: [0.1, 0.2, 0.3]}\n");
    (void)YAML::Load("- {position: [0.1, 0.2");
  } catch (const YAML::Exception&) {
  }
  return true;
}();

// The controller: cycle thread + server thread over a temporary socket.
struct Controller : fwtest::Rig {
  firmware::executive::OperatorCommands ops;
  std::unique_ptr<firmware::command::CommandServer> server;
  std::string dir;
  std::string path;
  std::atomic<bool> run{true};
  std::atomic<int> stop_after_moving{-1};  // > 0: an operator stop that many cycles into a goal
  std::thread cycle_thread;
  std::thread server_thread;
  ivpf::Vec3 tool0 = ivpf::Vec3::Zero();

  Controller() {
    cfg.has_target = false;
    feed.list.items[0].position_m = {-0.6, -0.6, 0.9};
    char tmpl[] = "/tmp/ivpf-ctl-XXXXXX";
    dir = mkdtemp(tmpl);
    path = dir + "/fw.sock";
    make();
    step();
    kinematics::JointVector q;
    for (int j = 0; j < 6; ++j) q[j] = bus.feedback.joints[static_cast<std::size_t>(j)].position_rad;
    kinematics::Data kin;
    kinematics::forward_kinematics(model.robot, q, kin);
    tool0 = kinematics::tool_pose(kin).translation();
    server = std::make_unique<firmware::command::CommandServer>(*cc, ops, model.robot, nullptr);
    firmware::command::ServerOptions o;
    o.path = path;
    o.group = "";
    CHECK(server->open(o).ok());
    server_thread = std::thread([this] { server->run(run); });
    cycle_thread = std::thread([this] {
      int moving = 0;
      while (run.load()) {
        for (int j = 0; j < 6; ++j) {
          auto& f = bus.feedback.joints[static_cast<std::size_t>(j)];
          f.velocity_rad_s = bus.command.velocity_rad_s[static_cast<std::size_t>(j)];
          f.position_rad += f.velocity_rad_s * 0.004;
        }
        if (ops.stop.exchange(0) != 0) cc->operator_stop(now);
        step();
        moving = cc->goal_phase() == firmware::cycle::GoalPhase::kMoving ? moving + 1 : 0;
        if (stop_after_moving.load() > 0 && moving == stop_after_moving.load()) cc->operator_stop(now);
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
    });
  }
  ~Controller() {
    run = false;
    cycle_thread.join();
    server_thread.join();
    server.reset();
    ::rmdir(dir.c_str());
  }
};

struct Outcome {
  int rc = -1;
  std::string out;
  std::string err;
};

std::string slurp(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[4096];
  for (std::size_t n = 0; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
  std::fclose(f);
  return s;
}

Outcome ctl(const std::vector<std::string>& args, const std::string& stdin_text = "") {
  std::vector<const char*> argv{"ivpf-ctl"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::FILE* out = std::tmpfile();
  std::FILE* err = std::tmpfile();
  std::FILE* in = std::tmpfile();
  std::fputs(stdin_text.c_str(), in);
  std::rewind(in);
  Outcome o;
  o.rc = firmware::ctl::run_ctl(static_cast<int>(argv.size()), argv.data(), out, err, in);
  std::fclose(in);
  o.out = slurp(out);
  o.err = slurp(err);
  return o;
}

std::vector<std::string> xyz(const ivpf::Vec3& p) {
  return {std::to_string(p.x()), std::to_string(p.y()), std::to_string(p.z())};
}

}  // namespace

TEST_GROUP(IvpfCtl){};

TEST(IvpfCtl, GivenNoController_ThenExit4) {
  const Outcome o = ctl({"--socket", "/tmp/ivpf-ctl-no-such-dir/fw.sock", "status"});
  CHECK_EQUAL(kCtlNoController, o.rc);
  STRCMP_CONTAINS("no controller at /tmp/ivpf-ctl-no-such-dir/fw.sock", o.err.c_str());
}

TEST(IvpfCtl, GivenABadCommandLine_ThenExit2) {
  CHECK_EQUAL(kCtlUsage, ctl({"goto", "0.1"}).rc);
  CHECK_EQUAL(kCtlUsage, ctl({"fly"}).rc);
}

TEST(IvpfCtl, GivenAController_ThenStatusPrintsItsState) {
  Controller c;
  const Outcome o = ctl({"--socket", c.path, "status"});
  CHECK_EQUAL(kCtlArrived, o.rc);
  STRCMP_CONTAINS("state    running", o.out.c_str());
  STRCMP_CONTAINS("phase    idle", o.out.c_str());
  const Outcome j = ctl({"--socket", c.path, "--json", "status"});
  CHECK_EQUAL(kCtlArrived, j.rc);
  STRCMP_CONTAINS("\"state\":\"running\"", j.out.c_str());
}

TEST(IvpfCtl, GivenAReachableGoal_WhenGotoWait_ThenExit0OnArrival) {
  Controller c;
  std::vector<std::string> args{"--socket", c.path, "goto"};
  for (const std::string& v : xyz(c.tool0 + ivpf::Vec3(0.05, 0.02, 0.0))) args.push_back(v);
  args.emplace_back("--wait");
  const Outcome o = ctl(args);
  CHECK_EQUAL(kCtlArrived, o.rc);
  STRCMP_CONTAINS("goal 1 accepted", o.out.c_str());
  STRCMP_CONTAINS("goal 1 arrived", o.out.c_str());
}

TEST(IvpfCtl, GivenAnUnreachableGoal_ThenExit1WithTheReason) {
  Controller c;
  const Outcome o = ctl({"--socket", c.path, "goto", "1.1", "0", "0.3"});
  CHECK_EQUAL(kCtlRejected, o.rc);
  STRCMP_CONTAINS("rejected: unreachable", o.err.c_str());
  STRCMP_CONTAINS("closest reachable", o.err.c_str());
}

TEST(IvpfCtl, GivenAStopDuringTheWait_ThenExit3) {
  Controller c;
  c.stop_after_moving = 20;
  std::vector<std::string> args{"--socket", c.path, "goto"};
  for (const std::string& v : xyz(c.tool0 + ivpf::Vec3(0.15, 0.1, -0.05))) args.push_back(v);
  args.emplace_back("--wait");
  const Outcome o = ctl(args);
  CHECK_EQUAL(kCtlStopped, o.rc);
  STRCMP_CONTAINS("stopped: operator stop", o.out.c_str());
}

TEST(IvpfCtl, GivenAQueueFile_WhenWait_ThenEveryGoalArrives) {
  Controller c;
  const std::string file = c.dir + "/task.yaml";
  {
    std::ofstream f(file);
    const ivpf::Vec3 a = c.tool0 + ivpf::Vec3(0.04, 0.0, 0.0);
    const ivpf::Vec3 b = c.tool0 + ivpf::Vec3(0.04, 0.04, 0.0);
    f << "- {position: [" << a.x() << ", " << a.y() << ", " << a.z() << "], dwell_s: 0.1}\n";
    f << "- {position: [" << b.x() << ", " << b.y() << ", " << b.z() << "]}\n";
  }
  const Outcome o = ctl({"--socket", c.path, "queue", file, "--wait"});
  std::remove(file.c_str());
  CHECK_EQUAL(kCtlArrived, o.rc);
  STRCMP_CONTAINS("goal 1 arrived", o.out.c_str());
  STRCMP_CONTAINS("goal 2 arrived", o.out.c_str());
}

TEST(IvpfCtl, GivenStreamedPoses_ThenEachIsAccepted_AndABadLineIsReported) {
  Controller c;
  std::string poses;
  for (int i = 0; i < 20; ++i) {
    const ivpf::Vec3 p = c.tool0 + ivpf::Vec3(0.001 * i, 0.0, 0.0);
    poses += std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
  }
  const Outcome ok = ctl({"--socket", c.path, "stream", "--timeout", "0.5"}, poses);
  CHECK_EQUAL(kCtlArrived, ok.rc);
  const Outcome bad = ctl({"--socket", c.path, "stream"}, "0.4 0.1\n1.2 0 0.2\n");
  CHECK_EQUAL(kCtlRejected, bad.rc);
  STRCMP_CONTAINS("expected X Y Z", bad.err.c_str());
  STRCMP_CONTAINS("rejected: unreachable", bad.err.c_str());
}

TEST(IvpfCtl, GivenSpeedCancelStopRecover_ThenEachIsAccepted) {
  Controller c;
  CHECK_EQUAL(kCtlArrived, ctl({"--socket", c.path, "speed", "0.5"}).rc);
  CHECK_EQUAL(kCtlRejected, ctl({"--socket", c.path, "speed", "2"}).rc);
  CHECK_EQUAL(kCtlArrived, ctl({"--socket", c.path, "cancel"}).rc);
  CHECK_EQUAL(kCtlArrived, ctl({"--socket", c.path, "recover"}).rc);
  const Outcome s = ctl({"--socket", c.path, "stop"});
  CHECK_EQUAL(kCtlArrived, s.rc);
  STRCMP_CONTAINS("stop: ok", s.out.c_str());
}
