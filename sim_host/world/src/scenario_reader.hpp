#pragma once
// The scenario reader's YAML helpers (scenario.cpp): hal::config's typed reads, raised as a
// ParseError naming the file, the line and the field.
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "hal/config/reader.hpp"
#include "hal/base/result.hpp"
#include "sim/scenario.hpp"

namespace sim::scenario_file {

constexpr double kDeg = std::numbers::pi / 180.0;

struct ParseError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The scenario parser's view of hal::config::Reader (the one typed reader of every config file):
// the same reads and messages, raised as a ParseError, which the parser's callers turn back into
// a hal::Result (sim::parse_scenario).
class Reader {
 public:
  explicit Reader(std::string file) : typed_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& n, const std::string& field, const std::string& msg) const {
    throw ParseError(typed_.error(n, field, msg).message());
  }

  double number(const YAML::Node& n, const std::string& field) const { return take(typed_.number(n, field)); }

  double number_or(const YAML::Node& parent, const char* key, double def, const std::string& field) const {
    const YAML::Node n = parent[key];
    return n.IsDefined() ? number(n, field) : def;
  }

  double positive(const YAML::Node& n, const std::string& field) const { return take(typed_.positive(n, field)); }

  bool boolean(const YAML::Node& n, const std::string& field) const { return take(typed_.boolean(n, field)); }

  std::string text(const YAML::Node& n, const std::string& field) const { return take(typed_.text(n, field)); }

  template <int N>
  Eigen::Matrix<double, N, 1> vec(const YAML::Node& n, const std::string& field) const {
    const auto a = take(typed_.numbers<static_cast<std::size_t>(N)>(n, field));
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = a[static_cast<std::size_t>(i)];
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

  // A shared reader's error (file, line, field, reason) raised as this reader's.
  void check(const hal::Result<>& r) const {
    if (!r.ok()) throw ParseError(r.message());
  }

  [[nodiscard]] const std::string& file() const { return typed_.file(); }

  void only_keys(const YAML::Node& n, const std::string& field,
                 std::initializer_list<const char*> keys) const {
    check(typed_.only_keys(n, field, keys));
  }

 private:
  template <typename T>
  T take(hal::Result<T> r) const {
    if (!r.ok()) throw ParseError(r.message());
    return std::move(r).value();
  }

  hal::config::Reader typed_;
};

}  // namespace sim::scenario_file
