// Scenario files: YAML through yaml-cpp, every error naming the file, the line and the field.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>

#include "firmware/config/cell_yaml.hpp"
#include "firmware/config/parameter_yaml.hpp"
#include "scenario_reader.hpp"
#include "sim/scenario.hpp"
#include "sim/sensor_model.hpp"

namespace sim {
namespace {

using scenario_file::kDeg;
using scenario_file::ParseError;
using scenario_file::Reader;

// planner.overrides and planner.vpf_overrides: the controller parameters through the reader the
// firmware's configuration shares (firmware/parameter_yaml.hpp), then the whole set validated.
void apply_overrides(const Reader& rd, const YAML::Node& node, const std::string& field, ivpf::Parameters& p) {
  if (!node.IsDefined()) {
    return;
  }
  rd.check(firmware::config::read_parameters(node, rd.file(), field, p));
  if (const char* err = ivpf::validate(p)) {
    rd.fail(node, field, err);
  }
}

// `waypoints:` of an obstacle or a goal: a list of {t, position}, times increasing.
std::vector<Waypoint> parse_waypoints(const Reader& rd, const YAML::Node& w, const std::string& field) {
  if (!w.IsSequence() || w.size() < 1) {
    rd.fail(w, field + ".waypoints", "expected a list of {t, position}");
  }
  std::vector<Waypoint> out;
  double prev = -1.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    const std::string wf = field + ".waypoints[" + std::to_string(i) + "]";
    rd.only_keys(w[i], wf, {"t", "position"});
    Waypoint wp{rd.number(w[i]["t"], wf + ".t"), rd.vec<3>(w[i]["position"], wf + ".position")};
    if (!(wp.t > prev)) {
      rd.fail(w[i]["t"], wf + ".t", "waypoint times must increase");
    }
    prev = wp.t;
    out.push_back(wp);
  }
  return out;
}

// simulation.sensor_*: the imperfect sensor (sim/sensor_model.hpp), each key with its range; the
// reader and --set (set_scenario_parameter) share them.
struct SensorKey {
  const char* key;
  double lo, hi;
  const char* unit;
  double Scenario::*member;
};
constexpr SensorKey kSensorKeys[] = {
    {"sensor_rate", 1.0, 1000.0, "Hz", &Scenario::sensor_rate},
    {"sensor_latency", 0.0, 1.0, "s", &Scenario::sensor_latency},
    {"sensor_latency_jitter", 0.0, 1.0, "s (at most simulation.sensor_latency)", &Scenario::sensor_latency_jitter},
    {"sensor_noise", 0.0, 0.15, "m (sigma, per axis)", &Scenario::sensor_noise},
    {"sensor_velocity_noise", 0.0, 1.5, "m/s (sigma, per axis)", &Scenario::sensor_velocity_noise},
    {"sensor_dropout", 0.0, 0.9, "(a fraction of the lists)", &Scenario::sensor_dropout},
    {"sensor_miss", 0.0, 0.9, "(a probability per obstacle per list)", &Scenario::sensor_miss},
    {"sensor_miss_burst", 1.0, 100.0, "lists", &Scenario::sensor_miss_burst},
    {"sensor_max_accel", 0.0, 100.0, "m/s^2", &Scenario::sensor_max_accel},
};

void read_sensor_keys(const Reader& rd, const YAML::Node& sim, Scenario& s) {
  for (const SensorKey& k : kSensorKeys) {
    if (const YAML::Node n = sim[k.key]) s.*k.member = rd.number(n, std::string("simulation.") + k.key);
  }
  if (const YAML::Node n = sim["sensor_seed"]) {
    const double v = rd.number(n, "simulation.sensor_seed");
    if (!(v >= 0.0 && v <= 9007199254740992.0 && v == std::floor(v))) {
      rd.fail(n, "simulation.sensor_seed", "must be a whole number >= 0");
    }
    s.sensor_seed = static_cast<std::uint64_t>(v);
  }
  std::string field;
  if (const std::string why = sensor_problem(s, field); !why.empty()) {
    const YAML::Node n = sim[field.substr(std::string("simulation.").size())];
    rd.fail(n ? n : sim, field, why);
  }
}

// One goal of `targets:`: target's fields, dwell_s, speed_scale, waypoints (a moving goal).
ScenarioGoal parse_goal(const Reader& rd, const YAML::Node& n, const std::string& field) {
  rd.only_keys(n, field, {"position", "orientation", "rpy_deg", "tolerance", "dwell_s", "speed_scale", "waypoints"});
  ScenarioGoal g;
  if (const YAML::Node w = n["waypoints"]) {
    if (n["position"]) rd.fail(n["position"], field, "give either position or waypoints, not both");
    g.waypoints = parse_waypoints(rd, w, field);
    g.target.position = g.waypoints.front().position;
  } else {
    g.target.position = rd.vec<3>(n["position"], field + ".position");
  }
  if (n["orientation"] || n["rpy_deg"]) {
    g.target.orientation = rd.orientation(n, field);
    g.target.has_orientation = true;
  }
  if (n["tolerance"]) g.tolerance = rd.positive(n["tolerance"], field + ".tolerance");
  if (n["dwell_s"]) {
    g.dwell_s = rd.number(n["dwell_s"], field + ".dwell_s");
    if (!(g.dwell_s >= 0.0)) rd.fail(n["dwell_s"], field + ".dwell_s", "must be >= 0");
  }
  if (n["speed_scale"]) {
    g.speed_scale = rd.number(n["speed_scale"], field + ".speed_scale");
    if (!(g.speed_scale > 0.0 && g.speed_scale <= 1.0)) {
      rd.fail(n["speed_scale"], field + ".speed_scale", "must be in (0, 1]");
    }
  }
  return g;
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
    o.type = hal::ObstacleShape::kSphere;
    o.radius = rd.positive(n["radius"], field + ".radius");
  } else if (type == "capsule") {
    o.type = hal::ObstacleShape::kCapsule;
    o.radius = rd.positive(n["radius"], field + ".radius");
    o.half_length = rd.number(n["half_length"], field + ".half_length");
    if (o.half_length < 0.0) {
      rd.fail(n["half_length"], field + ".half_length", "must be >= 0");
    }
  } else if (type == "box") {
    o.type = hal::ObstacleShape::kBox;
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
    o.waypoints = parse_waypoints(rd, w, field);
    o.position = o.waypoints.front().position;
  }
  return o;
}

