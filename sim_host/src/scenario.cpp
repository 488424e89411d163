// Scenario files: YAML through yaml-cpp, every error naming the file, the line and the field.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "sim/scenario.hpp"

namespace sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct ParseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& n, const std::string& field, const std::string& msg) const {
    std::ostringstream s;
    s << file_;
    if (n.IsDefined() && n.Mark().line >= 0) {
      s << ":" << n.Mark().line + 1;
    }
    s << ": " << field << ": " << msg;
    throw ParseError(s.str());
  }

  double number(const YAML::Node& n, const std::string& field) const {
    if (!n.IsDefined() || !n.IsScalar()) {
      fail(n, field, "expected a number");
    }
    double v = 0.0;
    if (!YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
      fail(n, field, "expected a finite number, got '" + n.Scalar() + "'");
    }
    return v;
  }

  double number_or(const YAML::Node& parent, const char* key, double def, const std::string& field) const {
    const YAML::Node n = parent[key];
    return n.IsDefined() ? number(n, field) : def;
  }

  double positive(const YAML::Node& n, const std::string& field) const {
    const double v = number(n, field);
    if (!(v > 0.0)) {
      fail(n, field, "must be > 0");
    }
    return v;
  }

  std::string text(const YAML::Node& n, const std::string& field) const {
    if (!n.IsDefined() || !n.IsScalar()) {
      fail(n, field, "expected a string");
    }
    return n.Scalar();
  }

  bool boolean(const YAML::Node& n, const std::string& field) const {
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
      fail(n, field, "expected true or false");
    }
    return v;
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vec(const YAML::Node& n, const std::string& field) const {
    if (!n.IsDefined() || !n.IsSequence() || n.size() != static_cast<std::size_t>(N)) {
      fail(n, field, "expected a list of " + std::to_string(N) + " numbers");
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) {
      v[i] = number(n[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]");
    }
    return v;
  }

  Quat quaternion(const YAML::Node& n, const std::string& field) const {
    const Eigen::Vector4d q = vec<4>(n, field);
    const double norm = q.norm();
    if (std::abs(norm - 1.0) > 1e-3) {
      fail(n, field, "expected a unit quaternion [w, x, y, z] (norm is " + std::to_string(norm) + ")");
    }
    return Quat(q[0], q[1], q[2], q[3]).normalized();
  }

  // orientation: [w, x, y, z]  or  rpy_deg: [roll, pitch, yaw] (fixed axes, R = Rz Ry Rx)
  Quat orientation(const YAML::Node& parent, const std::string& field) const {
    if (parent["orientation"] && parent["rpy_deg"]) {
      fail(parent["rpy_deg"], field, "give either orientation or rpy_deg, not both");
    }
    if (parent["orientation"]) {
      return quaternion(parent["orientation"], field + ".orientation");
    }
    if (parent["rpy_deg"]) {
      const Vec3 rpy = vec<3>(parent["rpy_deg"], field + ".rpy_deg") * kDeg;
      return Quat(Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
                  Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()));
    }
    return Quat::Identity();
  }

  void only_keys(const YAML::Node& n, const std::string& field,
                 std::initializer_list<const char*> keys) const {
    if (!n.IsMap()) {
      fail(n, field, "expected a mapping");
    }
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      bool ok = false;
      for (const char* allowed : keys) {
        ok = ok || k == allowed;
      }
      if (!ok) {
        std::string list;
        for (const char* allowed : keys) {
          list += list.empty() ? allowed : std::string(", ") + allowed;
        }
        fail(kv.first, field.empty() ? k : field + "." + k, "unknown key (expected one of: " + list + ")");
      }
    }
  }

 private:
  std::string file_;
};

// Scenario files give the joint speed cap in degrees (max_joint_speed_deg), not in rad/s.
bool is_numeric_parameter(const std::string& key) {
  for (const char* const* n = ivpf::parameter_names(); *n != nullptr; ++n) {
    if (key == *n) {
      return true;
    }
  }
  return false;
}

