#pragma once
// A run's result as JSON (nlohmann-json): the `run --json` object, the per-scene records of
// `sweep --json` and what `sweep --merge` reads back. The time series is not part of it.
//
// Non-finite numbers are written as null (JSON has no infinity). Reading back, a null distance
// is +infinity (no such obstacle) unless the run never happened (planning failed: NaN), and a
// null time is -1 (never), so from_json(to_json(r)) gives r's metrics back exactly.
#include <string>

#include <nlohmann/json.hpp>

#include "hal/base/result.hpp"
#include "sim/run_result.hpp"

namespace sim::report {

// Scenario, planner, every metric (contacts, the three contact counts, layers, layer counts).
nlohmann::json to_json(const RunResult& r);

// The inverse of to_json (series left empty). The error names the field when `j` is not such an
// object.
hal::Result<> from_json(const nlohmann::json& j, RunResult& r);

// The metrics as one JSON object (the `run --json` format): to_json(r).dump().
std::string metrics_json(const RunResult& r);

}  // namespace sim::report