// safety: and route: through the shared reader and that section's one table, then validated.
template <typename P>
void parse_table(const Reader& rd, const YAML::Node& root, const char* section,
                 hal::Result<> (*read)(const YAML::Node&, const std::string&, const std::string&, P&), P& params) {
  const YAML::Node sf = root[section];
  if (!sf) return;
  rd.check(read(sf, rd.file(), section, params));
  if (const char* bad = validate(params)) rd.fail(sf, section, bad);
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
  rd.only_keys(root, "", {"name", "description", "robot", "cell", "target", "targets", "obstacles", "metrics",
                          "simulation", "planner", "safety", "route"});
  s.name = rd.text(root["name"], "name");
  parse_table(rd, root, "safety", &firmware::config::read_safety_parameters, s.safety);
  parse_table(rd, root, "route", &firmware::config::read_route_parameters, s.route);
  if (root["description"]) {
    s.description = rd.text(root["description"], "description");
  }

  const YAML::Node robot = root["robot"];
  if (!robot) {
    rd.fail(root, "robot", "missing (start_deg is required)");
  }
  rd.only_keys(robot, "robot", {"start_deg", "start_rad", "hand", "fingers"});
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
  if (robot["fingers"]) {
    const std::string f = rd.text(robot["fingers"], "robot.fingers");
    if (f == "travel") {
      s.fingers = kinematics::Fingers::kTravel;
    } else if (f == "closed") {
      s.fingers = kinematics::Fingers::kClosed;
    } else {
      rd.fail(robot["fingers"], "robot.fingers", "expected travel (bodies over every opening) or closed");
    }
  }
  if (!kinematics::within_limits(kinematics::j2n6s200(s.hand, s.fingers), s.start_q)) {
    rd.fail(robot, "robot.start", "start configuration outside the joint limits");
  }

  if (const YAML::Node cell = root["cell"]) {
    rd.check(firmware::config::read_cell(cell, rd.file(), "cell", s.cell));
  }

  const YAML::Node target = root["target"];
  if (const YAML::Node task = root["targets"]) {
    // A task: its goals in order; the first is also the scenario's target.
    if (target) rd.fail(task, "targets", "give either target or targets, not both");
    if (!task.IsSequence() || task.size() < 1) rd.fail(task, "targets", "expected a list of goals");
    if (task.size() > static_cast<std::size_t>(kMaxTaskGoals)) {
      rd.fail(task, "targets", "at most " + std::to_string(kMaxTaskGoals) + " goals");
    }
    for (std::size_t i = 0; i < task.size(); ++i) {
      s.targets.push_back(parse_goal(rd, task[i], "targets[" + std::to_string(i) + "]"));
    }
    s.target = s.targets.front().target;
    s.tolerance = s.targets.front().tolerance;
  } else if (!target) {
    rd.fail(root, "target", "missing");
  } else {
    rd.only_keys(target, "target", {"position", "orientation", "rpy_deg", "tolerance"});
    s.target.position = rd.vec<3>(target["position"], "target.position");
    if (target["orientation"] || target["rpy_deg"]) {
      s.target.orientation = rd.orientation(target, "target");
      s.target.has_orientation = true;
    }
    if (target["tolerance"]) {
      s.tolerance = rd.positive(target["tolerance"], "target.tolerance");
    }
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
                                           "sensor_rate", "sensor_latency", "sensor_latency_jitter", "sensor_noise",
                                           "sensor_velocity_noise", "sensor_dropout", "sensor_miss",
                                           "sensor_miss_burst", "sensor_max_accel", "sensor_seed"});
    if (sim["duration"]) s.duration = rd.positive(sim["duration"], "simulation.duration");
    if (sim["control_rate"]) s.control_rate = rd.positive(sim["control_rate"], "simulation.control_rate");
    if (sim["plant_rate"]) s.plant_rate = rd.positive(sim["plant_rate"], "simulation.plant_rate");
    if (sim["max_accel"]) s.max_accel = rd.positive(sim["max_accel"], "simulation.max_accel");
    if (sim["settle_time"]) s.settle_time = rd.number(sim["settle_time"], "simulation.settle_time");
    if (sim["sensor_rate"]) s.sensor_rate = rd.positive(sim["sensor_rate"], "simulation.sensor_rate");
    read_sensor_keys(rd, sim, s);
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
    apply_overrides(rd, pl["overrides"], "planner.overrides", s.params);
    apply_overrides(rd, pl["overrides"], "planner.overrides", s.vpf_params);  // set below: vpf,
    apply_overrides(rd, pl["vpf_overrides"], "planner.vpf_overrides", s.vpf_params);  // no w_att or P_tan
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

