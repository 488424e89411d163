// The HTML replay writer (sim/report/replay.hpp): which samples it keeps, what JSON it embeds (counts,
// closest distances against the simulator's own distance function), that it inlines three.js,
// escapes what could break out of the page, and fails clearly without libjs-three.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "sim/report/replay.hpp"
#include "sim/sitl/simulation.hpp"
#include "result_text.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

namespace {

namespace fs = std::filesystem;

const char* const kScenario = R"(name: replay_test
description: a sphere and a box beside the arm
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
  hand: fine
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

// Parsed once before the tests run: yaml-cpp keeps static allocations from its first use, which
// CppUTest's leak detector would charge to whichever test came first.
struct Parsed {
  Parsed() { ok = passed(sim::parse_scenario(kScenario, "replay_test.yaml", s), err); }
  sim::Scenario s;
  std::string err;
  bool ok = false;
};
const Parsed kParsed;

sim::Scenario scenario() {
  CHECK_TEXT(kParsed.ok, kParsed.err.c_str());
  return kParsed.s;
}

// A recorded series of n samples every dt seconds, the arm turning joint 1 slowly.
sim::RunResult series(const sim::Scenario& s, std::size_t n, double dt) {
  sim::RunResult r;
  r.scenario = s.name;
  r.planner = sim::Planner::kIvpf;
  for (std::size_t i = 0; i < n; ++i) {
    sim::Sample x;
    x.t = static_cast<double>(i) * dt;
    x.q = s.start_q;
    x.q[0] += 0.5 * x.t;
    x.q[2] += 0.3 * x.t;
    x.d0 = 0.3;
    x.d1 = x.d2 = x.d_min = 0.1;
    x.tangential = i >= 3 && i <= 5;
    r.series.push_back(x);
  }
  return r;
}

// The JSON array after "key": (the first occurrence), as numbers; nulls become NaN.
std::vector<double> array_of(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\":[";
  const auto at = json.find(tag);
  CHECK_TEXT(at != std::string::npos, tag.c_str());
  const auto end = json.find(']', at);
  std::vector<double> out;
  std::string item;
  for (std::size_t i = at + tag.size(); i <= end; ++i) {
    if (json[i] == ',' || i == end) {
      if (!item.empty()) {
        out.push_back(item == "null" ? std::nan("") : std::stod(item));
      }
      item.clear();
    } else {
      item += json[i];
    }
  }
  return out;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream f(p, std::ios::binary);
  f << text;
}

// A stand-in for libjs-three's install path: two small files with recognisable contents.
struct FakeThree {
  FakeThree() : dir(fs::temp_directory_path() / ("ivpf_replay_test_" + std::to_string(getpid()))) {
    write(dir / "three" / "three.min.js", "/*FAKE_THREE_r111*/var THREE={};");
    write(dir / "three" / "examples" / "js" / "controls" / "OrbitControls.js", "/*FAKE_ORBIT*/");
  }
  ~FakeThree() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  FakeThree(const FakeThree&) = delete;
  FakeThree& operator=(const FakeThree&) = delete;
  fs::path dir;
};

}  // namespace

TEST_GROUP(ReplaySamples){};

TEST(ReplaySamples, KeepsEveryKthSampleAtMost50HzAndTheLast) {
  const sim::Scenario s = scenario();
  // 250 Hz: every 5th sample; 1001 samples end on a multiple of 5.
  std::vector<std::size_t> idx = sim::report::replay_sample_indices(series(s, 1001, 0.004), 50.0);
  CHECK_EQUAL(201U, idx.size());
  CHECK_EQUAL(5U, idx[1]);
  CHECK_EQUAL(1000U, idx.back());
  // 1003 samples: 0, 5, ..., 1000 and the last one, 1002.
  idx = sim::report::replay_sample_indices(series(s, 1003, 0.004), 50.0);
  CHECK_EQUAL(202U, idx.size());
  CHECK_EQUAL(1000U, idx[200]);
  CHECK_EQUAL(1002U, idx.back());
  // Slower than 50 Hz already: every sample.
  CHECK_EQUAL(7U, sim::report::replay_sample_indices(series(s, 7, 0.05), 50.0).size());
  CHECK_EQUAL(0U, sim::report::replay_sample_indices(sim::RunResult{}, 50.0).size());
}

