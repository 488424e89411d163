// The paper table formatter and the sweep generator behind `ivpf-sim paper` and `ivpf-sim sweep`.
#include <algorithm>
#include <string>
#include <vector>

#include "sim/paper.hpp"
#include "sim/sweep.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

namespace {
bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

sim::RunResult fake(sim::Planner p, bool arrived, double time_s, double min_d1) {
  sim::RunResult r;
  r.scenario = "paper_static_1";
  r.planner = p;
  r.metrics.arrived = arrived;
  r.metrics.time_s = time_s;
  r.metrics.min_d1_m = min_d1;
  return r;
}
}  // namespace

TEST_GROUP(PaperTables){};

TEST(PaperTables, HoldsThePapersNumbers) {
  const sim::PaperTable* t2 = sim::find_paper_table("paper_static_1");
  CHECK(t2 != nullptr);
  STRCMP_EQUAL("7.78", t2->rrt.time_s);
  STRCMP_EQUAL("5.1", t2->vpf.min_d1_cm);
  STRCMP_EQUAL("2.9", t2->ivpf.time_s);
  const sim::PaperTable* t3 = sim::find_paper_table("paper_static_2");
  STRCMP_EQUAL("6.22", t3->rrt.time_s);
  STRCMP_EQUAL("0.05", t3->vpf.min_d1_cm);
  STRCMP_EQUAL("6.38", t3->ivpf.time_s);
  const sim::PaperTable* t4 = sim::find_paper_table("paper_dynamic_1");
  STRCMP_EQUAL("yes", t4->rrt.collision);
  STRCMP_EQUAL("11.8", t4->ivpf.min_d1_cm);
  const sim::PaperTable* t5 = sim::find_paper_table("paper_dynamic_2");
  STRCMP_EQUAL("no", t5->rrt.arrived);
  STRCMP_EQUAL("6.1", t5->vpf.time_s);
  STRCMP_EQUAL("6.9", t5->ivpf.min_d1_cm);
  STRCMP_EQUAL("2.5", sim::find_paper_table("paper_hardware")->ivpf.min_d1_cm);
  CHECK(sim::find_paper_table("nope") == nullptr);
}

TEST(PaperTables, FormatterPrintsThePapersNumbersBesideOurs) {
  const std::vector<sim::RunResult> runs = {fake(sim::Planner::kIvpf, true, 3.25, 0.0123),
                                            fake(sim::Planner::kVpf, false, -1.0, 0.05),
                                            fake(sim::Planner::kRrt, true, 4.5, 0.02)};
  const std::string text = sim::format_paper_table("paper_static_1", runs);
  CHECK_TEXT(contains(text, "Table 2"), text.c_str());
  CHECK_TEXT(contains(text, "7.78"), text.c_str());
  CHECK_TEXT(contains(text, "5.1"), text.c_str());
  CHECK_TEXT(contains(text, "2.9"), text.c_str());
  CHECK_TEXT(contains(text, "3.25"), text.c_str());  // our IVPF time
  CHECK_TEXT(contains(text, "1.23"), text.c_str());  // our IVPF minimum d1 in cm
  CHECK_TEXT(contains(text, "4.50"), text.c_str());
  CHECK_TEXT(contains(text, "arrived goal"), text.c_str());
  CHECK_TEXT(contains(text, "minimum d1 (cm)"), text.c_str());
}

TEST(PaperTables, EachVariantGetsAColumnOnEveryRow) {
  const std::vector<sim::RunResult> runs = {fake(sim::Planner::kIvpf, true, 3.25, 0.0123),
                                            fake(sim::Planner::kVpf, false, -1.0, 0.05),
                                            fake(sim::Planner::kRrt, true, 4.5, 0.02)};
  const sim::RunResult second = fake(sim::Planner::kIvpf, true, 2.75, 0.0456);
  const std::string text =
      sim::format_paper_table("paper_static_1", runs, {{"paper set", &second}, {"full orient.", nullptr}});
  const std::string plain = sim::format_paper_table("paper_static_1", runs);
  CHECK_TEXT(contains(text, "| paper set    | full orient."), text.c_str());
  // Row by row: the three-column table's line, then " | " and each variant's value in order.
  CHECK_TEXT(contains(text, "| 2.75         | n/a"), text.c_str());  // its time; n/a: not run
  CHECK_TEXT(contains(text, "| 4.56         | n/a"), text.c_str());  // its minimum d1 in cm
  CHECK_TEXT(contains(text, "3.25"), text.c_str());                  // the first IVPF is still there
  CHECK_TEXT(contains(text, "+--------------+-------------\n"), text.c_str());
  int lines = 0;
  int plain_lines = 0;
  for (char c : text) lines += c == '\n';
  for (char c : plain) plain_lines += c == '\n';
  CHECK_EQUAL(plain_lines, lines);
  // Every line but the title ends in the two columns.
  std::size_t pos = text.find('\n') + 1;
  int with_two = 0;
  for (std::size_t next; (next = text.find('\n', pos)) != std::string::npos; pos = next + 1) {
    const std::string line = text.substr(pos, next - pos);
    with_two += std::count(line.begin(), line.end(), '|') == 5 || line.find("+--------------+") != std::string::npos;
  }
  CHECK_EQUAL(lines - 1, with_two);
  CHECK_FALSE(contains(plain, "paper set"));
}