hal::Result<> parse_scenario(const std::string& yaml_text, const std::string& file_label, Scenario& out) {
  const Reader rd(file_label);
  Scenario s;
  s.file = file_label;
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    parse_root(rd, root, s);
  } catch (const ParseError& e) {
    return hal::failure(e.what());
  } catch (const YAML::Exception& e) {
    // yaml-cpp's lines count from 0, and -1 stands for none: that one has always read "FILE:0".
    const int line = e.mark.line + 1;
    if (line > 0) return hal::Error{file_label, "", "YAML syntax error: " + e.msg, line};
    return hal::Error{file_label + ":0", "", "YAML syntax error: " + e.msg};
  }
  out = std::move(s);
  return {};
}

hal::Result<> load_scenario(const std::string& path, Scenario& out) {
  std::ifstream f(path);
  if (!f) {
    return hal::failure(path + ": cannot open the scenario file");
  }
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_scenario(ss.str(), path, out);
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

std::string sensor_problem(const Scenario& s, std::string& field) {
  for (const SensorKey& k : kSensorKeys) {
    const double v = s.*k.member;
    const double hi = k.member == &Scenario::sensor_latency_jitter ? s.sensor_latency : k.hi;
    if (!(v >= k.lo && v <= hi)) {
      field = std::string("simulation.") + k.key;
      char msg[128];
      std::snprintf(msg, sizeof msg, "must be in [%g, %g] %s", k.lo, hi, k.unit);
      return msg;
    }
  }
  if ((s.sensor_latency + s.sensor_latency_jitter) * s.sensor_rate >= static_cast<double>(kSensorInFlight) - 1.0) {
    field = "simulation.sensor_latency";
    return "(sensor_latency + sensor_latency_jitter) x sensor_rate: at most " + std::to_string(kSensorInFlight - 2) +
           " lists in flight";
  }
  return {};
}

bool set_scenario_parameter(Scenario& s, const std::string& name, double value) noexcept {
  if (name.rfind("simulation.", 0) == 0) {
    for (const SensorKey& k : kSensorKeys) {
      if (name.compare(11, std::string::npos, k.key) == 0) {
        s.*k.member = value;
        return true;
      }
    }
    if (name == "simulation.sensor_seed" && value >= 0.0 && value <= 9007199254740992.0 && value == std::floor(value)) {
      s.sensor_seed = static_cast<std::uint64_t>(value);
      return true;
    }
    return false;
  }
  if (name.rfind("safety.", 0) == 0) return ivpf::safety::set_safety_parameter(s.safety, name.c_str() + 7, value);
  if (name.rfind("route.", 0) == 0) return ivpf::route::set_route_parameter(s.route, name.c_str() + 6, value);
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
