#include "sim/obstacle_scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace sim {

namespace {
bool read_vec(const YAML::Node& n, std::size_t min, std::size_t max, double* out, std::string& err,
              const std::string& what) {
  if (!n.IsSequence() || n.size() < min || n.size() > max) {
    err = what + ": expected a list of " + std::to_string(min) + (min == max ? "" : ".." + std::to_string(max)) +
          " numbers";
    return false;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    double v = 0.0;
    try {
      v = n[i].as<double>();
    } catch (const YAML::Exception&) {
      err = what + ": element " + std::to_string(i) + " is not a number";
      return false;
    }
    if (!std::isfinite(v)) {
      err = what + ": element " + std::to_string(i) + " is not finite";
      return false;
    }
    out[i] = v;
  }
  return true;
}
}  // namespace

bool parse_obstacle_scenario(const std::string& text, ObstacleScenario& out, std::string& error) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    error = std::string{"YAML: "} + e.what();
    return false;
  }
  ObstacleScenario sc;
  if (!root.IsMap()) {
    error = "the scenario must be a map with an `obstacles` list";
    return false;
  }
  if (root["rate_hz"]) {
    try {
      sc.rate_hz = root["rate_hz"].as<double>();
    } catch (const YAML::Exception&) {
      error = "rate_hz: not a number";
      return false;
    }
    if (!(sc.rate_hz > 0.0 && sc.rate_hz <= 1000.0)) {
      error = "rate_hz: must be in (0, 1000]";
      return false;
    }
  }
  const YAML::Node obs = root["obstacles"];
  if (!obs || !obs.IsSequence()) {
    error = "obstacles: missing or not a list";
    return false;
  }
  if (obs.size() > static_cast<std::size_t>(hal::kMaxObstacles)) {
    error = "obstacles: at most 16";
    return false;
  }
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const YAML::Node o = obs[i];
    const std::string where = "obstacles[" + std::to_string(i) + "]";
    if (!o.IsMap()) {
      error = where + ": not a map";
      return false;
    }
    hal::Obstacle ob;
    try {
      const int id = o["id"] ? o["id"].as<int>() : static_cast<int>(i) + 1;
      if (id < 0 || id > 255) {
        error = where + ".id: must be 0..255";
        return false;
      }
      ob.id = static_cast<std::uint8_t>(id);
      const std::string type = o["type"] ? o["type"].as<std::string>() : "";
      std::size_t nsize = 0;
      if (type == "sphere") {
        ob.shape = hal::ObstacleShape::kSphere;
        nsize = 1;
      } else if (type == "capsule") {
        ob.shape = hal::ObstacleShape::kCapsule;
        nsize = 2;
      } else if (type == "box") {
        ob.shape = hal::ObstacleShape::kBox;
        nsize = 3;
      } else {
        error = where + ".type: must be sphere, capsule or box";
        return false;
      }
      if (!read_vec(o["position"], 3, 3, ob.position_m.data(), error, where + ".position")) return false;
      if (o["velocity"] && !read_vec(o["velocity"], 3, 3, ob.velocity_m_s.data(), error, where + ".velocity")) {
        return false;
      }
      if (!read_vec(o["size"], nsize, nsize, ob.size_m.data(), error, where + ".size")) return false;
      for (std::size_t k = 0; k < nsize; ++k) {
        if (!(ob.size_m[k] > 0.0) || ob.size_m[k] > 6.5) {
          error = where + ".size: each must be in (0, 6.5] m";
          return false;
        }
      }
      if (o["orientation"]) {
        if (!read_vec(o["orientation"], 4, 4, ob.orientation_wxyz.data(), error, where + ".orientation")) {
          return false;
        }
        const auto& q = ob.orientation_wxyz;
        const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (n < 1e-6) {
          error = where + ".orientation: zero quaternion";
          return false;
        }
        for (double& c : ob.orientation_wxyz) c /= n;
      }
    } catch (const YAML::Exception& e) {
      error = where + ": " + e.what();
      return false;
    }
    sc.obstacles.push_back(ob);
  }
  out = sc;
  return true;
}

bool load_obstacle_scenario(const std::string& path, ObstacleScenario& out, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "cannot open " + path;
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  if (!parse_obstacle_scenario(ss.str(), out, error)) {
    error = path + ": " + error;
    return false;
  }
  return true;
}

hal::Obstacle obstacle_at(const hal::Obstacle& o0, double t_s) noexcept {
  hal::Obstacle o = o0;
  for (std::size_t k = 0; k < 3; ++k) {
    o.position_m[k] += o.velocity_m_s[k] * t_s;
  }
  return o;
}

}  // namespace sim
