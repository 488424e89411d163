// The sensor emulator's minimal scenario parser: good files load, bad ones are errors that say where.
#include <string>

#include "sim/obstacle_scenario.hpp"

#include <CppUTest/TestHarness.h>

namespace {
// yaml-cpp allocates some statics lazily on its first error paths; exercise them once before
// CppUTest's per-test leak detector starts counting.
const bool g_warm = [] {
  sim::ObstacleScenario sc;
  std::string err;
  for (const char* y : {"obstacles: [", "obstacles:\n  - {type: sphere, position: [0,0,x], size: [1]}\n",
                        "obstacles:\n  - {type: sphere, position: [0,0,0], size: [1], id: 300}\n", "rate_hz: x\n"}) {
    sim::parse_obstacle_scenario(y, sc, err);
  }
  return true;
}();
}  // namespace

TEST_GROUP(ObstacleScenario){};

TEST(ObstacleScenario, ParsesAllShapes) {
  CHECK_TRUE(g_warm);
  const char* y =
      "rate_hz: 25\n"
      "obstacles:\n"
      "  - {type: sphere, position: [0.4, 0.1, 0.5], velocity: [0, -0.05, 0], size: [0.05]}\n"
      "  - {id: 9, type: capsule, position: [0.3, 0, 0.2], size: [0.03, 0.1], orientation: [2, 0, 0, 0]}\n"
      "  - {type: box, position: [0, 0.5, 0.1], size: [0.1, 0.2, 0.3]}\n";
  sim::ObstacleScenario sc;
  std::string err;
  CHECK_TEXT(sim::parse_obstacle_scenario(y, sc, err), err.c_str());
  DOUBLES_EQUAL(25.0, sc.rate_hz, 0.0);
  CHECK_EQUAL(3U, sc.obstacles.size());
  CHECK_EQUAL(1, sc.obstacles[0].id);
  CHECK_EQUAL(9, sc.obstacles[1].id);
  DOUBLES_EQUAL(1.0, sc.obstacles[1].orientation_wxyz[0], 1e-12);
  CHECK_TRUE(sc.obstacles[2].shape == hal::ObstacleShape::kBox);
  const hal::Obstacle later = sim::obstacle_at(sc.obstacles[0], 2.0);
  DOUBLES_EQUAL(0.0, later.position_m[1], 1e-12);
}

TEST(ObstacleScenario, RejectsBadInputWithAMessage) {
  struct Row { const char* yaml; const char* want; };
  const Row rows[] = {
      {"obstacles: [", "YAML"},
      {"- 1\n- 2\n", "must be a map"},
      {"foo: 1\n", "obstacles: missing"},
      {"obstacles:\n  - {type: cone, position: [0,0,0], size: [1]}\n", "obstacles[0].type"},
      {"obstacles:\n  - {type: sphere, position: [0,0], size: [1]}\n", "obstacles[0].position"},
      {"obstacles:\n  - {type: sphere, position: [0,0,x], size: [1]}\n", "not a number"},
      {"obstacles:\n  - {type: sphere, position: [0,0,.nan], size: [1]}\n", "not finite"},
      {"obstacles:\n  - {type: box, position: [0,0,0], size: [1, -1, 1]}\n", "obstacles[0].size"},
      {"obstacles:\n  - {type: sphere, position: [0,0,0], size: [1], id: 300}\n", "obstacles[0].id"},
      {"rate_hz: -1\nobstacles: []\n", "rate_hz"},
      {"obstacles:\n  - {type: capsule, position: [0,0,0], size: [1, 1], orientation: [0,0,0,0]}\n", "zero quaternion"},
  };
  for (const Row& r : rows) {
    sim::ObstacleScenario sc;
    std::string err;
    CHECK_FALSE(sim::parse_obstacle_scenario(r.yaml, sc, err));
    CHECK_TEXT(err.find(r.want) != std::string::npos, (std::string{r.yaml} + " -> " + err).c_str());
  }
  sim::ObstacleScenario sc;
  std::string err;
  CHECK_FALSE(sim::load_obstacle_scenario("/nonexistent.yaml", sc, err));
}