TEST(PaperTables, PlanningFailureIsShownWithItsNote) {
  sim::RunResult r = fake(sim::Planner::kRrt, false, -1.0, 0.0);
  r.metrics.planning_failed = true;
  r.metrics.note = "RRT*: no path";
  const std::string text = sim::format_paper_table("paper_dynamic_2", {r});
  CHECK_TEXT(contains(text, "no (plan)"), text.c_str());
  CHECK_TEXT(contains(text, "RRT*: no path"), text.c_str());
}

TEST_GROUP(Sweep){};

TEST(Sweep, GeneratorIsDeterministicForASeed) {
  for (int i = 0; i < 12; ++i) {
    const sim::Scenario a = sim::make_sweep_scenario(42, i);
    const sim::Scenario b = sim::make_sweep_scenario(42, i);
    STRCMP_EQUAL(a.name.c_str(), b.name.c_str());
    CHECK(a.target.position == b.target.position);
    LONGS_EQUAL(static_cast<long>(a.obstacles.size()), static_cast<long>(b.obstacles.size()));
    for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
      CHECK(a.obstacles[k].position == b.obstacles[k].position);
      CHECK(a.obstacles[k].velocity == b.obstacles[k].velocity);
      LONGS_EQUAL(static_cast<long>(a.obstacles[k].waypoints.size()), static_cast<long>(b.obstacles[k].waypoints.size()));
      DOUBLES_EQUAL(a.obstacles[k].radius, b.obstacles[k].radius, 0.0);
    }
  }
  // Another seed gives other scenarios.
  CHECK(sim::make_sweep_scenario(42, 0).target.position !=
        sim::make_sweep_scenario(43, 0).target.position);
}

TEST(Sweep, FamiliesMatchTheSpecification) {
  for (int i = 0; i < 33; ++i) {
    const sim::Scenario s = sim::make_sweep_scenario(7, i);
    switch (sim::sweep_family(i)) {
      case sim::SweepFamily::kApproachingSphere: {
        LONGS_EQUAL(1, static_cast<long>(s.obstacles.size()));
        const double v = sim::obstacle_velocity_at(s.obstacles[0], 0.0).norm();
        CHECK(v >= 0.05 - 1e-12 && v <= 0.3 + 1e-12);
        break;
      }
      case sim::SweepFamily::kWall:
        LONGS_EQUAL(1, static_cast<long>(s.obstacles.size()));
        CHECK(s.obstacles[0].type == hal::ObstacleShape::kBox);
        break;
      case sim::SweepFamily::kClutter:
        CHECK(s.obstacles.size() >= 1 && s.obstacles.size() <= 8);
        for (const sim::ScenarioObstacle& o : s.obstacles) {
          CHECK(o.velocity.isZero());
          CHECK(o.type == hal::ObstacleShape::kSphere);
        }
        break;
      case sim::SweepFamily::kWallBehind:
        CHECK(s.obstacles.size() >= 2 && s.obstacles.size() <= 3);
        STRCMP_EQUAL("wall", s.obstacles[0].name.c_str());
        break;
      case sim::SweepFamily::kSeveralMovers:
        CHECK(s.obstacles.size() >= 2 && s.obstacles.size() <= 4);
        for (const sim::ScenarioObstacle& o : s.obstacles) {
          CHECK(sim::obstacle_velocity_at(o, 0.0).norm() > 0.0);
        }
        break;
      default:
        CHECK(!s.obstacles.empty());
        break;
    }
  }
}

TEST(Sweep, DistributionUsesNearestRankAndSkipsNonFinite) {
  const sim::Distribution d =
      sim::distribution({5.0, 1.0, 3.0, 2.0, 4.0, 6.0, 7.0, 8.0, 9.0, 10.0, 1.0 / 0.0});
  LONGS_EQUAL(10, d.count);
  DOUBLES_EQUAL(1.0, d.min, 0.0);
  DOUBLES_EQUAL(5.0, d.median, 0.0);
  DOUBLES_EQUAL(9.0, d.p90, 0.0);
  DOUBLES_EQUAL(10.0, d.max, 0.0);
  LONGS_EQUAL(0, sim::distribution({}).count);
}
