#pragma once
// The scenario reader's YAML helpers (sim_host/src/scenario.cpp): typed reads that raise a
// ParseError naming the file, the line and the field.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <initializer_list>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "hal/result.hpp"
#include "sim/scenario.hpp"

namespace sim::scenario_file {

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

  // A shared reader's error (file, line, field, reason) raised as this reader's.
  void check(const hal::Result<>& r) const {
    if (!r.ok()) throw ParseError(r.message());
  }

  [[nodiscard]] const std::string& file() const { return file_; }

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

}  // namespace sim::scenario_file
