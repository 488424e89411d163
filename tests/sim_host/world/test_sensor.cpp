// The obstacle sensor's scenarios (`ivpf-sim sensor`, `ivpf-sim e2e`) are scenario files: every
// shape reaches the sensor frames' contents as the scenario gives it, and the old obstacle file's
// spellings are errors that name the scenario format's.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "sim/scenario.hpp"
#include "sim/sensor.hpp"
#include "sim/sensor_model.hpp"
#include "result_text.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

namespace {

// The arm and the target are there for the format: the sensor does not use them.
const char* const kHead =
    "name: sensor\nrobot: {start_deg: [275, 167.5, 57, 240, 82.5, 75]}\ntarget: {position: [0.45, 0, 0.4]}\n";

// yaml-cpp's scanner allocates statics the first time it meets some tokens (flow mappings, ...),
// and the first error path the message's stream: take them once before CppUTest's per-test leak
// detector counts.
const bool g_warm = [] {
  sim::Scenario s;
  std::string err;
  return !passed(sim::parse_scenario("rate_hz: 1\nobstacles:\n  - {type: sphere, position: [0, 0, 0], size: [1]}\n",
                              "warm.yaml", s), err);
}();

std::string parse_error(const std::string& text) {
  sim::Scenario s;
  std::string err;
  CHECK_FALSE_TEXT(passed(sim::parse_scenario(text, "x.yaml", s), err), ("accepted: " + text).c_str());
  return err;
}

}  // namespace

TEST_GROUP(SensorScenario){};

TEST(SensorScenario, EveryShapeReachesTheSensorFrames) {
  const std::string y = std::string(kHead) +
                        "simulation: {sensor_rate: 25}\n"
                        "obstacles:\n"
                        "  - {type: sphere, position: [0.4, 0.1, 0.5], velocity: [0, -0.05, 0], radius: 0.05}\n"
                        "  - {id: 9, type: capsule, position: [0.3, 0, 0.2], radius: 0.03, half_length: 0.1,\n"
                        "     orientation: [0.7071068, 0.7071068, 0, 0]}\n"
                        "  - {type: box, position: [0, 0.5, 0.1], size: [0.1, 0.2, 0.3]}\n";
  sim::Scenario s;
  std::string err;
  CHECK_TEXT(passed(sim::parse_scenario(y, "x.yaml", s), err), err.c_str());
  DOUBLES_EQUAL(25.0, s.sensor_rate, 0.0);
  CHECK_EQUAL(3U, s.obstacles.size());
  const hal::Obstacle sphere = sim::sensor_obstacle(s.obstacles[0], 2.0);
  CHECK_EQUAL(1, sphere.id);
  CHECK_TRUE(sphere.shape == hal::ObstacleShape::kSphere);
  DOUBLES_EQUAL(0.05, sphere.size_m[0], 0.0);
  DOUBLES_EQUAL(0.0, sphere.position_m[1], 1e-12);  // 0.1 - 2 s * 0.05 m/s
  DOUBLES_EQUAL(-0.05, sphere.velocity_m_s[1], 0.0);
  const hal::Obstacle capsule = sim::sensor_obstacle(s.obstacles[1], 2.0);
  CHECK_EQUAL(9, capsule.id);
  CHECK_TRUE(capsule.shape == hal::ObstacleShape::kCapsule);
  DOUBLES_EQUAL(0.03, capsule.size_m[0], 0.0);
  DOUBLES_EQUAL(0.1, capsule.size_m[1], 0.0);
  DOUBLES_EQUAL(std::sqrt(0.5), capsule.orientation_wxyz[1], 1e-6);
  DOUBLES_EQUAL(0.3, capsule.position_m[0], 0.0);  // no velocity: it stays
  const hal::Obstacle box = sim::sensor_obstacle(s.obstacles[2], 2.0);
  CHECK_EQUAL(3, box.id);
  CHECK_TRUE(box.shape == hal::ObstacleShape::kBox);
  DOUBLES_EQUAL(0.1, box.size_m[1], 1e-15);  // the frames carry half the edge lengths
  DOUBLES_EQUAL(0.15, box.size_m[2], 1e-15);
}