void apply_overrides(const Reader& rd, const YAML::Node& node, const std::string& field,
                     ivpf::Parameters& p, bool vpf) {
  if (!node.IsDefined()) {
    return;
  }
  if (!node.IsMap()) {
    rd.fail(node, field, "expected a mapping of parameter names to values");
  }
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    const std::string f = field + "." + key;
    bool done = false;
    if (key != "max_joint_speed" && is_numeric_parameter(key)) {
      ivpf::set_parameter(p, key.c_str(), rd.number(kv.second, f));
      done = true;
    } else if (key == "max_joint_speed_deg") {
      p.max_joint_speed = rd.number(kv.second, f) * kDeg;
      done = true;
    } else if (key == "tangential") {
      if (!vpf) {
        p.tangential = rd.boolean(kv.second, f);
      }
      done = true;
    } else if (key == "orientation") {
      const std::string v = rd.text(kv.second, f);
      ivpf::OrientationMode mode{};
      if (v == "none") {
        mode = ivpf::OrientationMode::kNone;
      } else if (v == "point_at_target") {
        mode = ivpf::OrientationMode::kPointAtTarget;
      } else if (v == "full") {
        mode = ivpf::OrientationMode::kFullOrientation;
      } else {
        rd.fail(kv.second, f, "expected none, point_at_target or full");
      }
      if (!vpf) {
        p.orientation = mode;
      }
      done = true;
    } else if (const char* const* values = ivpf::choice_parameter_values(key.c_str())) {
      // The choices of ivpf's one table (e.g. theta_rob_tar_origin).
      const std::string v = rd.text(kv.second, f);
      if (!ivpf::set_choice_parameter(p, key.c_str(), v.c_str())) {
        std::string expected = "expected";
        for (const char* const* e = values; *e != nullptr; ++e) {
          expected += std::string(e == values ? " " : e[1] == nullptr ? " or " : ", ") + *e;
        }
        rd.fail(kv.second, f, expected);
      }
      done = true;
    } else if (key == "angular_law") {
      const std::string v = rd.text(kv.second, f);
      if (v == "euler_xyz") {
        p.angular_law = ivpf::AngularLaw::kEulerXyz;
      } else if (v == "rotation_vector") {
        p.angular_law = ivpf::AngularLaw::kRotationVector;
      } else {
        rd.fail(kv.second, f, "expected euler_xyz or rotation_vector");
      }
      done = true;
    }
    if (!done) {
      rd.fail(kv.first, f, "unknown parameter");
    }
  }
  if (const char* err = ivpf::validate(p)) {
    rd.fail(node, field, err);
  }
}

ScenarioObstacle parse_obstacle(const Reader& rd, const YAML::Node& n, const std::string& field, int index) {
  rd.only_keys(n, field, {"name", "id", "type", "position", "radius", "half_length", "size",
                          "orientation", "rpy_deg", "velocity", "waypoints"});
  ScenarioObstacle o;
  o.name = n["name"] ? rd.text(n["name"], field + ".name") : "obstacle_" + std::to_string(index + 1);
  o.id = n["id"] ? static_cast<int>(rd.number(n["id"], field + ".id")) : index + 1;
  const std::string type = rd.text(n["type"], field + ".type");
  o.position = rd.vec<3>(n["position"], field + ".position");
  o.orientation = rd.orientation(n, field);
  if (type == "sphere") {
    o.type = ObstacleType::kSphere;
    o.radius = rd.positive(n["radius"], field + ".radius");
  } else if (type == "capsule") {
    o.type = ObstacleType::kCapsule;
    o.radius = rd.positive(n["radius"], field + ".radius");
    o.half_length = rd.number(n["half_length"], field + ".half_length");
    if (o.half_length < 0.0) {
      rd.fail(n["half_length"], field + ".half_length", "must be >= 0");
    }
  } else if (type == "box") {
    o.type = ObstacleType::kBox;
    o.size = rd.vec<3>(n["size"], field + ".size");
    if (!(o.size.minCoeff() > 0.0)) {
      rd.fail(n["size"], field + ".size", "every edge length must be > 0");
    }
  } else {
    rd.fail(n["type"], field + ".type", "expected sphere, capsule or box, got '" + type + "'");
  }
  if (n["velocity"] && n["waypoints"]) {
    rd.fail(n["waypoints"], field, "give either velocity or waypoints, not both");
  }
  if (n["velocity"]) {
    o.velocity = rd.vec<3>(n["velocity"], field + ".velocity");
  }
  if (const YAML::Node w = n["waypoints"]) {
    if (!w.IsSequence() || w.size() < 1) {
      rd.fail(w, field + ".waypoints", "expected a list of {t, position}");
    }
    double prev = -1.0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      const std::string wf = field + ".waypoints[" + std::to_string(i) + "]";
      rd.only_keys(w[i], wf, {"t", "position"});
      Waypoint wp{rd.number(w[i]["t"], wf + ".t"), rd.vec<3>(w[i]["position"], wf + ".position")};
      if (!(wp.t > prev)) {
        rd.fail(w[i]["t"], wf + ".t", "waypoint times must increase");
      }
      prev = wp.t;
      o.waypoints.push_back(wp);
    }
    o.position = o.waypoints.front().position;
  }
  return o;
}

