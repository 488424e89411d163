// The controller's parameter sections (firmware/parameter_yaml.hpp): one reader for the firmware's
// configuration and the scenario files, one spelling per choice, retired spellings refused by
// name, the writer read back to the same set.
#include <numbers>
#include <string>
#include <vector>

#include "firmware/config/config_file.hpp"
#include "firmware/config/parameter_yaml.hpp"
#include "firmware/cycle/config.hpp"
#include "ivpf/parameters.hpp"
#include "result_text.hpp"
#include "sim/scenario.hpp"
#include "sim/scenario_writer.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

namespace {

const char* const kScene = R"(name: t
robot:
  start_deg: [275, 167.5, 57, 240, 82.5, 75]
target:
  position: [0.45, 0.0, 0.4]
)";

// `section` as the firmware's ivpf: mapping.
bool firmware_reads(const std::string& section, ivpf::Parameters& out, std::string& err) {
  firmware::cycle::Config c;
  const bool ok = passed(firmware::config::parse_config("ivpf:\n" + section, "fw.yaml", c), err);
  out = c.params;
  return ok;
}

// `section` (indented by two) as a scenario's planner.overrides.
bool scenario_reads(const std::string& section, ivpf::Parameters& out, std::string& err) {
  std::string indented;
  std::size_t start = 0;
  while (start < section.size()) {
    const std::size_t end = section.find('\n', start);
    indented += "  " + section.substr(start, end - start + 1);
    start = end == std::string::npos ? section.size() : end + 1;
  }
  sim::Scenario s;
  const bool ok =
      passed(sim::parse_scenario(std::string(kScene) + "planner:\n  overrides:\n" + indented, "sc.yaml", s), err);
  out = s.params;
  return ok;
}

// yaml-cpp allocates some statics lazily (first parse, first error paths); exercise them once
// before CppUTest's per-test leak detector starts counting.
const bool g_warm = [] {
  ivpf::Parameters p;
  std::string err;
  for (const char* y : {"  k: 1\n", "  kk: 1\n", "  orientation: point\n", "  k: x\n", "  tangential: 2\n"}) {
    (void)firmware_reads(y, p, err);
    (void)scenario_reads(y, p, err);
  }
  return true;
}();

std::vector<std::string> spellings(const char* choice) {
  std::vector<std::string> v;
  for (const char* const* s = ivpf::choice_parameter_values(choice); *s != nullptr; ++s) v.emplace_back(*s);
  return v;
}

}  // namespace

TEST_GROUP(ParameterYaml){};

// The table carries the spellings (one each, index = enum value) of all three choices.
TEST(ParameterYaml, TheTableSpellsEveryChoiceOnce) {
  CHECK(spellings("orientation") == (std::vector<std::string>{"none", "point_at_target", "full"}));
  CHECK(spellings("angular_law") == (std::vector<std::string>{"euler_xyz", "rotation_vector"}));
  CHECK(spellings("theta_rob_tar_origin") == (std::vector<std::string>{"arm_point", "obstacle_point"}));
  ivpf::Parameters p;
  CHECK(ivpf::set_choice_parameter(p, "orientation", "full"));
  CHECK(p.orientation == ivpf::OrientationMode::kFullOrientation);
  CHECK(ivpf::set_choice_parameter(p, "angular_law", "rotation_vector"));
  CHECK(p.angular_law == ivpf::AngularLaw::kRotationVector);
  CHECK_FALSE(ivpf::set_choice_parameter(p, "orientation", "point"));
  STRCMP_EQUAL("rotation_vector", ivpf::get_choice_parameter(p, "angular_law"));
}

// Every spelling of every choice, written by ivpf_parameters_yaml, is read back to the same value
// by the firmware's configuration and by a scenario's overrides.
TEST(ParameterYaml, EverySpellingRoundTripsThroughTheWriterAndBothReaders) {
  for (const char* const* name = ivpf::choice_parameter_names(); *name != nullptr; ++name) {
    for (const std::string& value : spellings(*name)) {
      ivpf::Parameters p = ivpf::tuned();
      CHECK(ivpf::set_choice_parameter(p, *name, value.c_str()));
      const std::string written = firmware::config::ivpf_parameters_yaml(p, "  ");
      STRCMP_CONTAINS(("  " + std::string(*name) + ": " + value + "\n").c_str(), written.c_str());
      ivpf::Parameters fw;
      ivpf::Parameters sc;
      std::string err;
      CHECK_TEXT(firmware_reads(written, fw, err), err.c_str());
      STRCMP_EQUAL(value.c_str(), ivpf::get_choice_parameter(fw, *name));
      // A scenario's overrides take the same lines (the writer's rad/s speed cap included).
      CHECK_TEXT(scenario_reads(written, sc, err), err.c_str());
      STRCMP_EQUAL(value.c_str(), ivpf::get_choice_parameter(sc, *name));
      STRCMP_EQUAL(written.c_str(), firmware::config::ivpf_parameters_yaml(fw, "  ").c_str());
      STRCMP_EQUAL(written.c_str(), firmware::config::ivpf_parameters_yaml(sc, "  ").c_str());
    }
  }
}

