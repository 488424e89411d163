#pragma once
// What the sim_host suites share about a scene: a small home-pose scene, its parser under a
// CppUTest check, the arm's upper-arm midpoint at the start, and yaml-cpp's lazy statics taken
// before CppUTest's per-test leak detector counts. Include it after <CppUTest/TestHarness.h>.
#include <string>

#include "kinematics/forward_kinematics.hpp"
#include "result_text.hpp"
#include "sim/scenario.hpp"

namespace sim_test {

inline bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

inline constexpr const char* kHomeScene = R"(name: t
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
target:
  position: [0.45, 0.0, 0.4]
obstacles:
  - name: A
    type: sphere
    position: [0.45, 0.2, 0.4]
    radius: 0.05
)";

// yaml-cpp allocates some statics the first time it parses (and the first time it fails): taken
// once, at static initialisation, before CppUTest's per-test leak detector starts counting.
inline const bool yaml_warmed = [] {
  sim::Scenario s;
  std::string err;
  (void)passed(sim::parse_scenario(kHomeScene, "t.yaml", s), err);
  (void)passed(sim::parse_scenario("name: [", "t.yaml", s), err);
  return true;
}();

inline sim::Scenario parse(const std::string& text) {
  sim::Scenario s;
  std::string err;
  CHECK_TEXT(passed(sim::parse_scenario(text, "t.yaml", s), err), err.c_str());
  return s;
}

// The midpoint of the upper arm (link 2) at the scene's start.
inline sim::Vec3 upper_arm_midpoint(const sim::Scenario& s) {
  kinematics::Data kin;
  kinematics::forward_kinematics(kinematics::j2n6s200(s.hand), s.start_q, kin);
  return 0.5 * (kin.frames[1].translation() + kin.frames[2].translation());
}

}  // namespace sim_test