TEST_GROUP(ReplayJson){};

TEST(ReplayJson, CountsMatchTheSeries) {
  const sim::Scenario s = scenario();
  const sim::RunResult r = series(s, 26, 0.004);  // 25 intervals at 250 Hz: frames 0, 5, ..., 25
  const std::string j = sim::report::replay_json(s, r, sim::report::ReplayOptions{});
  const int nb = kinematics::j2n6s200(s.hand).num_bodies;
  CHECK_EQUAL(9, nb);  // fine hand: base, shoulder, upper arm, forearm, two wrists, hand, two fingers
  CHECK(j.find("\"source_samples\":26,\"frames\":6,\"stride\":5") != std::string::npos);
  const std::vector<double> t = array_of(j, "t");
  CHECK_EQUAL(6U, t.size());
  DOUBLES_EQUAL(0.1, t.back(), 1e-12);
  CHECK_EQUAL(6U * 3U, array_of(j, "ee").size());
  CHECK_EQUAL(6U * static_cast<std::size_t>(nb) * 7U, array_of(j, "body_pose").size());
  CHECK_EQUAL(6U * 2U * 7U, array_of(j, "obstacle_pose").size());
  CHECK_EQUAL(6U * 2U * 8U, array_of(j, "closest").size());
  CHECK_EQUAL(6U, array_of(j, "flags").size());
  // Tangential at samples 3..5: one interval, 12 ms to 20 ms; frame 1 (samples 1..5) carries it.
  CHECK(j.find("\"tangential\":[[0.012,0.02]]") != std::string::npos);
  CHECK_EQUAL(1.0, array_of(j, "flags")[1]);
  CHECK_EQUAL(0.0, array_of(j, "flags")[2]);
  CHECK_EQUAL(static_cast<std::size_t>(nb), count(j, "\"link\":"));
}

TEST(ReplayJson, ObstaclesMoveAsTheScenarioSays) {
  const sim::Scenario s = scenario();
  const sim::RunResult r = series(s, 26, 0.004);
  const std::string j = sim::report::replay_json(s, r, sim::report::ReplayOptions{});
  const std::vector<double> pose = array_of(j, "obstacle_pose");
  CHECK(j.find("\"name\":\"A\",\"static\":true,\"kind\":\"sphere\",\"radius\":0.05") != std::string::npos);
  CHECK(j.find("\"name\":\"wall\",\"static\":false,\"kind\":\"box\",\"half_extents\":[0.01,0.15,0.15]") !=
        std::string::npos);
  // The wall (obstacle 1) moves +y at 0.1 m/s: at the last frame (t = 0.1 s) it is 1 cm further.
  const std::size_t last = (5U * 2U + 1U) * 7U;
  DOUBLES_EQUAL(0.5, pose[last], 1e-4);
  DOUBLES_EQUAL(0.01, pose[last + 1], 1e-4);
  DOUBLES_EQUAL(0.0, pose[7 + 1], 1e-4);
  // Sphere A stays.
  DOUBLES_EQUAL(-0.25, pose[5U * 2U * 7U + 1U], 1e-4);
}

TEST(ReplayJson, ClosestPairsAgreeWithTheSimulatorsDistance) {
  const sim::Scenario s = scenario();
  const sim::RunResult r = series(s, 26, 0.004);
  const std::string j = sim::report::replay_json(s, r, sim::report::ReplayOptions{});
  const kinematics::Model robot = kinematics::j2n6s200(s.hand);
  const std::vector<double> closest = array_of(j, "closest");
  for (std::size_t f = 0; f < 6; ++f) {
    const sim::Sample& x = r.series[f * 5];
    std::vector<double> per;
    sim::sitl::arm_obstacle_distance(s, robot, x.q, x.t, &per);
    for (std::size_t o = 0; o < 2; ++o) {
      const double* c = &closest[(f * 2 + o) * 8];
      DOUBLES_EQUAL(per[o], c[6], 1e-5);
      // The two points are that far apart (separated pairs).
      if (per[o] > 0.0) {
        DOUBLES_EQUAL(per[o], std::hypot(c[3] - c[0], c[4] - c[1], c[5] - c[2]), 2e-4);
      }
      CHECK(c[7] >= 0.0 && c[7] < 8.0);
    }
  }
  // The closest approach over the run is the smallest distance over every sample.
  double best = 1e9;
  for (const sim::Sample& x : r.series) {
    std::vector<double> per;
    sim::sitl::arm_obstacle_distance(s, robot, x.q, x.t, &per);
    best = std::min(best, per[0]);
  }
  const auto at = j.find("\"closest_approach\":[{\"t\":");
  CHECK(at != std::string::npos);
  const auto d = j.find("\"distance\":", at);
  DOUBLES_EQUAL(best, std::stod(j.substr(d + 11, 12)), 1e-5);
}

