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
// time_s < 0: the run does not arrive, and stops short without a contact (static I: no configuration
// of the real hand reaches its target clear of both spheres, docs/results.md "The whole arm").
struct PaperRef {
  const char* name;
  double time_s;
  double min_d1_m;
};
constexpr double kBlocked = -1.0;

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
    CHECK_FALSE_TEXT(m.collision, r.name);
    LONGS_EQUAL_TEXT(0, static_cast<long>(m.contacts.size()), r.name);
    DOUBLES_EQUAL_TEXT(r.min_d1_m, m.min_d1_m, 0.005, r.name);
    if (r.time_s == kBlocked) {
      CHECK_FALSE_TEXT(m.arrived, r.name);
      CHECK_TEXT(m.final_d0_m > s.tolerance, r.name);
    } else {
      CHECK_TEXT(m.arrived, r.name);
      DOUBLES_EQUAL_TEXT(r.time_s, m.time_s, 0.5, r.name);
    }
  }
}

// Eq. (11) as printed (the scenario files' orientation: point_at_target), through what runs on the
// arm: the firmware's cycle with every layer (the simulator's default). Static I stops short: the
// safety layer holds the hand 5 mm from the spheres.
TEST(PaperExperiments, IvpfArrivesWithoutCollisionWhereTheHandFits) {
  for (const char* name : {"paper_static_1", "paper_static_2", "paper_dynamic_1", "paper_dynamic_2",
                           "paper_hardware"}) {
    CHECK_TEXT(load(name).params.orientation == ivpf::OrientationMode::kPointAtTarget, name);
  }
  const PaperRef refs[] = {{"paper_static_1", kBlocked, 0.0050},
                           {"paper_static_2", 12.97, 0.0203},
                           {"paper_dynamic_1", 5.28, 0.0963},
                           {"paper_dynamic_2", 9.71, 0.0424},
                           {"paper_hardware", 9.69, 0.0097}};  // the way round (docs/route.md)
  check_arrivals(refs, 5, sim::Layers::kFull);
}

// The paper's method alone (ivpf::step, --layers field): no contact anywhere; it arrives where the
// hand fits, but in the hardware experiment, where only the way round (a firmware layer) arrives in
// the run's time.
TEST(PaperExperiments, TheFieldAloneArrivesWithoutCollisionWhereTheHandFits) {
  const PaperRef refs[] = {{"paper_static_1", kBlocked, 0.0028},
                           {"paper_static_2", 14.02, 0.0265},
                           {"paper_dynamic_1", 4.75, 0.0956},
                           {"paper_dynamic_2", 9.70, 0.0424},
                           {"paper_hardware", kBlocked, 0.0038}};
  check_arrivals(refs, 5, sim::Layers::kField);
}

// The paper set (Table 1 with s, rho_g0, a and k changed; docs/ivpf.md, "The paper set") arrives
// without collision in the five experiments, through every layer and with the field alone, where
// Table 1 taken literally stalls in all five.
TEST(PaperExperiments, ThePaperSetArrivesWithoutCollisionWhereTheHandFits) {
  const PaperRef refs[] = {{"paper_static_1", kBlocked, 0.0050},
                           {"paper_static_2", 12.25, 0.0251},
                           {"paper_dynamic_1", 4.88, 0.1111},
                           {"paper_dynamic_2", 10.36, 0.0715},
                           {"paper_hardware", 10.18, 0.0070}};
  check_arrivals(refs, 5, sim::Layers::kFull, "paper");
}

// The paper set with the field alone: no contact; static II now stalls 1.7 cm short (the wider
// real hand), the hardware experiment does not arrive in the run's time.
TEST(PaperExperiments, ThePaperSetWithTheFieldAloneNeverTouches) {
  const PaperRef refs[] = {{"paper_static_1", kBlocked, 0.0011},
                           {"paper_static_2", kBlocked, 0.0270},
                           {"paper_dynamic_1", 4.22, 0.1075},
                           {"paper_dynamic_2", 9.94, 0.0721},
                           {"paper_hardware", kBlocked, 0.0038}};
  check_arrivals(refs, 5, sim::Layers::kField, "paper");
}

// The project's extension of eq. (11) to the target's whole orientation (ivpf-sim paper's column
// "full orient."), from the same starts: with the real hand it arrives in none of static I,
// dynamic I and static II (whose start was chosen for eq. (11) as printed), and touches nothing.
TEST(PaperExperiments, TheFullOrientationExtensionNeverTouches) {
  const PaperRef refs[] = {{"paper_static_1", kBlocked, 0.0050}, {"paper_dynamic_1", kBlocked, 0.0989}};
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

TEST(PaperExperiments, OpenLoopRrtFindsNoGoalInDynamicI) {
  IGNORE_ALL_LEAKS_IN_TEST();  // OMPL's singletons, as above
  // The target between A (at its start) and B: no configuration of the real hand reaches it clear
  // of both (docs/results.md, "The whole arm"), so RRT* has no goal to plan to.
  const sim::Metrics m = simulate("paper_dynamic_1", sim::Planner::kRrt);
  CHECK_TRUE(m.planning_failed);
  CHECK_TEXT(m.note.find("no collision-free goal configuration") != std::string::npos, m.note.c_str());
  CHECK_FALSE(m.collision);
}
