// The replay's data: the JSON object the page draws (see sim/report/replay.hpp): body and
// obstacle poses per frame, closest pairs, the intervals of the layers' activity.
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

namespace {

using ivpf::geometry::Box;
using ivpf::geometry::Capsule;
using ivpf::geometry::Shape;
using ivpf::geometry::Sphere;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A fixed-point number with trailing zeros dropped ("0.25", "-1", "0"); null when not finite.
void put(std::string& out, double v, int decimals) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') {
      s.pop_back();
    }
    if (!s.empty() && s.back() == '.') {
      s.pop_back();
    }
  }
  if (s == "-0") {
    s = "0";
  }
  out += s;
}

// A JSON string whose characters cannot close the <script> element it is embedded in or open an
// HTML comment: < > & become \u003c \u003e \u0026 (and U+2028/2029 are escaped for old parsers).
std::string jstr(const std::string& v) {
  std::string s = "\"";
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto c = static_cast<unsigned char>(v[i]);
    char buf[8];
    if (c == '"' || c == '\\') {
      s += '\\';
      s += static_cast<char>(c);
    } else if (c < 0x20 || c == '<' || c == '>' || c == '&') {
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      s += buf;
    } else if (c == 0xE2 && i + 2 < v.size() && static_cast<unsigned char>(v[i + 1]) == 0x80 &&
               (static_cast<unsigned char>(v[i + 2]) == 0xA8 ||
                static_cast<unsigned char>(v[i + 2]) == 0xA9)) {
      s += static_cast<unsigned char>(v[i + 2]) == 0xA8 ? "\\u2028" : "\\u2029";
      i += 2;
    } else {
      s += static_cast<char>(c);
    }
  }
  return s + "\"";
}

const char* bool_str(bool b) { return b ? "true" : "false"; }

// Pose of a drawable shape: centre and the rotation taking the drawing's frame to the world's.
// Capsules are drawn along +y (three.js's cylinder axis), boxes along their own axes.
struct Pose {
  Vec3 position = Vec3::Zero();
  Quat rotation = Quat::Identity();
};

Pose pose_of(const Shape& shape) {
  Pose p;
  if (const auto* sp = std::get_if<Sphere>(&shape)) {
    p.position = sp->center;
  } else if (const auto* c = std::get_if<Capsule>(&shape)) {
    p.position = 0.5 * (c->a + c->b);
    const Vec3 axis = c->b - c->a;
    if (axis.norm() > 1e-12) {
      p.rotation = Quat::FromTwoVectors(Vec3::UnitY(), axis.normalized());
    }
  } else if (const auto* b = std::get_if<Box>(&shape)) {
    p.position = b->center;
    p.rotation = Quat(b->rotation);
  } else if (const auto* h = std::get_if<ivpf::geometry::ConvexHull>(&shape)) {
    Vec3 sum = Vec3::Zero();
    for (int i = 0; i < h->count; ++i) {
      sum += h->vertices[static_cast<std::size_t>(i)];
    }
    p.position = sum / std::max(1, h->count);
  }
  p.rotation.normalize();
  return p;
}

void put_pose(std::string& out, const Pose& p) {
  const Vec3& x = p.position;
  put(out, x.x(), 4);
  out += ',';
  put(out, x.y(), 4);
  out += ',';
  put(out, x.z(), 4);
  // three.js's Quaternion order: x, y, z, w.
  for (double v : {p.rotation.x(), p.rotation.y(), p.rotation.z(), p.rotation.w()}) {
    out += ',';
    put(out, v, 5);
  }
}

// A flat JSON array of numbers that writes its own commas: the replay's per-frame series (a pose
// is seven numbers in a row).
class FlatArray {
 public:
  void add(double v, int decimals) { put(next(), v, decimals); }
  void add(int v) { next() += std::to_string(v); }
  void add(const Pose& p) { put_pose(next(), p); }
  // ,"key":[...]
  void write(std::string& out, const char* key) const {
    out += ",\"";
    out += key;
    out += "\":[" + text_ + ']';
  }

 private:
  std::string& next() {
    if (!text_.empty()) text_ += ',';
    return text_;
  }
  std::string text_;
};

