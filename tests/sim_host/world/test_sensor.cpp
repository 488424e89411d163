// The obstacle sensor's scenarios (`ivpf-sim sensor`, `ivpf-sim e2e`) are scenario files: every
// shape reaches the sensor frames' contents as the scenario gives it, and the old obstacle file's
// spellings are errors that name the scenario format's.
#include <cmath>
#include <string>

#include "sim/scenario.hpp"
#include "sim/sensor.hpp"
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
