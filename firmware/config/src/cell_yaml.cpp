// The `cell:` section (see cell_yaml.hpp).
#include "firmware/config/cell_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <variant>

#include <Eigen/Geometry>

#include "hal/config/reader.hpp"

namespace firmware::config {

namespace {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

// orientation: [w, x, y, z] (unit) or rpy_deg: [r, p, y]; identity when neither.
hal::Result<Quat> orientation(const hal::config::Reader& rd, const YAML::Node& n, const std::string& field) {
  if (n["orientation"] && n["rpy_deg"]) return rd.error(n["rpy_deg"], field, "give either orientation or rpy_deg, not both");
  if (n["orientation"]) {
    const auto q = rd.numbers<4>(n["orientation"], field + ".orientation");
    if (!q) return q.error();
    const Quat quat(q.value()[0], q.value()[1], q.value()[2], q.value()[3]);
    if (std::abs(quat.norm() - 1.0) > 1e-3) {
      return rd.error(n["orientation"], field + ".orientation",
                      "expected a unit quaternion [w, x, y, z] (norm is " + std::to_string(quat.norm()) + ")");
    }
    return quat.normalized();
  }
  if (n["rpy_deg"]) {
    const auto a = rd.numbers<3>(n["rpy_deg"], field + ".rpy_deg");
    if (!a) return a.error();
    constexpr double kDeg = std::numbers::pi / 180.0;
    return Quat(Eigen::AngleAxisd(a.value()[2] * kDeg, Vec3::UnitZ()) * Eigen::AngleAxisd(a.value()[1] * kDeg, Vec3::UnitY()) *
                Eigen::AngleAxisd(a.value()[0] * kDeg, Vec3::UnitX()));
  }
  return Quat::Identity();
}

hal::Result<Vec3> vec3(const hal::config::Reader& rd, const YAML::Node& n, const std::string& field) {
  const auto a = rd.numbers<3>(n, field);
  if (!a) return a.error();
  return Vec3(a.value()[0], a.value()[1], a.value()[2]);
}

// A box's edge lengths, each > 0 and at most 10 m.
hal::Result<Vec3> edges(const hal::config::Reader& rd, const YAML::Node& n, const std::string& field) {
  hal::Result<Vec3> e = vec3(rd, n, field);
  if (e && !(e.value().minCoeff() > 0.0 && e.value().maxCoeff() <= 10.0)) {
    return rd.error(n, field, "every edge length must be in (0, 10] m");
  }
  return e;
}

hal::Result<std::string> element_name(const hal::config::Reader& rd, const YAML::Node& n, const std::string& field,
                                      std::set<std::string>& seen) {
  if (!n["name"]) return rd.error(n, field + ".name", "missing (every shape and zone is named in contacts and logs)");
  hal::Result<std::string> name = rd.text(n["name"], field + ".name");
  if (!name) return name;
  if (name.value().empty() || name.value().size() >= static_cast<std::size_t>(ivpf::world::kCellNameSize)) {
    return rd.error(n["name"], field + ".name", "must be 1-31 bytes");
  }
  for (const char ch : name.value()) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' ||
                    ch == '-' || ch == '.' || ch == ' ';
    if (!ok) return rd.error(n["name"], field + ".name", "letters, digits, '_', '-', '.' and spaces only");
  }
  if (!seen.insert(name.value()).second) return rd.error(n["name"], field + ".name", "'" + name.value() + "' given twice");
  return name;
}

hal::Result<> read_shape(const hal::config::Reader& rd, const YAML::Node& n, const std::string& field,
                         std::set<std::string>& seen, ivpf::world::CellShape& out) {
  if (hal::Result<> r = rd.only_keys(n, field, {"name", "type", "position", "radius", "half_length", "size",
                                                 "orientation", "rpy_deg"});
      !r) {
    return r;
  }
  const hal::Result<std::string> name = element_name(rd, n, field, seen);
  if (!name) return name.error();
  const hal::Result<std::string> type = rd.text(n["type"], field + ".type");
  if (!type) return type.error();
  const hal::Result<Vec3> p = vec3(rd, n["position"], field + ".position");
  if (!p) return p.error();
  const hal::Result<Quat> q = orientation(rd, n, field);
  if (!q) return q.error();
  ivpf::world::set_name(out.name, name.value().c_str());
  if (type.value() == "sphere" || type.value() == "capsule") {
    const hal::Result<double> r = rd.number_in(n["radius"], field + ".radius", 1e-4, 5.0, "m");
    if (!r) return r.error();
    if (type.value() == "sphere") {
      out.shape = ivpf::geometry::Sphere{p.value(), r.value()};
      return {};
    }
    const hal::Result<double> h = rd.number_in(n["half_length"], field + ".half_length", 0.0, 5.0, "m");
    if (!h) return h.error();
    out.shape = ivpf::geometry::shape_of(ivpf::geometry::ShapeKind::kCapsule, p.value(), q.value(), Vec3(r.value(), h.value(), 0.0));
    return {};
  }
  if (type.value() == "box") {
    const hal::Result<Vec3> e = edges(rd, n["size"], field + ".size");
    if (!e) return e.error();
    out.shape = ivpf::geometry::Box{p.value(), q.value().toRotationMatrix(), 0.5 * e.value()};
    return {};
  }
  return rd.error(n["type"], field + ".type", "expected sphere, capsule or box, got '" + type.value() + "'");
}

hal::Result<> read_zone(const hal::config::Reader& rd, const YAML::Node& n, const std::string& field,
                        std::set<std::string>& seen, ivpf::world::Zone& out) {
  if (hal::Result<> r = rd.only_keys(n, field, {"name", "position", "size", "orientation", "rpy_deg", "applies_to"}); !r) {
    return r;
  }
  const hal::Result<std::string> name = element_name(rd, n, field, seen);
  if (!name) return name.error();
  const hal::Result<Vec3> p = vec3(rd, n["position"], field + ".position");
  if (!p) return p.error();
  const hal::Result<Vec3> e = edges(rd, n["size"], field + ".size");
  if (!e) return e.error();
  const hal::Result<Quat> q = orientation(rd, n, field);
  if (!q) return q.error();
  ivpf::world::set_name(out.name, name.value().c_str());
  out.box = ivpf::geometry::Box{p.value(), q.value().toRotationMatrix(), 0.5 * e.value()};
  out.tool_only = false;
  if (n["applies_to"]) {
    const hal::Result<std::string> a = rd.text(n["applies_to"], field + ".applies_to");
    if (!a) return a.error();
    if (a.value() == "tool") {
      out.tool_only = true;
    } else if (a.value() != "arm") {
      return rd.error(n["applies_to"], field + ".applies_to",
                      "expected arm (every moving body) or tool (the hand's bodies), got '" + a.value() + "'");
    }
  }
  return {};
}

template <typename T, std::size_t N, typename Read>
hal::Result<> read_list(const hal::config::Reader& rd, const YAML::Node& list, const std::string& field,
                        std::array<T, N>& out, int& count, Read&& read) {
  if (!list.IsSequence()) return rd.error(list, field, "expected a list");
  if (list.size() > N) return rd.error(list, field, "at most " + std::to_string(N) + " entries, got " + std::to_string(list.size()));
  count = 0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (hal::Result<> r = read(list[i], field + "[" + std::to_string(i) + "]", out[i]); !r) return r;
    ++count;
  }
  return {};
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec(const Vec3& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

std::string quat(const Quat& q) { return "[" + num(q.w()) + ", " + num(q.x()) + ", " + num(q.y()) + ", " + num(q.z()) + "]"; }

}  // namespace

hal::Result<> read_cell(const YAML::Node& map, const std::string& file, const std::string& section,
                        ivpf::world::Cell& cell) {
  const hal::config::Reader rd(file);
  if (hal::Result<> r = rd.only_keys(map, section, {"mounting_plane", "plane_z", "shapes", "zones"}); !r) return r;
  if (map["mounting_plane"]) {
    const hal::Result<bool> b = rd.boolean(map["mounting_plane"], section + ".mounting_plane");
    if (!b) return b.error();
    cell.mounting_plane = b.value();
  }
  if (map["plane_z"]) {
    const hal::Result<double> z = rd.number(map["plane_z"], section + ".plane_z");
    if (!z) return z.error();
    if (!(z.value() >= -1.0 && z.value() <= 0.0)) {
      return rd.error(map["plane_z"], section + ".plane_z",
                      "must be in [-1, 0] m (the base's foot is z = 0; the plane cannot be above it)");
    }
    cell.plane_z = z.value();
  }
  std::set<std::string> seen;
  if (const YAML::Node shapes = map["shapes"]) {
    hal::Result<> r = read_list(rd, shapes, section + ".shapes", cell.shapes, cell.num_shapes,
                                      [&](const YAML::Node& n, const std::string& f, ivpf::world::CellShape& out) {
                                        return read_shape(rd, n, f, seen, out);
                                      });
    if (!r) return r;
  }
  if (const YAML::Node zones = map["zones"]) {
    hal::Result<> r = read_list(rd, zones, section + ".zones", cell.zones, cell.num_zones,
                                      [&](const YAML::Node& n, const std::string& f, ivpf::world::Zone& out) {
                                        return read_zone(rd, n, f, seen, out);
                                      });
    if (!r) return r;
  }
  if (const char* why = ivpf::world::validate(cell)) return rd.error(map, section, why);
  return {};
}

std::string cell_yaml(const ivpf::world::Cell& cell, const std::string& indent) {
  std::string y = indent + "mounting_plane: " + (cell.mounting_plane ? "true" : "false") + "\n" + indent +
                  "plane_z: " + num(cell.plane_z) + "\n";
  if (cell.num_shapes > 0) {
    y += indent + "shapes:\n";
    for (int k = 0; k < cell.num_shapes; ++k) {
      const ivpf::world::CellShape& c = cell.shapes[static_cast<std::size_t>(k)];
      y += indent + "  - {name: \"" + std::string(c.name.data()) + "\", ";
      if (const auto* s = std::get_if<ivpf::geometry::Sphere>(&c.shape)) {
        y += "type: sphere, position: " + vec(s->center) + ", radius: " + num(s->radius);
      } else if (const auto* cp = std::get_if<ivpf::geometry::Capsule>(&c.shape)) {
        const Vec3 axis = cp->b - cp->a;
        const Quat q = Quat::FromTwoVectors(Vec3::UnitZ(), axis.norm() > 0.0 ? axis : Vec3::UnitZ());
        y += "type: capsule, position: " + vec(0.5 * (cp->a + cp->b)) + ", radius: " + num(cp->radius) +
             ", half_length: " + num(0.5 * axis.norm()) + ", orientation: " + quat(q);
      } else if (const auto* b = std::get_if<ivpf::geometry::Box>(&c.shape)) {
        y += "type: box, position: " + vec(b->center) + ", size: " + vec(2.0 * b->half_extents) +
             ", orientation: " + quat(Quat(b->rotation));
      }
      y += "}\n";
    }
  }
  if (cell.num_zones > 0) {
    y += indent + "zones:\n";
    for (int k = 0; k < cell.num_zones; ++k) {
      const ivpf::world::Zone& z = cell.zones[static_cast<std::size_t>(k)];
      y += indent + "  - {name: \"" + std::string(z.name.data()) + "\", position: " + vec(z.box.center) +
           ", size: " + vec(2.0 * z.box.half_extents) + ", orientation: " + quat(Quat(z.box.rotation)) +
           ", applies_to: " + (z.tool_only ? "tool" : "arm") + "}\n";
    }
  }
  return y;
}

}  // namespace firmware::config