// A shape's drawing parameters: kind, radius, core length (capsule), half extents (box).
std::string shape_fields(const Shape& shape) {
  std::string out;
  if (const auto* sp = std::get_if<Sphere>(&shape)) {
    out += "\"kind\":\"sphere\",\"radius\":";
    put(out, sp->radius, 5);
  } else if (const auto* c = std::get_if<Capsule>(&shape)) {
    out += "\"kind\":\"capsule\",\"radius\":";
    put(out, c->radius, 5);
    out += ",\"length\":";
    put(out, (c->b - c->a).norm(), 5);
  } else if (const auto* b = std::get_if<Box>(&shape)) {
    out += "\"kind\":\"box\",\"half_extents\":[";
    put(out, b->half_extents.x(), 5);
    out += ',';
    put(out, b->half_extents.y(), 5);
    out += ',';
    put(out, b->half_extents.z(), 5);
    out += ']';
  } else {
    const Pose p = pose_of(shape);
    const auto& h = std::get<ivpf::geometry::ConvexHull>(shape);
    double r = 0.0;
    for (int i = 0; i < h.count; ++i) {
      r = std::max(r, (h.vertices[static_cast<std::size_t>(i)] - p.position).norm());
    }
    out += "\"kind\":\"sphere\",\"radius\":";  // drawn as its bounding sphere
    put(out, r + h.radius, 5);
  }
  return out;
}

bool obstacle_moves(const ScenarioObstacle& o) {
  if (!o.waypoints.empty()) {
    for (const Waypoint& w : o.waypoints) {
      if ((w.position - o.waypoints.front().position).norm() > 0.0) {
        return true;
      }
    }
    return (o.waypoints.front().position - o.position).norm() > 0.0;
  }
  return o.velocity.norm() > 0.0;
}

// Intervals [t_first, t_last] of consecutive samples where `flag` holds.
template <typename Flag>
std::string intervals(const std::vector<Sample>& series, Flag flag) {
  std::string out = "[";
  bool open = false;
  bool first = true;
  double t0 = 0.0;
  double t1 = 0.0;
  auto close = [&]() {
    out += first ? "[" : ",[";
    first = false;
    put(out, t0, 3);
    out += ',';
    put(out, t1, 3);
    out += ']';
  };
  for (const Sample& x : series) {
    if (flag(x)) {
      if (!open) {
        t0 = x.t;
        open = true;
      }
      t1 = x.t;
    } else if (open) {
      close();
      open = false;
    }
  }
  if (open) {
    close();
  }
  return out + "]";
}

}  // namespace

std::vector<std::size_t> replay_sample_indices(const RunResult& r, double rate_hz) {
  std::vector<std::size_t> idx;
  const std::size_t n = r.series.size();
  if (n == 0) {
    return idx;
  }
  std::size_t stride = 1;
  if (n >= 2 && rate_hz > 0.0) {
    const double dt = (r.series.back().t - r.series.front().t) / static_cast<double>(n - 1);
    if (dt > 0.0) {
      const double k = std::floor(1.0 / (rate_hz * dt) + 1e-9);
      stride = k >= 1.0 ? static_cast<std::size_t>(k) : 1;
    }
  }
  for (std::size_t i = 0; i < n; i += stride) {
    idx.push_back(i);
  }
  if (idx.back() != n - 1) {
    idx.push_back(n - 1);
  }
  return idx;
}