// A mapping of named numeric parameters (safety:, route:) through that section's one table.
template <typename P>
void parse_table(const Reader& rd, const YAML::Node& root, const char* section, const char* what,
                 bool (*set)(P&, const char*, double) noexcept, const char* const* names, P& params) {
  const YAML::Node sf = root[section];
  if (!sf) return;
  const std::string sec(section);
  if (!sf.IsMap()) rd.fail(sf, sec, std::string("expected a mapping of ") + what + " parameter names to values");
  // Errors are raised after the loop: throwing out of a yaml-cpp map iteration leaks a node.
  std::string unknown;
  P probe = params;
  for (const auto& kv : sf) {
    const std::string key = kv.first.as<std::string>();
    if (!set(probe, key.c_str(), 0.0)) {
      unknown = key;
      break;
    }
  }
  if (!unknown.empty()) rd.fail(sf, sec + "." + unknown, std::string("unknown ") + what + " parameter");
  for (const char* const* n = names; *n != nullptr; ++n) {
    if (sf[*n]) set(params, *n, rd.number(sf[*n], sec + "." + *n));
  }
  if (const char* bad = ivpf::validate(params)) rd.fail(sf, sec, bad);
}

// The obstacle files `ivpf-sim sensor` read before they were scenario files: their spellings are
// errors that name the scenario format's (a box's size, full edge lengths here, was half of them).
void reject_old_obstacle_file(const Reader& rd, const YAML::Node& root) {
  if (root["rate_hz"]) {
    rd.fail(root["rate_hz"], "rate_hz", "the old obstacle file's spelling: the sensor's rate is simulation.sensor_rate");
  }
  const YAML::Node obs = root["obstacles"];
  if (!obs || !obs.IsSequence()) return;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const YAML::Node o = obs[i];
    if (!o.IsMap() || !o["size"] || !o["type"] || !o["type"].IsScalar()) continue;
    const std::string type = o["type"].Scalar();
    const std::string field = "obstacles[" + std::to_string(i) + "].size";
    if (type == "sphere") {
      rd.fail(o["size"], field, "the old obstacle file's spelling: a sphere takes radius (m)");
    }
    if (type == "capsule") {
      rd.fail(o["size"], field, "the old obstacle file's spelling: a capsule takes radius and half_length (m)");
    }
  }
}

