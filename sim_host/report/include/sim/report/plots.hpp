#pragma once
// Figures through gnuplot (Debian gnuplot-nox): for one scenario, d0, d1 and d2 against time with
// one panel per planner (like the paper's figures 4, 6, 8 and 10), and snapshots of the arm's
// collision bodies at five instants per planner (start, end, the closest approach and two between)
// with the obstacles drawn as their true shapes where they are at that instant, the tool path so
// far, the target and the closest pair, on equal axes. The data files and the gnuplot script are
// written next to the PNGs, so `cd DIR && gnuplot NAME.gp` re-renders them.
#include <string>
#include <vector>

#include "sim/run_result.hpp"

namespace sim::report {

// "pngcairo" when gnuplot has it, else "png", else "" (no gnuplot on PATH). Asked once.
const std::string& gnuplot_terminal();

struct PlotFiles {
  std::vector<std::string> data;    // NAME_PLANNER.dat, NAME_snapshots.dat
  std::string script;               // NAME.gp
  std::vector<std::string> images;  // NAME_distances.png, NAME_snapshots.png (when gnuplot ran)
};

// Writes the data and the script, then runs gnuplot when it is there. Returns false only when a
// file could not be written or gnuplot failed; a missing gnuplot leaves `warning` set and
// returns true (the figures are optional).
hal::Result<> write_plots(const Scenario& s, const std::vector<RunResult>& runs, const std::string& dir,
                          PlotFiles& files, std::string& warning);

}  // namespace sim::report