TEST(SensorScenario, TheOldObstacleFilesSpellingsNameTheNewOnes) {
  CHECK_TRUE(g_warm);
  const std::string sphere = "obstacles:\n  - {type: sphere, position: [0, 0, 0], size: [0.05]}\n";
  std::string err = parse_error(std::string(kHead) + sphere);
  CHECK_TEXT(err.find("x.yaml:5: obstacles[0].size: ") != std::string::npos, err.c_str());
  CHECK_TEXT(err.find("radius") != std::string::npos, err.c_str());
  err = parse_error(std::string(kHead) + "obstacles:\n  - {type: capsule, position: [0, 0, 0], size: [0.05, 0.1]}\n");
  CHECK_TEXT(err.find("obstacles[0].size: ") != std::string::npos, err.c_str());
  CHECK_TEXT(err.find("radius and half_length") != std::string::npos, err.c_str());
  // A file of the old format alone: the rate's spelling is named first.
  err = parse_error("rate_hz: 30\n" + sphere);
  CHECK_TEXT(err.find("x.yaml:1: rate_hz: ") != std::string::npos, err.c_str());
  CHECK_TEXT(err.find("simulation.sensor_rate") != std::string::npos, err.c_str());
  err = parse_error(sphere);
  CHECK_TEXT(err.find("obstacles[0].size: ") != std::string::npos, err.c_str());
}

// sim::SensorModel: the simulated sensor's timing and errors, as the scenario asks.
TEST_GROUP(SensorModel){};

namespace {

sim::Scenario moving_sphere(double vy = 0.2) {
  sim::Scenario s;
  sim::ScenarioObstacle o;
  o.id = 1;
  o.type = hal::ObstacleShape::kSphere;
  o.radius = 0.05;
  o.position = sim::Vec3(0.4, 0.0, 0.4);
  o.velocity = sim::Vec3(0.0, vy, 0.0);
  s.obstacles.push_back(o);
  return s;
}

}  // namespace

TEST(SensorModel, GivenALatencyLongerThanAPeriodThenEveryListArrivesInOrderWithItsCaptureTime) {
  sim::Scenario s = moving_sphere();
  s.sensor_rate = 15.0;
  s.sensor_latency = 0.07;  // more than the 66.7 ms period: two lists in flight at times
  sim::SensorModel m(s, 3.0);
  int delivered = 0;
  std::uint64_t last = 0;
  hal::ObstacleList l;
  for (int k = 0; k < 30; ++k) {
    const auto capture = static_cast<std::uint64_t>(std::llround(1e6 + k * 1e6 / 15.0));
    CHECK(m.capture(k / 15.0, capture));
    // Deliver up to just before the next capture.
    while (m.deliver(capture + 66000, l)) {
      ++delivered;
      CHECK_EQUAL(l.capture_us + 70000U, l.stamp_us);
      CHECK(l.stamp_us > last);
      last = l.stamp_us;
      DOUBLES_EQUAL(0.2 * static_cast<double>(l.capture_us - 1000000U) * 1e-6, l.items[0].position_m[1], 1e-6);
    }
  }
  CHECK(delivered >= 28);  // all but the last one or two, still in flight
}

TEST(SensorModel, GivenErrorsDropoutAndMissesThenTheyAreDrawnAsDeclaredAndTheSameForTheSameSeed) {
  sim::Scenario s = moving_sphere(0.0);  // 100 s of lists: it stays in the workspace
  s.sensor_noise = 0.004;
  s.sensor_velocity_noise = 0.02;
  s.sensor_dropout = 0.1;
  s.sensor_miss = 0.05;
  s.sensor_miss_burst = 3.0;
  s.sensor_seed = 7;
  const auto run = [](const sim::Scenario& sc, std::vector<double>& ys) {
    sim::SensorModel m(sc, 3.0);
    hal::ObstacleList l;
    int lists = 0, with = 0;
    double sum2 = 0.0, worst = 0.0;
    for (int k = 0; k < 3000; ++k) {
      const auto capture = static_cast<std::uint64_t>(1000000 + k * 33333);
      m.capture(k * 0.033333, capture);
      while (m.deliver(capture, l)) {
        ++lists;
        if (l.count == 0) continue;
        ++with;
        const double err = l.items[0].position_m[1];
        sum2 += err * err;
        worst = std::max(worst, std::abs(err));
        ys.push_back(l.items[0].position_m[1]);
      }
    }
    return std::array<double, 6>{static_cast<double>(lists), static_cast<double>(with), std::sqrt(sum2 / with), worst,
                                 static_cast<double>(m.dropped()), static_cast<double>(m.missed())};
  };
  std::vector<double> a, b;
  const auto r = run(s, a);
  // About 10 % of the lists lost; of those left, about 5 % x 3 of the obstacle's reports missed.
  DOUBLES_EQUAL(2700.0, r[0], 90.0);
  CHECK_EQUAL(3000, static_cast<int>(r[0] + r[4]));
  const double missed_fraction = r[5] / 3000.0;
  CHECK_TEXT(missed_fraction > 0.08 && missed_fraction < 0.22, std::to_string(missed_fraction).c_str());
  // The position error: sigma 4 mm, never beyond 3 sigma.
  DOUBLES_EQUAL(0.004, r[2], 0.0004);
  CHECK(r[3] <= 0.012 + 1e-12);
  // The same seed, the same lists; another seed, others.
  const auto r2 = run(s, b);
  CHECK(a == b);
  CHECK_EQUAL(r[0], r2[0]);
  s.sensor_seed = 8;
  std::vector<double> c;
  run(s, c);
  CHECK(a != c);
}

