#pragma once
// The interactive 3D replay of a run: one self-contained HTML file with three.js (Debian's
// libjs-three, inlined when the file is written), the arm's collision bodies and the obstacles at
// every replayed sample, the target, the tool path, the closest pair per obstacle, play/pause, a
// time slider, an orbit camera and a linked d0/d1/d2/d_min plot with the tangential mode, the
// safety layer's activity and the contacts marked on its timeline. docs/results.md, "Replays".
#include <string>
#include <vector>

#include "ivpf/geometry/shapes.hpp"
#include "sim/run_result.hpp"

namespace sim::report {

// Where the three.js files are looked for: $IVPF_THREE_JS_DIR when set, else libjs-three's install
// path /usr/share/javascript/three. The writer needs three.min.js and
// examples/js/controls/OrbitControls.js there.
std::string three_js_dir();

// The replayed samples: the series decimated to at most `rate_hz` (every k-th sample,
// k = max(1, floor(rate of the series / rate_hz)), and always the last one).
struct ReplayOptions {
  double rate_hz = 50.0;
  std::string three_dir;  // empty: three_js_dir()
};

// Indices of the samples a replay shows (exposed for the tests).
std::vector<std::size_t> replay_sample_indices(const RunResult& r, double rate_hz);

// The replay's data as one JSON object (what the page embeds; format "ivpf-replay/1", fields in
// replay.cpp). Characters that could end the embedding <script> element are escaped.
std::string replay_json(const Scenario& s, const RunResult& r, const ReplayOptions& opt);

// The whole page. False with `error` when three.js is not found (names libjs-three and
// scripts/install-deps) or the file cannot be written.
hal::Result<> write_replay(const Scenario& s, const RunResult& r, const std::string& path,
                           const ReplayOptions& opt);

// One experiment of `ivpf-sim paper` on the index page: its table (preformatted text), the replays
// and the figures (file names relative to the index).
struct ReplayIndexEntry {
  std::string scenario;
  std::string description;
  std::string table;
  std::vector<std::string> replays;  // e.g. paper_static_2_ivpf.html
  std::vector<std::string> planners; // the replays' planners, same order
  std::vector<std::string> images;
};

// index.html: every experiment's table, links to its replays, its figures.
hal::Result<> write_replay_index(const std::string& path, const std::vector<ReplayIndexEntry>& entries);

// The arm's collision bodies in world coordinates at q (ivpf::world::bodies_at): what the
// controller and the metrics measure distances to.
std::vector<ivpf::geometry::Shape> arm_bodies_at(const kinematics::Model& robot,
                                                 const kinematics::JointVector& q);

// The closest pair between the arm's bodies and one obstacle (ivpf::world::nearest_body):
// distance (inf when no body gave a finite one), the body (index into Model::bodies, -1 for
// none) and the two witness points.
struct ClosestPair {
  double distance = 0.0;
  int body = -1;
  Vec3 on_arm = Vec3::Zero();
  Vec3 on_obstacle = Vec3::Zero();
};
ClosestPair closest_pair(const std::vector<ivpf::geometry::Shape>& bodies,
                         const ivpf::geometry::Shape& obstacle);

// "SCENARIO_PLANNER.html", the name `run --out` and `paper` give a replay.
std::string replay_file_name(const RunResult& r);

// Escapes text for HTML element content and attribute values (& < > " ').
std::string html_escape(const std::string& s);

}  // namespace sim::report
