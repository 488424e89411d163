#pragma once
// The randomized sweep behind `ivpf-sim sweep`: scenarios built in code from a seed, in three
// families, and the statistics printed over them.
#include <string>
#include <vector>

#include "sim/simulation.hpp"

namespace sim {

enum class SweepFamily {
  kApproachingSphere,  // one 6-10 cm sphere flying at the arm at 0.05-0.5 m/s from a random direction
  kWall,               // a thin box wall across the straight line from the tool to the target
  kClutter,            // 3-8 static spheres (4-8 cm) around the workspace, none touching the start
};
const char* to_string(SweepFamily f) noexcept;

// Scenario `index` of the sweep with `seed`: family index % 3, everything else drawn from a
// generator seeded by (seed, index) alone, so scenario k is the same whatever N is. Start: the
// Kinova home pose; target: a random point in front of the arm; 10 s runs; RRT* 0.3 s.
Scenario make_sweep_scenario(unsigned seed, int index);

struct Distribution {
  int count = 0;
  double min = 0.0;
  double median = 0.0;
  double p90 = 0.0;
  double max = 0.0;
};
// Nearest-rank percentiles of the finite values (count 0 when there are none).
Distribution distribution(std::vector<double> values);

}  // namespace sim