std::string replay_json(const Scenario& s, const RunResult& r, const ReplayOptions& opt) {
  const kinematics::Model robot = kinematics::j2n6s200(s.hand, s.fingers);
  const int nb = robot.num_bodies;
  const std::size_t no = s.obstacles.size();
  const std::vector<std::size_t> idx = replay_sample_indices(r, opt.rate_hz);
  const Metrics& m = r.metrics;

  std::string out;
  out.reserve(4096 + idx.size() * (static_cast<std::size_t>(nb) + 2 * no) * 64);
  out += "{\"format\":\"ivpf-replay/1\",\"scenario\":" + jstr(r.scenario) +
         ",\"planner\":" + jstr(to_string(r.planner)) + ",\"description\":" + jstr(s.description) +
         ",\"layers\":" + jstr(to_string(m.layers)) + ",\"source_samples\":" +
         std::to_string(r.series.size()) + ",\"frames\":" + std::to_string(idx.size()) +
         ",\"stride\":" + std::to_string(idx.size() >= 2 ? idx[1] - idx[0] : 1) + ",\"rate_hz\":";
  put(out, opt.rate_hz, 3);
  out += ",\"obstacle_a\":" + jstr(s.obstacle_a) + ",\"obstacle_b\":" + jstr(s.obstacle_b);

  // Metrics, as the run printed them.
  out += ",\"metrics\":{\"arrived\":";
  out += bool_str(m.arrived);
  out += ",\"time_s\":";
  put(out, m.time_s, 3);
  out += ",\"collision\":";
  out += bool_str(m.collision);
  out += ",\"collision_time_s\":";
  put(out, m.collision_time_s, 3);
  out += ",\"collision_with\":" + jstr(m.collision_with) + ",\"min_d1_m\":";
  put(out, m.min_d1_m, 5);
  out += ",\"min_d2_m\":";
  put(out, m.min_d2_m, 5);
  out += ",\"min_distance_m\":";
  put(out, m.min_distance_m, 5);
  out += ",\"final_d0_m\":";
  put(out, m.final_d0_m, 5);
  out += ",\"path_length_m\":";
  put(out, m.path_length_m, 4);
  out += ",\"planning_failed\":";
  out += bool_str(m.planning_failed);
  out += ",\"note\":" + jstr(m.note) + "}";

  // Target.
  out += ",\"target\":{\"position\":[";
  put(out, s.target.position.x(), 4);
  out += ',';
  put(out, s.target.position.y(), 4);
  out += ',';
  put(out, s.target.position.z(), 4);
  out += "],\"tolerance\":";
  put(out, s.tolerance, 4);
  out += '}';

  // Arm bodies: shapes (constant) from the start configuration.
  std::vector<Shape> arm = arm_bodies_at(robot, r.series.empty() ? s.start_q : r.series.front().q);
  out += ",\"bodies\":[";
  for (int b = 0; b < nb; ++b) {
    const kinematics::LinkBody& lb = robot.bodies[static_cast<std::size_t>(b)];
    out += b == 0 ? "{" : ",{";
    out += "\"name\":" + jstr(lb.name) + ",\"link\":" + std::to_string(lb.link) + ',' +
           shape_fields(arm[static_cast<std::size_t>(b)]) + '}';
  }
  out += ']';

  // Obstacles: shapes (constant), whether they move.
  out += ",\"obstacles\":[";
  for (std::size_t j = 0; j < no; ++j) {
    const ScenarioObstacle& o = s.obstacles[j];
    out += j == 0 ? "{" : ",{";
    out += "\"name\":" + jstr(o.name) + ",\"static\":" + bool_str(!obstacle_moves(o)) + ',' +
           shape_fields(obstacle_shape_at(o, 0.0)) + '}';
  }
  out += ']';

  // The cell: the mounting plane, the fixed shapes and the keep-out zones (constant).
  out += ",\"cell\":{\"mounting_plane\":";
  out += bool_str(s.cell.mounting_plane);
  out += ",\"plane_z\":";
  put(out, s.cell.plane_z, 5);
  out += ",\"shapes\":[";
  for (int k = 0; k < s.cell.num_shapes; ++k) {
    const ivpf::world::CellShape& c = s.cell.shapes[static_cast<std::size_t>(k)];
    out += k == 0 ? "{" : ",{";
    out += "\"name\":" + jstr(c.name.data()) + ',' + shape_fields(c.shape) + ",\"pose\":[";
    put_pose(out, pose_of(c.shape));
    out += "]}";
  }
  out += "],\"zones\":[";
  for (int k = 0; k < s.cell.num_zones; ++k) {
    const ivpf::world::Zone& z = s.cell.zones[static_cast<std::size_t>(k)];
    out += k == 0 ? "{" : ",{";
    out += "\"name\":" + jstr(z.name.data()) + ",\"tool_only\":" + std::string(bool_str(z.tool_only)) + ',' +
           shape_fields(Shape{z.box}) + ",\"pose\":[";
    put_pose(out, pose_of(Shape{z.box}));
    out += "]}";
  }
  out += "]}";

  // Per obstacle, its closest approach over every recorded sample (not only the replayed ones).
  std::vector<ClosestPair> nearest(no);
  for (ClosestPair& c : nearest) {
    c.distance = kInf;
  }
  std::vector<double> nearest_t(no, 0.0);
  for (const Sample& x : r.series) {
    arm = arm_bodies_at(robot, x.q);
    for (std::size_t j = 0; j < no; ++j) {
      const ClosestPair c = closest_pair(arm, obstacle_shape_at(s.obstacles[j], x.t));
      if (c.distance < nearest[j].distance) {
        nearest[j] = c;
        nearest_t[j] = x.t;
      }
    }
  }
  out += ",\"closest_approach\":[";
  for (std::size_t j = 0; j < no; ++j) {
    out += j == 0 ? "{\"t\":" : ",{\"t\":";
    put(out, nearest_t[j], 3);
    out += ",\"distance\":";
    put(out, nearest[j].distance, 5);
    out += ",\"body\":" + std::to_string(nearest[j].body) + '}';
  }
  out += ']';

  // The replayed frames, one flat array per series.
  FlatArray t;
  FlatArray ee;
  FlatArray body_pose;
  FlatArray obstacle_pose;
  FlatArray closest;
  FlatArray d0;
  FlatArray d1;
  FlatArray d2;
  FlatArray d_min;
  FlatArray flags;
  std::size_t prev = 0;
  for (std::size_t f = 0; f < idx.size(); ++f) {
    const Sample& x = r.series[idx[f]];
    t.add(x.t, 4);
    for (double v : {x.ee.x(), x.ee.y(), x.ee.z()}) ee.add(v, 4);
    d0.add(x.d0, 5);
    d1.add(x.d1, 5);
    d2.add(x.d2, 5);
    d_min.add(x.d_min, 5);
    // Flags: any sample since the previous frame (a short event is not lost by the decimation).
    int bits = 0;
    for (std::size_t i = f == 0 ? 0 : prev + 1; i <= idx[f]; ++i) {
      const Sample& y = r.series[i];
      bits |= (y.tangential ? 1 : 0) | (y.safety_active ? 2 : 0) | (y.safety_stop ? 4 : 0) |
              (y.monitor_limited ? 8 : 0) | (y.contact ? 16 : 0);
    }
    prev = idx[f];
    flags.add(bits);

    arm = arm_bodies_at(robot, x.q);
    for (int b = 0; b < nb; ++b) body_pose.add(pose_of(arm[static_cast<std::size_t>(b)]));
    for (std::size_t j = 0; j < no; ++j) {
      const Shape shape = obstacle_shape_at(s.obstacles[j], x.t);
      obstacle_pose.add(pose_of(shape));
      const ClosestPair c = closest_pair(arm, shape);
      for (double v : {c.on_arm.x(), c.on_arm.y(), c.on_arm.z(), c.on_obstacle.x(), c.on_obstacle.y(),
                       c.on_obstacle.z()}) {
        closest.add(v, 4);
      }
      closest.add(c.distance, 5);
      closest.add(c.body);
    }
  }
  t.write(out, "t");
  ee.write(out, "ee");
  body_pose.write(out, "body_pose");
  obstacle_pose.write(out, "obstacle_pose");
  closest.write(out, "closest");
  d0.write(out, "d0");
  d1.write(out, "d1");
  d2.write(out, "d2");
  d_min.write(out, "d_min");
  flags.write(out, "flags");

  // What the layers did, as intervals over every sample, and the contacts.
  out += ",\"intervals\":{\"tangential\":" +
         intervals(r.series, [](const Sample& x) { return x.tangential; }) +
         ",\"safety_active\":" + intervals(r.series, [](const Sample& x) { return x.safety_active; }) +
         ",\"safety_stop\":" + intervals(r.series, [](const Sample& x) { return x.safety_stop; }) +
         ",\"monitor_limited\":" +
         intervals(r.series, [](const Sample& x) { return x.monitor_limited; }) +
         ",\"contact\":" + intervals(r.series, [](const Sample& x) { return x.contact; }) + "}";
  out += ",\"contacts\":[";
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    const Contact& c = m.contacts[i];
    out += i == 0 ? "{\"t\":" : ",{\"t\":";
    put(out, c.t, 4);
    out += ",\"obstacle\":" + jstr(c.obstacle) + ",\"link\":" + std::to_string(c.link) +
           ",\"static\":" + bool_str(c.obstacle_static) + ",\"approach_speed_m_s\":";
    put(out, c.approach_speed_m_s, 4);
    out += ",\"depth_m\":";
    put(out, c.depth_m, 5);
    out += '}';
  }
  out += "]}";
  return out;
}

}  // namespace sim::report