// The scenario writer spells the choices the same way, and its file reads back to them.
TEST(ParameterYaml, TheScenarioWriterUsesTheSameSpellings) {
  sim::Scenario s;
  std::string err;
  CHECK_TEXT(passed(sim::parse_scenario(kScene, "sc.yaml", s), err), err.c_str());
  s.params.orientation = ivpf::OrientationMode::kNone;
  s.params.angular_law = ivpf::AngularLaw::kRotationVector;
  const std::string y = sim::scenario_yaml(s);
  STRCMP_CONTAINS("    orientation: none\n", y.c_str());
  STRCMP_CONTAINS("    angular_law: rotation_vector\n", y.c_str());
  s.params.orientation = ivpf::OrientationMode::kFullOrientation;
  STRCMP_CONTAINS("    orientation: full\n", sim::scenario_yaml(s).c_str());
}

// A retired spelling is an error at its line that names the one to write, in either file.
TEST(ParameterYaml, ARetiredSpellingIsRefusedNamingItsReplacement) {
  ivpf::Parameters p;
  std::string err;
  CHECK_FALSE(firmware_reads("  k: 1e-8\n  orientation: point\n", p, err));
  STRCMP_EQUAL("fw.yaml:3: ivpf.orientation: 'point' is no longer accepted; write 'point_at_target'", err.c_str());
  CHECK_FALSE(scenario_reads("  orientation: point\n", p, err));
  STRCMP_EQUAL("sc.yaml:8: planner.overrides.orientation: 'point' is no longer accepted; write 'point_at_target'",
               err.c_str());
  CHECK_FALSE(firmware_reads("  angular_law: euler\n", p, err));
  STRCMP_CONTAINS("ivpf.angular_law: 'euler' is no longer accepted; write 'euler_xyz'", err.c_str());
  CHECK_FALSE(scenario_reads("  angular_law: rotvec\n", p, err));
  STRCMP_CONTAINS("planner.overrides.angular_law: 'rotvec' is no longer accepted; write 'rotation_vector'", err.c_str());
  // Anything else is refused with the spellings there are.
  CHECK_FALSE(firmware_reads("  orientation: 1\n", p, err));
  STRCMP_EQUAL("fw.yaml:2: ivpf.orientation: expected none, point_at_target or full", err.c_str());
  CHECK_FALSE(scenario_reads("  angular_law: euler_zyx\n", p, err));
  STRCMP_CONTAINS("planner.overrides.angular_law: expected euler_xyz or rotation_vector", err.c_str());
  STRCMP_EQUAL("point_at_target", firmware::config::replacement_spelling("orientation", "point"));
  CHECK(firmware::config::replacement_spelling("orientation", "euler") == nullptr);
}

// The same section text gives the same ivpf::Parameters in the firmware's configuration and in a
// scenario (both start from the tuned set), and the same errors.
TEST(ParameterYaml, BothReadersGiveTheSameParametersForTheSameSection) {
  const char* const sections[] = {
      "  k: 2.5e-8\n  rho_01: 0.15\n  rho_02: 0.4\n  orientation: full\n  angular_law: rotation_vector\n"
      "  theta_rob_tar_origin: obstacle_point\n  tangential: false\n  max_joint_speed_deg: 15\n",
      "  zeta: 1.25\n  max_joint_speed: 0.25\n  orientation: none\n  vpf: true\n",
      "  speed_scale: 0.5\n  tangent_advance: -0.01\n  d_threshold: 1.2\n",
  };
  for (const char* section : sections) {
    ivpf::Parameters fw;
    ivpf::Parameters sc;
    std::string err;
    CHECK_TEXT(firmware_reads(section, fw, err), err.c_str());
    CHECK_TEXT(scenario_reads(section, sc, err), err.c_str());
    STRCMP_EQUAL(firmware::config::ivpf_parameters_yaml(fw, "").c_str(), firmware::config::ivpf_parameters_yaml(sc, "").c_str());
  }
  ivpf::Parameters fw;
  std::string err;
  CHECK(firmware_reads(sections[0], fw, err));
  DOUBLES_EQUAL(15.0 * std::numbers::pi / 180.0, fw.max_joint_speed, 1e-15);
  CHECK(fw.theta_rob_tar_origin == ivpf::TargetAngleOrigin::kObstaclePoint);
  CHECK_FALSE(fw.tangential);
  // The errors name the same field and reason.
  for (const char* bad : {"  kk: 1\n", "  k: x\n", "  tangential: 2\n",
                          "  max_joint_speed: 0.2\n  max_joint_speed_deg: 10\n"}) {
    ivpf::Parameters p;
    std::string fw_err;
    std::string sc_err;
    CHECK_FALSE(firmware_reads(bad, p, fw_err));
    CHECK_FALSE(scenario_reads(bad, p, sc_err));
    const std::string reason = fw_err.substr(fw_err.find(": ivpf.") + 7);
    STRCMP_CONTAINS(reason.c_str(), sc_err.c_str());
  }
}

// set_ivpf_parameter takes a choice by the index of its spelling.
TEST(ParameterYaml, ChoicesByIndex) {
  ivpf::Parameters p;
  CHECK(firmware::config::set_ivpf_parameter(p, "orientation", 2.0));
  CHECK(p.orientation == ivpf::OrientationMode::kFullOrientation);
  CHECK(firmware::config::set_ivpf_parameter(p, "angular_law", 1.0));
  CHECK(p.angular_law == ivpf::AngularLaw::kRotationVector);
  CHECK(firmware::config::set_ivpf_parameter(p, "tangential", 0.0));
  CHECK_FALSE(p.tangential);
  CHECK_FALSE(firmware::config::set_ivpf_parameter(p, "orientation", 3.0));
  CHECK_FALSE(firmware::config::set_ivpf_parameter(p, "orientation_mode", 0.0));
}