void parse_root(const Reader& rd, const YAML::Node& root, Scenario& s) {
  if (!root.IsMap()) {
    rd.fail(root, "scenario", "expected a mapping at the top level");
  }
  reject_old_obstacle_file(rd, root);
  rd.only_keys(root, "", {"name", "description", "robot", "target", "obstacles", "metrics",
                          "simulation", "planner", "safety", "route"});
  s.name = rd.text(root["name"], "name");
  parse_table(rd, root, "safety", "safety-layer", &ivpf::set_safety_parameter, ivpf::safety_parameter_names(), s.safety);
  parse_table(rd, root, "route", "route (the way round a stall)", &ivpf::set_route_parameter,
              ivpf::route_parameter_names(), s.route);
  if (root["description"]) {
    s.description = rd.text(root["description"], "description");
  }

  const YAML::Node robot = root["robot"];
  if (!robot) {
    rd.fail(root, "robot", "missing (start_deg is required)");
  }
  rd.only_keys(robot, "robot", {"start_deg", "start_rad", "hand"});
  if (robot["start_deg"]) {
    s.start_q = rd.vec<6>(robot["start_deg"], "robot.start_deg") * kDeg;
  } else {
    s.start_q = rd.vec<6>(robot["start_rad"], "robot.start_rad");
  }
  if (robot["hand"]) {
    const std::string h = rd.text(robot["hand"], "robot.hand");
    if (h == "fine") {
      s.hand = kinematics::HandModel::kFine;
    } else if (h == "coarse") {
      s.hand = kinematics::HandModel::kCoarse;
    } else {
      rd.fail(robot["hand"], "robot.hand", "expected fine or coarse");
    }
  }
  if (!kinematics::within_limits(kinematics::j2n6s200(s.hand), s.start_q)) {
    rd.fail(robot, "robot.start", "start configuration outside the joint limits");
  }

  const YAML::Node target = root["target"];
  if (!target) {
    rd.fail(root, "target", "missing");
  }
  rd.only_keys(target, "target", {"position", "orientation", "rpy_deg", "tolerance"});
  s.target.position = rd.vec<3>(target["position"], "target.position");
  if (target["orientation"] || target["rpy_deg"]) {
    s.target.orientation = rd.orientation(target, "target");
    s.target.has_orientation = true;
  }
  if (target["tolerance"]) {
    s.tolerance = rd.positive(target["tolerance"], "target.tolerance");
  }

  if (const YAML::Node obs = root["obstacles"]) {
    if (!obs.IsSequence()) {
      rd.fail(obs, "obstacles", "expected a list");
    }
    if (obs.size() > static_cast<std::size_t>(ivpf::kMaxObstacles)) {
      rd.fail(obs, "obstacles", "at most " + std::to_string(ivpf::kMaxObstacles) + " obstacles");
    }
    for (std::size_t i = 0; i < obs.size(); ++i) {
      s.obstacles.push_back(parse_obstacle(rd, obs[i], "obstacles[" + std::to_string(i) + "]",
                                           static_cast<int>(i)));
      for (std::size_t j = 0; j + 1 < s.obstacles.size(); ++j) {
        if (s.obstacles[j].name == s.obstacles.back().name) {
          rd.fail(obs[i], "obstacles[" + std::to_string(i) + "].name", "duplicate name '" + s.obstacles[j].name + "'");
        }
      }
    }
  }

  if (const YAML::Node m = root["metrics"]) {
    rd.only_keys(m, "metrics", {"obstacle_a", "obstacle_b"});
    if (m["obstacle_a"]) {
      s.obstacle_a = rd.text(m["obstacle_a"], "metrics.obstacle_a");
      if (find_obstacle(s, s.obstacle_a) < 0) {
        rd.fail(m["obstacle_a"], "metrics.obstacle_a", "no obstacle named '" + s.obstacle_a + "'");
      }
    }
    if (m["obstacle_b"]) {
      s.obstacle_b = rd.text(m["obstacle_b"], "metrics.obstacle_b");
      if (find_obstacle(s, s.obstacle_b) < 0) {
        rd.fail(m["obstacle_b"], "metrics.obstacle_b", "no obstacle named '" + s.obstacle_b + "'");
      }
    }
  }

  if (const YAML::Node sim = root["simulation"]) {
    rd.only_keys(sim, "simulation", {"duration", "control_rate", "plant_rate", "max_accel", "settle_time",
                                           "sensor_rate", "sensor_latency"});
    if (sim["duration"]) s.duration = rd.positive(sim["duration"], "simulation.duration");
    if (sim["control_rate"]) s.control_rate = rd.positive(sim["control_rate"], "simulation.control_rate");
    if (sim["plant_rate"]) s.plant_rate = rd.positive(sim["plant_rate"], "simulation.plant_rate");
    if (sim["max_accel"]) s.max_accel = rd.positive(sim["max_accel"], "simulation.max_accel");
    if (sim["settle_time"]) s.settle_time = rd.number(sim["settle_time"], "simulation.settle_time");
    if (sim["sensor_rate"]) s.sensor_rate = rd.positive(sim["sensor_rate"], "simulation.sensor_rate");
    if (sim["sensor_latency"]) {
      s.sensor_latency = rd.number(sim["sensor_latency"], "simulation.sensor_latency");
      if (!(s.sensor_latency >= 0.0 && s.sensor_latency <= 1.0)) {
        rd.fail(sim["sensor_latency"], "simulation.sensor_latency", "must be in [0, 1] s");
      }
    }
    const double ratio = s.plant_rate / s.control_rate;
    if (ratio < 1.0 || std::abs(ratio - std::round(ratio)) > 1e-9) {
      rd.fail(sim, "simulation.plant_rate", "must be an integer multiple of control_rate");
    }
    if (s.duration * s.control_rate > 1e7) {
      rd.fail(sim, "simulation.duration", "too many control cycles (duration * control_rate > 1e7)");
    }
  }

  s.params = ivpf::tuned();
  if (const YAML::Node pl = root["planner"]) {
    rd.only_keys(pl, "planner", {"parameters", "overrides", "vpf_overrides", "rrt_time", "rrt_seed", "rrt_clearance"});
    if (pl["parameters"]) {
      s.parameter_set = rd.text(pl["parameters"], "planner.parameters");
      if (s.parameter_set == "tuned") {
        s.params = ivpf::tuned();
      } else if (s.parameter_set == "table1") {
        s.params = ivpf::table1();
      } else if (s.parameter_set == "paper") {
        s.params = ivpf::paper();
      } else {
        rd.fail(pl["parameters"], "planner.parameters", "expected tuned, table1 or paper");
      }
    }
    s.vpf_params = ivpf::vpf_baseline();
    if (s.parameter_set == "table1") {
      const ivpf::Parameters t1 = ivpf::table1();
      s.vpf_params.zeta = t1.zeta;
      s.vpf_params.k = t1.k;
    }
    apply_overrides(rd, pl["overrides"], "planner.overrides", s.params, false);
    apply_overrides(rd, pl["overrides"], "planner.overrides", s.vpf_params, true);
    apply_overrides(rd, pl["vpf_overrides"], "planner.vpf_overrides", s.vpf_params, true);
    if (pl["rrt_time"]) s.rrt_time = rd.positive(pl["rrt_time"], "planner.rrt_time");
    if (pl["rrt_seed"]) s.rrt_seed = static_cast<unsigned>(rd.number(pl["rrt_seed"], "planner.rrt_seed"));
    if (pl["rrt_clearance"]) s.rrt_clearance = rd.number(pl["rrt_clearance"], "planner.rrt_clearance");
  } else {
    s.vpf_params = ivpf::vpf_baseline();
  }
  s.vpf_params.vpf = true;
  s.vpf_params.orientation = ivpf::OrientationMode::kNone;
  s.vpf_params.tangential = false;
}

}  // namespace

