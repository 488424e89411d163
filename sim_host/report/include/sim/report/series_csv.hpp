#pragma once
// A run's time series as CSV, one row a sample. Builds the text on the heap and writes it whole;
// no exceptions (the error names the file).
#include <string>

#include "hal/base/result.hpp"
#include "sim/run_result.hpp"

namespace sim::report {

// Writes the series as CSV (header: t, q1..q6, qd1..qd6, ee_x, ee_y, ee_z, d0, d1, d2, d_min,
// tangential, lambda, v_att, repulsive_pairs).
hal::Result<> write_csv(const RunResult& r, const std::string& path);

}  // namespace sim::report