TEST(ReplayJson, NamesCannotCloseTheScriptElement) {
  sim::Scenario s = scenario();
  s.obstacles[0].name = "A</script><!--&\"";
  s.description = "line\nbreak";
  sim::RunResult r = series(s, 3, 0.004);
  r.scenario = "x</SCRIPT>";
  const std::string j = sim::report::replay_json(s, r, sim::report::ReplayOptions{});
  CHECK(j.find("\"name\":\"A\\u003c/script\\u003e\\u003c!--\\u0026\\\"\"") != std::string::npos);
  CHECK(j.find("\"scenario\":\"x\\u003c/SCRIPT\\u003e\"") != std::string::npos);
  CHECK(j.find("\"description\":\"line\\u000abreak\"") != std::string::npos);
  CHECK_EQUAL(0U, count(j, "<"));
  STRCMP_EQUAL("&lt;a href=&#39;x&#39;&gt;&amp;&quot;", sim::report::html_escape("<a href='x'>&\"").c_str());
}

TEST_GROUP(ReplayPage){};

TEST(ReplayPage, InlinesThreeJsAndEmbedsTheData) {
  const FakeThree three;
  const sim::Scenario s = scenario();
  sim::RunResult r = series(s, 26, 0.004);
  r.scenario = "a<b";
  sim::report::ReplayOptions opt;
  opt.three_dir = (three.dir / "three").string();
  const fs::path out = three.dir / "page.html";
  std::string err;
  CHECK_TEXT(passed(sim::report::write_replay(s, r, out.string(), opt), err), err.c_str());
  const std::string html = read(out);
  CHECK_EQUAL(1U, count(html, "/*FAKE_THREE_r111*/var THREE={};"));
  CHECK_EQUAL(1U, count(html, "/*FAKE_ORBIT*/"));
  CHECK(html.find("<title>a&lt;b / ivpf: ivpf-sim replay</title>") != std::string::npos);
  const std::string open = "<script type=\"application/json\" id=\"replay-data\">";
  const auto at = html.find(open);
  CHECK(at != std::string::npos);
  const auto end = html.find("</script>", at);
  CHECK(html.substr(at + open.size(), end - at - open.size()) == sim::report::replay_json(s, r, opt));
  // The page's own script comes after the data and reads it.
  CHECK(html.find("window.replayState", end) != std::string::npos);
  CHECK(html.find("preserveDrawingBuffer: true", end) != std::string::npos);
  STRCMP_EQUAL("a<b_ivpf.html", sim::report::replay_file_name(r).c_str());
}

TEST(ReplayPage, FailsClearlyWithoutThreeJs) {
  const FakeThree three;
  const sim::Scenario s = scenario();
  sim::report::ReplayOptions opt;
  opt.three_dir = (three.dir / "missing").string();
  std::string err;
  CHECK_FALSE(passed(sim::report::write_replay(s, series(s, 3, 0.004), (three.dir / "p.html").string(), opt), err));
  CHECK_TEXT(err.find("libjs-three") != std::string::npos, err.c_str());
  CHECK_TEXT(err.find("scripts/install-deps") != std::string::npos, err.c_str());
  CHECK_FALSE(fs::exists(three.dir / "p.html"));
}

