#pragma once
// Writing a Scenario back as a scenario file (the format of docs/scenarios.md) that
// load_scenario() reads into the same numbers: `sweep --export` and `ivpf-sim run` on the file
// reproduce the sweep's run exactly.
#include <string>

#include "hal/base/result.hpp"
#include "sim/scenario.hpp"

namespace sim {

// The scenario as YAML text. Every number is printed with %.17g (exact for doubles); the start
// pose is written in radians (start_rad), orientations as quaternions [w, x, y, z], and the
// controller parameters as the overrides of the named set that give exactly s.params and
// s.vpf_params. Exactness holds for orientations that are fixed points of the reader's
// normalisation (see canonical_orientation) and for parameters that the file format can express
// (the joint speed cap is written in degrees, the nearest double that reads back exactly).
std::string scenario_yaml(const Scenario& s);

// Writes scenario_yaml(s) to `path` (the errors of write_text_file).
hal::Result<> write_scenario(const Scenario& s, const std::string& path);

// The reader normalises every quaternion; this returns q normalised until normalising it again
// changes nothing, so that a scenario built in code carries the orientation its file will.
Quat canonical_orientation(const Quat& q);

}  // namespace sim
