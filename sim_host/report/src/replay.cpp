// The HTML replay of a run (see sim/report/replay.hpp): the page around the JSON of
// replay_json.cpp (its style sheet and script, assets/, embedded at build time; three.js inlined from
// Debian's libjs-three), the index page of an experiment, and the arm's bodies the page draws.
#include "sim/report/replay.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <utility>
#include <variant>

#include "ivpf/world/bodies.hpp"
#include "sim/text_file.hpp"

namespace sim::report {

// The page's style sheet and script (assets/replay.css, assets/replay_*.js, embedded at build time;
// the script's three parts share one function scope, opened and closed here).
const char* replay_page_style() noexcept;
const char* replay_page_script() noexcept;

namespace {

using ivpf::geometry::Shape;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string read_file(const std::string& path, bool& ok) {
  std::ifstream f(path, std::ios::binary);
  ok = static_cast<bool>(f);
  if (!ok) {
    return {};
  }
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace

std::vector<Shape> arm_bodies_at(const kinematics::Model& robot, const kinematics::JointVector& q) {
  const ivpf::world::ArmBodies bodies = ivpf::world::bodies_at(robot, q);
  return std::vector<Shape>(bodies.shape.begin(), bodies.shape.begin() + bodies.count);
}

ClosestPair closest_pair(const std::vector<Shape>& bodies, const Shape& obstacle) {
  const ivpf::world::Nearest n = ivpf::world::nearest_body(bodies.data(), static_cast<int>(bodies.size()), obstacle);
  ClosestPair best;
  best.distance = kInf;
  if (n.body >= 0) {
    best.distance = n.result.distance;
    best.body = n.body;
    best.on_arm = n.result.point_a;
    best.on_obstacle = n.result.point_b;
  }
  return best;
}

std::string three_js_dir() {
  const char* env = std::getenv("IVPF_THREE_JS_DIR");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string("/usr/share/javascript/three");
}

std::string replay_file_name(const RunResult& r) {
  return r.scenario + "_" + to_string(r.planner) + ".html";
}

std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

hal::Result<> write_replay(const Scenario& s, const RunResult& r, const std::string& path,
                           const ReplayOptions& opt) {
  const std::string dir = opt.three_dir.empty() ? three_js_dir() : opt.three_dir;
  bool ok = false;
  const std::string three = read_file(dir + "/three.min.js", ok);
  if (!ok) {
    return hal::failure(dir + "/three.min.js not found: the replay needs three.js from Debian's libjs-three "
                        "(scripts/install-deps installs it; IVPF_THREE_JS_DIR points elsewhere)");
  }
  const std::string orbit = read_file(dir + "/examples/js/controls/OrbitControls.js", ok);
  if (!ok) {
    return hal::failure(dir + "/examples/js/controls/OrbitControls.js not found (libjs-three)");
  }
  for (const std::string* js : {&three, &orbit}) {
    std::string lower = *js;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (lower.find("</script") != std::string::npos) {
      return hal::failure(dir + ": a three.js file contains '</script' and cannot be inlined");
    }
  }
  std::ostringstream f;
  const std::string title = r.scenario + " / " + to_string(r.planner) + ": ivpf-sim replay";
  f << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"generator\" content=\"ivpf-sim (sim_host/src/replay.cpp)\">\n"
    << "<title>" << html_escape(title) << "</title>\n<style>\n"
    << replay_page_style() << "</style>\n</head>\n<body>\n"
    << "<!-- three.js r111 from " << html_escape(dir) << " (Debian libjs-three, MIT licence), inlined "
    << "at write time -->\n<script>\n"
    << three << "\n</script>\n<script>\n"
    << orbit << "\n</script>\n"
    << "<script type=\"application/json\" id=\"replay-data\">"
    << replay_json(s, r, opt) << "</script>\n<script>\n"
    << "(function () {\n'use strict';\n" << replay_page_script() << "})();\n</script>\n</body>\n</html>\n";
  return write_text_file(path, f.str());
}

hal::Result<> write_replay_index(const std::string& path, const std::vector<ReplayIndexEntry>& entries) {
  std::ostringstream f;
  f << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<title>ivpf-sim paper: replays and tables</title>\n<style>\n"
    << "body { font: 14px/1.4 sans-serif; margin: 1.5em auto; max-width: 1100px; color: #222; }\n"
    << "pre { background: #f5f5f5; padding: 8px; overflow-x: auto; font-size: 12px; }\n"
    << "a.replay { display: inline-block; margin: 0 8px 4px 0; padding: 3px 10px; border: 1px solid #4e79a7;"
    << " border-radius: 4px; text-decoration: none; color: #4e79a7; }\n"
    << "img { max-width: 100%; border: 1px solid #ddd; margin: 4px 0; }\n</style>\n</head>\n<body>\n"
    << "<h1>ivpf-sim paper: replays and tables</h1>\n"
    << "<p>Each replay is a self-contained page (three.js inlined): the arm's collision bodies, the "
    << "obstacles, the target, the tool path and the closest pairs, with a linked distance plot. "
    << "See docs/results.md for how to read the tables.</p>\n";
  for (const ReplayIndexEntry& e : entries) {
    f << "<h2 id=\"" << html_escape(e.scenario) << "\">" << html_escape(e.scenario) << "</h2>\n<p>"
      << html_escape(e.description) << "</p>\n<p>";
    for (std::size_t i = 0; i < e.replays.size(); ++i) {
      f << "<a class=\"replay\" href=\"" << html_escape(e.replays[i]) << "\">replay: "
        << html_escape(i < e.planners.size() ? e.planners[i] : e.replays[i]) << "</a>";
    }
    f << "</p>\n<pre>" << html_escape(e.table) << "</pre>\n";
    for (const std::string& img : e.images) {
      f << "<p><img src=\"" << html_escape(img) << "\" alt=\"" << html_escape(img) << "\"></p>\n";
    }
  }
  f << "</body>\n</html>\n";
  return write_text_file(path, f.str());
}

}  // namespace sim::report
