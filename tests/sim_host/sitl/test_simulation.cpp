// The paper's experiments as regressions: runs are deterministic; the qualitative outcomes of
// tables 2-5 hold and the metrics stay within stated tolerances of the committed reference values.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include "sim/scenario_writer.hpp"
#include "sim/sitl/simulation.hpp"
#include "result_text.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

#ifndef IVPF_SCENARIO_DIR
#error "IVPF_SCENARIO_DIR must point at scenarios/"
#endif

namespace {

sim::Scenario load(const char* name) {
  sim::Scenario s;
  std::string err;
  const std::string path = std::string(IVPF_SCENARIO_DIR) + "/" + name + ".yaml";
  CHECK_TEXT(passed(sim::load_scenario(path, s), err), err.c_str());
  return s;
}

sim::Metrics simulate(const char* name, sim::Planner p) {
  sim::sitl::RunOptions o;
  o.record = false;
  return sim::sitl::run(load(name), p, o).metrics;
}

}  // namespace

TEST_GROUP(PaperExperiments){};

TEST(PaperExperiments, RunsAreDeterministic) {
  const sim::Metrics a = simulate("paper_dynamic_2", sim::Planner::kIvpf);
  const sim::Metrics b = simulate("paper_dynamic_2", sim::Planner::kIvpf);
  DOUBLES_EQUAL(a.time_s, b.time_s, 0.0);
  DOUBLES_EQUAL(a.min_d1_m, b.min_d1_m, 0.0);
  DOUBLES_EQUAL(a.path_length_m, b.path_length_m, 0.0);
}

// Reference values committed from `ivpf-sim paper` (docs/results.md); tolerances: arrival time
// +-0.5 s, minimum distances +-0.5 cm. A change of the controller that moves them must update
// the reference here and the results in docs/results.md together.
struct PaperRef {
  const char* name;
  double time_s;
  double min_d1_m;
};

// The target orientation of check_arrivals' runs: the scenario file's, or the project's extension
// to the target's whole orientation.
enum class Orientation : std::uint8_t { kAsInFile, kFull };

void check_arrivals(const PaperRef* refs, int n, sim::Layers layers, const char* set = nullptr,
                    Orientation orientation = Orientation::kAsInFile) {
  for (int i = 0; i < n; ++i) {
    const PaperRef& r = refs[i];
    sim::sitl::RunOptions o;
    o.record = false;
    o.layers = layers;
    sim::Scenario s = load(r.name);
    if (set != nullptr) {
      CHECK_TEXT(sim::use_parameter_set(s, set), set);
    }
    if (orientation == Orientation::kFull) {
      CHECK_TEXT(s.target.has_orientation, r.name);
      s.params.orientation = ivpf::OrientationMode::kFullOrientation;
    }
    const sim::Metrics m = sim::sitl::run(s, sim::Planner::kIvpf, o).metrics;
    CHECK_TEXT(m.arrived, r.name);
    CHECK_FALSE_TEXT(m.collision, r.name);
    LONGS_EQUAL_TEXT(0, static_cast<long>(m.contacts.size()), r.name);
    DOUBLES_EQUAL_TEXT(r.time_s, m.time_s, 0.5, r.name);
    DOUBLES_EQUAL_TEXT(r.min_d1_m, m.min_d1_m, 0.005, r.name);
  }
}

// Eq. (11) as printed (the scenario files' orientation: point_at_target), through what runs on the
// arm: the firmware's cycle with every layer (the simulator's default).
TEST(PaperExperiments, IvpfArrivesWithoutCollisionEverywhere) {
  for (const char* name : {"paper_static_1", "paper_static_2", "paper_dynamic_1", "paper_dynamic_2",
                           "paper_hardware"}) {
    CHECK_TEXT(load(name).params.orientation == ivpf::OrientationMode::kPointAtTarget, name);
  }
  const PaperRef refs[] = {{"paper_static_1", 4.41, 0.0067},
                           {"paper_static_2", 10.19, 0.0336},
                           {"paper_dynamic_1", 5.07, 0.0972},
                           {"paper_dynamic_2", 5.95, 0.0736},
                           {"paper_hardware", 9.42, 0.0084}};  // the way round (docs/route.md): 39.03 s without it
  check_arrivals(refs, 5, sim::Layers::kFull);
}

// The paper's method alone (ivpf::step, --layers field): every experiment arrives without contact.
TEST(PaperExperiments, TheFieldAloneArrivesWithoutCollisionEverywhere) {
  const PaperRef refs[] = {{"paper_static_1", 5.02, 0.0042},
                           {"paper_static_2", 11.70, 0.0315},
                           {"paper_dynamic_1", 4.71, 0.0968},
                           {"paper_dynamic_2", 5.66, 0.0726},
                           {"paper_hardware", 32.33, 0.0036}};
  check_arrivals(refs, 5, sim::Layers::kField);
}

