// The gnuplot figures (sim/report/plots.hpp): the snapshot figure's data (one surface per arm body or
// box face per instant, obstacles where they are at that instant) and its script (equal axes, one
// row per planner, five instants, the closest approach among them).
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "sim/report/plots.hpp"
#include "sim/report/replay.hpp"
#include "result_text.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

namespace {

namespace fs = std::filesystem;

const char* const kScenario = R"(name: plots_test
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
target:
  position: [0.45, 0.0, 0.4]
obstacles:
  - name: A
    type: sphere
    position: [0.35, -0.25, 0.45]
    radius: 0.05
  - name: wall
    type: box
    position: [0.5, 0.0, 0.3]
    size: [0.02, 0.3, 0.3]
    velocity: [0.0, 0.1, 0.0]
)";

struct Parsed {  // parsed before the tests: yaml-cpp's first use allocates statics
  Parsed() { ok = passed(sim::parse_scenario(kScenario, "plots_test.yaml", s), err); }
  sim::Scenario s;
  std::string err;
  bool ok = false;
};
const Parsed kParsed;

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

}  // namespace

TEST_GROUP(SnapshotFigure){};

TEST(SnapshotFigure, DrawsEveryBodyAndObstacleAtFiveInstantsIncludingTheClosest) {
  CHECK_TEXT(kParsed.ok, kParsed.err.c_str());
  const sim::Scenario& s = kParsed.s;
  sim::RunResult r;
  r.scenario = s.name;
  r.planner = sim::Planner::kIvpf;
  for (int i = 0; i <= 100; ++i) {
    sim::Sample x;
    x.t = 0.01 * i;
    x.q = s.start_q;
    x.q[0] += 0.2 * x.t;
    x.d_min = i == 37 ? 0.001 : 0.1;  // the closest approach, at t = 0.37 s
    r.series.push_back(x);
  }
  const fs::path dir = fs::temp_directory_path() / ("ivpf_plots_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  sim::report::PlotFiles files;
  std::string warning;
  std::string err;
  const bool ok = passed(sim::report::write_plots(s, {r}, dir.string(), files, warning), err);
  const std::string gp = read(dir / "plots_test.gp");
  const std::string dat = read(dir / "plots_test_snapshots.dat");
  const bool png = fs::exists(dir / "plots_test_snapshots.png") && fs::file_size(dir / "plots_test_snapshots.png") > 1000;
  std::error_code ec;
  fs::remove_all(dir, ec);
  CHECK_TEXT(ok, err.c_str());
  CHECK_TEXT(warning.empty(), warning.c_str());  // gnuplot is a build dependency
  CHECK(png);
  // Data sets end with two blank lines. Per instant: 3 capsules (shoulder, wrists), 6 boxes of 6
  // faces (base, upper arm, forearm, hand, fingers), sphere A, the wall's 6 faces: 46; five instants.
  CHECK_EQUAL(230U, count(dat, "\n\n\n"));
  CHECK(gp.find("set view equal xyz") != std::string::npos);
  CHECK(gp.find("set multiplot layout 1,5") != std::string::npos);
  CHECK_EQUAL(0U, count(gp, "path3d"));
  CHECK(gp.find("IVPF, t = 0.37 s") != std::string::npos);
  CHECK(gp.find("IVPF, t = 0 s") != std::string::npos);
  CHECK(gp.find("IVPF, t = 1 s") != std::string::npos);
  // The wall moves: at t = 1 s it is 10 cm further along +y than at t = 0 (its corner y = 0.15).
  CHECK(dat.find(" 0.25 ") != std::string::npos);
  CHECK_EQUAL(5U, count(gp, "fs transparent solid 0.45"));
  CHECK(files.images.size() == 2 && files.images[1].find("_snapshots.png") != std::string::npos);
}
