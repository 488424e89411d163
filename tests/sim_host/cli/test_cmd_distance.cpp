// `ivpf-sim distance` as a user runs it: values, JSON, malformed shapes (exit code 2). The
// binary's path comes in as IVPF_SIM_BINARY.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include <CppUTest/TestHarness.h>

namespace {

struct Run {
  int exit_code;
  std::string output;
};

Run run_sim(const std::string& args) {
  const std::string cmd = std::string("'") + IVPF_SIM_BINARY + "' " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) {
    return {-1, ""};
  }
  std::string out;
  char buf[512];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) {
    out.append(buf, n);
  }
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

double json_distance(const std::string& s) {
  const std::size_t i = s.find("\"distance\":");
  return i == std::string::npos ? -1e300 : std::strtod(s.c_str() + i + 11, nullptr);
}

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

}  // namespace

TEST_GROUP(CliDistance){};

TEST(CliDistance, Fcl508BoxesJson) {
  const Run r = run_sim("distance box:0,0,0,1,0,0,0,0.5,0.5,0.5 box:0,4,0,1,0,0,0,0.5,0.5,0.5 --json");
  CHECK_EQUAL(0, r.exit_code);
  DOUBLES_EQUAL(3.0, json_distance(r.output), 1e-12);
  CHECK(contains(r.output, "\"point_a\":["));
  CHECK(contains(r.output, "\"point_b\":["));
  // The output is one JSON object (nlohmann-json writes 0 and 1 as 0.0 and 1.0).
  const nlohmann::json j = nlohmann::json::parse(r.output);
  DOUBLES_EQUAL(0.0, j["normal"][0].get<double>(), 0.0);
  DOUBLES_EQUAL(1.0, j["normal"][1].get<double>(), 0.0);
  DOUBLES_EQUAL(0.0, j["normal"][2].get<double>(), 0.0);
  DOUBLES_EQUAL(3.0, j["distance"].get<double>(), 1e-12);
  CHECK(contains(r.output, "\"status\":\"ok\""));
}

TEST(CliDistance, OverlapIsNegativeAndTextOutputReadable) {
  const Run r = run_sim("distance capsule:0,0,0,1,0,0,0.1 sphere:0.5,0.2,0,0.2");
  CHECK_EQUAL(0, r.exit_code);
  CHECK(contains(r.output, "-0.100000000000"));
  CHECK(contains(r.output, "overlapping"));
  CHECK(contains(r.output, "status        ok"));
}

TEST(CliDistance, QuaternionIsNormalisedWithinTolerance) {
  // 45 degrees about z, written to 7 decimals: norm 1 within 1e-6
  const Run r = run_sim("distance sphere:2,0,0,0.1 box:0,0,0,0.9238795,0,0,0.3826834,0.5,0.5,0.5 --json");
  CHECK_EQUAL(0, r.exit_code);
  DOUBLES_EQUAL(2.0 - 0.5 * 1.4142135623730951 - 0.1, json_distance(r.output), 1e-6);
}

TEST(CliDistance, MalformedShapesExitWithUsageError) {
  const char* bad[] = {
      "distance sphere:0,0,0 sphere:0,0,0,1",                      // too few numbers
      "distance sphere:0,0,0,1,2 sphere:0,0,0,1",                  // too many
      "distance cone:0,0,0,1 sphere:0,0,0,1",                      // unknown kind
      "distance sphere0,0,0,1 sphere:0,0,0,1",                     // no colon
      "distance capsule:0,0,0,1,0,x,0.1 sphere:0,0,0,1",           // not a number
      "distance sphere:0,0,0,1 sphere:0,0,0,nan",                  // not finite
      "distance sphere:0,0,0,-1 sphere:0,0,0,1",                   // negative radius
      "distance sphere:0,0,0,1 box:0,0,0,1,0,0,0,0.5,-0.5,0.5",    // negative half extent
      "distance sphere:0,0,0,1 box:0,0,0,0.9,0,0,0.1,0.5,0.5,0.5", // non-unit quaternion
      "distance sphere:0,0,0,1 sphere:0,,0,1",                     // empty value
      "distance sphere:0,0,0,1",                                   // missing SHAPE_B
  };
  for (const char* args : bad) {
    const Run r = run_sim(args);
    if (r.exit_code != 2) {
      std::printf("\n%s -> %d\n%s\n", args, r.exit_code, r.output.c_str());
    }
    CHECK_EQUAL(2, r.exit_code);
    CHECK(contains(r.output, "error") || contains(r.output, "expected"));
  }
}

TEST(CliDistance, HelpListsTheShapeSyntax) {
  const Run r = run_sim("distance --help");
  CHECK_EQUAL(0, r.exit_code);
  CHECK(contains(r.output, "capsule:ax,ay,az,bx,by,bz,r"));
}