TEST(SensorModel, GivenJitterThenTheLatencyVariesWithinItsBoundAndTheListsStayInOrder) {
  sim::Scenario s = moving_sphere();
  s.sensor_latency = 0.1;
  s.sensor_latency_jitter = 0.04;
  sim::SensorModel m(s, 3.0);
  hal::ObstacleList l;
  std::uint64_t last = 0;
  std::uint64_t lo = ~0ULL, hi = 0;
  for (int k = 0; k < 600; ++k) {
    const auto capture = static_cast<std::uint64_t>(1000000 + k * 33333);
    m.capture(k * 0.033333, capture);
    while (m.deliver(capture, l)) {
      CHECK(l.stamp_us >= last);
      last = l.stamp_us;
      const std::uint64_t age = l.stamp_us - l.capture_us;
      lo = std::min(lo, age);
      hi = std::max(hi, age);
    }
  }
  CHECK(lo >= 60000U);
  CHECK(hi <= 140000U + 33333U);  // in order: a list waits for the one before it
  CHECK(hi - lo > 50000U);        // it does vary
}

TEST(SensorModel, GivenOutOfRangeSensorKeysThenTheScenarioNamesThem) {
  STRCMP_CONTAINS("simulation.sensor_latency_jitter: must be in [0, 0.05] s (at most simulation.sensor_latency)",
                  parse_error(std::string(kHead) + "simulation: {sensor_latency: 0.05, sensor_latency_jitter: 0.06}\n").c_str());
  STRCMP_CONTAINS("simulation.sensor_dropout: must be in [0, 0.9]",
                  parse_error(std::string(kHead) + "simulation: {sensor_dropout: 1}\n").c_str());
  STRCMP_CONTAINS("simulation.sensor_seed: must be a whole number >= 0",
                  parse_error(std::string(kHead) + "simulation: {sensor_seed: 1.5}\n").c_str());
  STRCMP_CONTAINS("at most 62 lists in flight",
                  parse_error(std::string(kHead) + "simulation: {sensor_rate: 100, sensor_latency: 0.9}\n").c_str());
  STRCMP_CONTAINS("simulation.sensor_bogus: unknown key",
                  parse_error(std::string(kHead) + "simulation: {sensor_bogus: 1}\n").c_str());
}

TEST(SensorModel, GivenADropoutThenTheDeclarationAllowsTheLossesItWillHave) {
  sim::Scenario s;
  CHECK_EQUAL(2, sim::sensor_declaration(s).lost_lists);  // lossless: the firmware's default
  s.sensor_dropout = 0.05;
  CHECK_EQUAL(4, sim::sensor_declaration(s).lost_lists);  // 0.05^5 = 3e-7 < 1e-6 < 0.05^4
  s.sensor_dropout = 0.1;
  CHECK_EQUAL(5, sim::sensor_declaration(s).lost_lists);
  s.sensor_dropout = 0.9;
  CHECK_EQUAL(10, sim::sensor_declaration(s).lost_lists);  // at most the firmware's 10
  s.sensor_noise = 0.004;
  DOUBLES_EQUAL(0.012, sim::sensor_declaration(s).noise_m, 1e-15);  // the 3 sigma bound
}