// The paper set (Table 1 with s, rho_g0, a and k changed; docs/ivpf.md, "The paper set") arrives
// without collision in the five experiments, through every layer and with the field alone, where
// Table 1 taken literally stalls in all five.
TEST(PaperExperiments, ThePaperSetArrivesWithoutCollisionEverywhere) {
  const PaperRef refs[] = {{"paper_static_1", 4.09, 0.0079},
                           {"paper_static_2", 10.07, 0.0328},
                           {"paper_dynamic_1", 4.77, 0.1193},
                           {"paper_dynamic_2", 7.26, 0.0736},
                           {"paper_hardware", 9.39, 0.0085}};
  check_arrivals(refs, 5, sim::Layers::kFull, "paper");
}

TEST(PaperExperiments, ThePaperSetArrivesWithTheFieldAlone) {
  const PaperRef refs[] = {{"paper_static_1", 5.15, 0.0036},
                           {"paper_static_2", 9.86, 0.0337},
                           {"paper_dynamic_1", 4.42, 0.1168},
                           {"paper_dynamic_2", 7.21, 0.0741},
                           {"paper_hardware", 31.60, 0.0036}};
  check_arrivals(refs, 5, sim::Layers::kField, "paper");
}

// The project's extension of eq. (11) to the target's whole orientation (ivpf-sim paper's column
// "full orient."), from the same starts: it arrives in static I and dynamic I, and stalls in static
// II, whose start was chosen for eq. (11) as printed (the file's header; from Kinova's home pose
// the extension arrives there).
TEST(PaperExperiments, TheFullOrientationExtensionArrivesInStaticIAndDynamicI) {
  const PaperRef refs[] = {{"paper_static_1", 4.14, 0.0080}, {"paper_dynamic_1", 5.68, 0.0984}};
  check_arrivals(refs, 2, sim::Layers::kFull, nullptr, Orientation::kFull);
  sim::Scenario s = load("paper_static_2");
  s.params.orientation = ivpf::OrientationMode::kFullOrientation;
  sim::sitl::RunOptions o;
  o.record = false;
  const sim::Metrics m = sim::sitl::run(s, sim::Planner::kIvpf, o).metrics;
  CHECK_FALSE(m.arrived);
  CHECK_FALSE(m.collision);
  CHECK(m.final_d0_m > 0.1);  // 21 cm short, in front of the wall
}

TEST(PaperExperiments, Table1TakenLiterallyStallsEverywhere) {
  for (const char* name : {"paper_static_1", "paper_static_2", "paper_dynamic_1", "paper_dynamic_2",
                           "paper_hardware"}) {
    sim::Scenario s = load(name);
    CHECK(sim::use_parameter_set(s, "table1"));
    sim::sitl::RunOptions o;
    o.record = false;
    o.layers = sim::Layers::kField;
    const sim::Metrics m = sim::sitl::run(s, sim::Planner::kIvpf, o).metrics;
    CHECK_FALSE_TEXT(m.arrived, name);
    CHECK_FALSE_TEXT(m.collision, name);
    CHECK_TEXT(m.final_d0_m > 0.2, name);  // 27-59 cm short (docs/ivpf.md)
  }
}

TEST(PaperExperiments, VpfStallsInFrontOfStaticObstacles) {
  for (const char* name : {"paper_static_1", "paper_static_2"}) {
    const sim::Metrics m = simulate(name, sim::Planner::kVpf);
    CHECK_FALSE_TEXT(m.arrived, name);
    CHECK_FALSE_TEXT(m.collision, name);
    CHECK_TEXT(m.final_d0_m > 0.05, name);  // the paper: 7.4 cm short in experiment A
  }
}

TEST(PaperExperiments, OpenLoopRrtHitsTheObstacleMovingAtJoint3) {
  // OMPL keeps process-lifetime singletons that the per-test leak check would report (valgrind
  // shows them freed at exit; see test_rrt_planner.cpp).
  IGNORE_ALL_LEAKS_IN_TEST();
  const sim::Metrics m = simulate("paper_dynamic_2", sim::Planner::kRrt);
  CHECK_FALSE(m.planning_failed);
  CHECK(m.collision);
  CHECK(m.collision_time_s < 1.5);  // the paper: at 1.02 s
}

TEST(PaperExperiments, OpenLoopRrtHitsTheMovingSphereOfDynamicI) {
  IGNORE_ALL_LEAKS_IN_TEST();  // OMPL's singletons, as above
  const sim::Metrics m = simulate("paper_dynamic_1", sim::Planner::kRrt);
  CHECK_FALSE(m.planning_failed);
  CHECK(m.collision);
  STRCMP_EQUAL("A", m.collision_with.c_str());
  CHECK(m.collision_time_s < 1.5);  // the paper: at 1.5 s; this start: 0.78-0.94 s for 9 of seeds 1-10
}