bool parse_scenario(const std::string& yaml_text, const std::string& file_label, Scenario& out,
                    std::string& error) {
  const Reader rd(file_label);
  Scenario s;
  s.file = file_label;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    parse_root(rd, root, s);
  } catch (const ParseError& e) {
    error = e.what();
    return false;
  } catch (const YAML::Exception& e) {
    std::ostringstream m;
    m << file_label << ":" << e.mark.line + 1 << ": YAML syntax error: " << e.msg;
    error = m.str();
    return false;
  }
  out = std::move(s);
  return true;
}

bool load_scenario(const std::string& path, Scenario& out, std::string& error) {
  std::ifstream f(path);
  if (!f) {
    error = path + ": cannot open the scenario file";
    return false;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_scenario(ss.str(), path, out, error);
}

bool set_parameter(ivpf::Parameters& p, const std::string& name, double value) noexcept {
  if (name == "max_joint_speed_deg") {
    p.max_joint_speed = value * kDeg;
    return true;
  }
  return name != "max_joint_speed" && ivpf::set_parameter(p, name.c_str(), value);
}

bool use_parameter_set(Scenario& s, const std::string& name) {
  ivpf::Parameters p;
  if (name == "vpf" || !ivpf::parameter_set(name.c_str(), p)) {
    return false;
  }
  p.orientation = s.params.orientation;
  p.theta_rob_tar_origin = s.params.theta_rob_tar_origin;
  p.max_joint_speed = s.params.max_joint_speed;
  s.params = p;
  s.parameter_set = name;
  return true;
}

bool set_scenario_parameter(Scenario& s, const std::string& name, double value) noexcept {
  if (name.rfind("safety.", 0) == 0) return ivpf::set_safety_parameter(s.safety, name.c_str() + 7, value);
  if (name.rfind("route.", 0) == 0) return ivpf::set_route_parameter(s.route, name.c_str() + 6, value);
  if (!set_parameter(s.params, name, value)) return false;
  set_parameter(s.vpf_params, name, value);
  return true;
}

int find_obstacle(const Scenario& s, const std::string& name) noexcept {
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    if (s.obstacles[i].name == name) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace sim
