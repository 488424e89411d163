#pragma once
// The paper's result tables (Xia et al., tables 2-5 and section 3.5) and their side-by-side
// comparison with this simulator's runs.
#include <array>
#include <string>
#include <vector>

#include "sim/run_result.hpp"

namespace sim::experiments {

// One planner's column of a paper table, as printed in the paper ("-" where it gives none).
struct PaperColumn {
  const char* arrived;    // "yes" / "no" / "n/a"
  const char* collision;
  const char* time_s;
  const char* min_d1_cm;
};

struct PaperTable {
  const char* scenario;  // scenario name, e.g. "paper_static_1"
  const char* title;     // e.g. "Table 2: static obstacles I"
  PaperColumn rrt;
  PaperColumn vpf;
  PaperColumn ivpf;
};

// Tables 2-5 and the hardware experiment (only IVPF, minimum distance 2.5 cm).
const std::array<PaperTable, 5>& paper_tables();  // static, no heap
const PaperTable* find_paper_table(const std::string& scenario);

// A column of ours beside the paper's IVPF: IVPF again, run with a variant of the scenario (a
// second parameter set, the full-orientation extension of eq. 11). `label` heads it (at most 12
// characters show); a null `run` prints "n/a" (the variant does not apply to the scenario).
struct ExtraColumn {
  std::string label;
  const RunResult* run = nullptr;
};

// The paper's table for `scenario` with our runs beside it (runs in any order, by planner):
// arrived / collision / time / minimum d1, then ours only: RRT* planning time, minimum d2,
// final d0, path length; then one column per `extra`, ours only (the paper's IVPF numbers are in
// the IVPF column), on every row.
std::string format_paper_table(const std::string& scenario, const std::vector<RunResult>& runs,
                               const std::vector<ExtraColumn>& extra = {});

}  // namespace sim::experiments
