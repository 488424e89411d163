// The paper table formatter behind `ivpf-sim paper`: the paper's numbers beside ours.
#include <string>
#include <vector>

#include "sim/experiments/paper.hpp"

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
  const sim::experiments::PaperTable* t2 = sim::experiments::find_paper_table("paper_static_1");
  CHECK(t2 != nullptr);
  STRCMP_EQUAL("7.78", t2->rrt.time_s);
  STRCMP_EQUAL("5.1", t2->vpf.min_d1_cm);
  STRCMP_EQUAL("2.9", t2->ivpf.time_s);
  const sim::experiments::PaperTable* t3 = sim::experiments::find_paper_table("paper_static_2");
  STRCMP_EQUAL("6.22", t3->rrt.time_s);
  STRCMP_EQUAL("0.05", t3->vpf.min_d1_cm);
  STRCMP_EQUAL("6.38", t3->ivpf.time_s);
  const sim::experiments::PaperTable* t4 = sim::experiments::find_paper_table("paper_dynamic_1");
  STRCMP_EQUAL("yes", t4->rrt.collision);
  STRCMP_EQUAL("11.8", t4->ivpf.min_d1_cm);
  const sim::experiments::PaperTable* t5 = sim::experiments::find_paper_table("paper_dynamic_2");
  STRCMP_EQUAL("no", t5->rrt.arrived);
  STRCMP_EQUAL("6.1", t5->vpf.time_s);
  STRCMP_EQUAL("6.9", t5->ivpf.min_d1_cm);
  STRCMP_EQUAL("2.5", sim::experiments::find_paper_table("paper_hardware")->ivpf.min_d1_cm);
  CHECK(sim::experiments::find_paper_table("nope") == nullptr);
}

TEST(PaperTables, FormatterPrintsThePapersNumbersBesideOurs) {
  const std::vector<sim::RunResult> runs = {fake(sim::Planner::kIvpf, true, 3.25, 0.0123),
                                            fake(sim::Planner::kVpf, false, -1.0, 0.05),
                                            fake(sim::Planner::kRrt, true, 4.5, 0.02)};
  const std::string text = sim::experiments::format_paper_table("paper_static_1", runs);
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
      sim::experiments::format_paper_table("paper_static_1", runs, {{"paper set", &second}, {"full orient.", nullptr}});
  const std::string plain = sim::experiments::format_paper_table("paper_static_1", runs);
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
  const std::string text = sim::experiments::format_paper_table("paper_dynamic_2", {r});
  CHECK_TEXT(contains(text, "no (plan)"), text.c_str());
  CHECK_TEXT(contains(text, "RRT*: no path"), text.c_str());
}
