// `ivpf-sim run` (cli/src/cmd_run.cpp) as a user runs it: a bad start is refused with exit code 2
// and the scene checks' message, a target inside an obstacle is warned about.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "kinematics/forward_kinematics.hpp"
#include "sim/scenario.hpp"
#include "result_text.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

#include "scene_fixture.hpp"

#ifndef IVPF_SIM_BINARY
#error "IVPF_SIM_BINARY must name the ivpf-sim executable"
#endif

namespace {

using sim_test::contains;
using sim_test::kHomeScene;
using sim_test::parse;
using sim_test::upper_arm_midpoint;

struct Run {
  int status;
  std::string out;
};

Run run_sim(const std::string& args) {
  const std::string cmd = std::string("'") + IVPF_SIM_BINARY + "' " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return {-1, ""};
  std::string out;
  char buf[512];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string temp_dir(const char* name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / (std::string("ivpf_cmd_run_test_") + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace

TEST_GROUP(CmdRun){};

// Given a sphere on the upper arm at t = 0, `ivpf-sim run` exits with 2 naming the obstacle and link 2.
TEST(CmdRun, RefusesABadStartWithExitCode2) {
  CHECK(sim_test::yaml_warmed);
  const std::string dir = temp_dir("badstart");
  sim::Scenario s = parse(kHomeScene);
  const sim::Vec3 p = upper_arm_midpoint(s);
  char line[160];
  std::snprintf(line, sizeof line, "    position: [%.17g, %.17g, %.17g]\n", p.x(), p.y(), p.z());
  std::string text = kHomeScene;
  const std::string old_line = "    position: [0.45, 0.2, 0.4]\n";
  text.replace(text.find(old_line), old_line.size(), line);
  {
    std::ofstream f(dir + "/bad.yaml");
    f << text;
  }
  const Run r = run_sim("run " + dir + "/bad.yaml");
  LONGS_EQUAL(2, r.status);
  CHECK_TEXT(contains(r.out, "obstacle 'A' overlaps link 2 (upper_arm)"), r.out.c_str());
  std::filesystem::remove_all(dir);
}

// Given a target inside an obstacle, `ivpf-sim run` warns and runs.
TEST(CmdRun, WarnsOfATargetInsideAnObstacle) {
  const std::string dir = temp_dir("warn");
  std::string text = kHomeScene;
  text.replace(text.find("[0.45, 0.0, 0.4]"), 16, "[0.45, 0.2, 0.41]");
  {
    std::ofstream f(dir + "/inside.yaml");
    f << text << "simulation:\n  duration: 0.1\n";
  }
  const Run r = run_sim("run " + dir + "/inside.yaml");
  LONGS_EQUAL(0, r.status);
  CHECK_TEXT(contains(r.out, "warning: target (0.450, 0.200, 0.410) is inside obstacle 'A'"), r.out.c_str());
  std::filesystem::remove_all(dir);
}