TEST(ReplayPage, RefusesAThreeJsThatWouldEndItsScriptElement) {
  const FakeThree three;
  write(three.dir / "three" / "three.min.js", "var s = '</SCRIPT>';");
  const sim::Scenario s = scenario();
  sim::report::ReplayOptions opt;
  opt.three_dir = (three.dir / "three").string();
  std::string err;
  CHECK_FALSE(passed(sim::report::write_replay(s, series(s, 3, 0.004), (three.dir / "p.html").string(), opt), err));
  CHECK_TEXT(err.find("</script") != std::string::npos, err.c_str());
}

TEST(ReplayPage, IndexLinksEveryReplayAndEscapesTheTables) {
  const FakeThree three;
  sim::report::ReplayIndexEntry e;
  e.scenario = "paper_static_2";
  e.description = "a wall";
  e.table = "row | a<b & c\n";
  e.replays = {"paper_static_2_rrt.html", "paper_static_2_ivpf.html"};
  e.planners = {"rrt", "ivpf"};
  e.images = {"paper_static_2_distances.png"};
  std::string err;
  const fs::path out = three.dir / "index.html";
  CHECK_TEXT(passed(sim::report::write_replay_index(out.string(), {e}), err), err.c_str());
  const std::string html = read(out);
  CHECK(html.find("<a class=\"replay\" href=\"paper_static_2_rrt.html\">replay: rrt</a>") != std::string::npos);
  CHECK(html.find("href=\"paper_static_2_ivpf.html\"") != std::string::npos);
  CHECK(html.find("<pre>row | a&lt;b &amp; c\n</pre>") != std::string::npos);
  CHECK(html.find("<img src=\"paper_static_2_distances.png\"") != std::string::npos);
}

TEST(ReplayPage, ARunWithoutSamplesStillGetsAPage) {
  const FakeThree three;
  const sim::Scenario s = scenario();
  sim::RunResult r;
  r.scenario = s.name;
  r.planner = sim::Planner::kRrt;
  r.metrics.planning_failed = true;
  r.metrics.note = "no plan";
  sim::report::ReplayOptions opt;
  opt.three_dir = (three.dir / "three").string();
  std::string err;
  CHECK_TEXT(passed(sim::report::write_replay(s, r, (three.dir / "e.html").string(), opt), err), err.c_str());
  const std::string j = sim::report::replay_json(s, r, opt);
  CHECK(j.find("\"source_samples\":0,\"frames\":0") != std::string::npos);
  CHECK_EQUAL(0U, array_of(j, "t").size());
  CHECK(j.find("\"note\":\"no plan\"") != std::string::npos);
}

TEST(ReplayJson, CarriesTheLayersActivityAndTheContacts) {
  const sim::Scenario s = scenario();
  sim::RunResult r = series(s, 26, 0.004);
  for (std::size_t i = 10; i <= 12; ++i) {
    r.series[i].safety_active = true;
    r.series[i].contact = true;
  }
  r.series[11].safety_stop = true;
  r.series[20].monitor_limited = true;
  sim::Contact c;
  c.t = 0.04;
  c.obstacle = "wall";
  c.link = 3;
  c.obstacle_static = false;
  c.approach_speed_m_s = 0.025;
  c.depth_m = 0.002;
  r.metrics.contacts.push_back(c);
  const std::string j = sim::report::replay_json(s, r, sim::report::ReplayOptions{});
  CHECK(j.find("\"safety_active\":[[0.04,0.048]]") != std::string::npos);
  CHECK(j.find("\"safety_stop\":[[0.044,0.044]]") != std::string::npos);
  CHECK(j.find("\"monitor_limited\":[[0.08,0.08]]") != std::string::npos);
  CHECK(j.find("\"contact\":[[0.04,0.048]]") != std::string::npos);
  CHECK(j.find("\"contacts\":[{\"t\":0.04,\"obstacle\":\"wall\",\"link\":3,\"static\":false,"
               "\"approach_speed_m_s\":0.025,\"depth_m\":0.002}]") != std::string::npos);
  // Frame 2 (samples 6..10) and frame 3 (11..15) carry the flags: 2 safety, 4 stop, 16 contact.
  const std::vector<double> flags = array_of(j, "flags");
  CHECK_EQUAL(18.0, flags[2]);
  CHECK_EQUAL(22.0, flags[3]);
  CHECK_EQUAL(8.0, flags[4]);
}
