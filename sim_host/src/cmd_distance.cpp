// ivpf-sim distance: signed distance, witness points and normal between two shapes, for debugging
// a scene by hand.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "ivpf/geometry/distance.hpp"

namespace sim::cli {
namespace {

namespace geo = ivpf::geometry;

// Unit quaternions in a shape string are accepted when their norm is within this of 1 (they are
// then renormalised, so that 6-decimal input is fine); anything else is a typo, not a rotation.
constexpr double kQuaternionNormTolerance = 1e-6;

const char* const kShapeHelp =
    "sphere:cx,cy,cz,r | capsule:ax,ay,az,bx,by,bz,r | box:cx,cy,cz,qw,qx,qy,qz,hx,hy,hz\n"
    "(metres; box rotation as a unit quaternion w,x,y,z; hx,hy,hz are half extents)";

struct DistanceOptions {
  std::string a;
  std::string b;
  bool json = false;
};

// Parses "kind:v1,v2,...": every value a finite number, nothing else in the string.
bool parse_numbers(const std::string& body, std::vector<double>& out, std::string& error) {
  out.clear();
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = body.find(',', pos);
    const std::string item = body.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    if (item.empty()) {
      error = "empty value";
      return false;
    }
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || errno == ERANGE) {
      error = "'" + item + "' is not a number";
      return false;
    }
    if (!std::isfinite(v)) {
      error = "'" + item + "' is not finite";
      return false;
    }
    out.push_back(v);
    if (comma == std::string::npos) {
      return true;
    }
    pos = comma + 1;
  }
}

std::optional<geo::Shape> parse_shape(const std::string& text, std::string& error) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos) {
    error = "missing 'kind:' prefix";
    return std::nullopt;
  }
  const std::string kind = text.substr(0, colon);
  std::vector<double> v;
  if (!parse_numbers(text.substr(colon + 1), v, error)) {
    return std::nullopt;
  }
  auto expect = [&](std::size_t n) {
    if (v.size() != n) {
      error = kind + " takes " + std::to_string(n) + " numbers, got " + std::to_string(v.size());
      return false;
    }
    return true;
  };
  // n numbers, the last a radius.
  auto expect_radius = [&](std::size_t n) {
    if (!expect(n)) return false;
    if (v[n - 1] < 0.0) {
      error = "negative radius";
      return false;
    }
    return true;
  };
  if (kind == "sphere") {
    if (!expect_radius(4)) {
      return std::nullopt;
    }
    return geo::Shape{geo::Sphere{geo::Vec3(v[0], v[1], v[2]), v[3]}};
  }
  if (kind == "capsule") {
    if (!expect_radius(7)) {
      return std::nullopt;
    }
    return geo::Shape{geo::Capsule{geo::Vec3(v[0], v[1], v[2]), geo::Vec3(v[3], v[4], v[5]), v[6]}};
  }
  if (kind == "box") {
    if (!expect(10)) {
      return std::nullopt;
    }
    Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    const double n = q.norm();
    if (std::fabs(n - 1.0) > kQuaternionNormTolerance) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "quaternion norm %.9g is not 1 (tolerance %g)", n,
                    kQuaternionNormTolerance);
      error = buf;
      return std::nullopt;
    }
    q.normalize();
    if (v[7] < 0.0 || v[8] < 0.0 || v[9] < 0.0) {
      error = "negative half extent";
      return std::nullopt;
    }
    geo::Box b;
    b.center = geo::Vec3(v[0], v[1], v[2]);
    b.rotation = q.toRotationMatrix();
    b.half_extents = geo::Vec3(v[7], v[8], v[9]);
    return geo::Shape{b};
  }
  error = "unknown shape kind '" + kind + "' (sphere, capsule or box)";
  return std::nullopt;
}

int run_distance(const DistanceOptions& o) {
  std::string error;
  const std::optional<geo::Shape> a = parse_shape(o.a, error);
  if (!a) {
    std::fprintf(stderr, "ivpf-sim distance: SHAPE_A '%s': %s\n  expected %s\n", o.a.c_str(),
                 error.c_str(), kShapeHelp);
    return kExitUsage;
  }
  const std::optional<geo::Shape> b = parse_shape(o.b, error);
  if (!b) {
    std::fprintf(stderr, "ivpf-sim distance: SHAPE_B '%s': %s\n  expected %s\n", o.b.c_str(),
                 error.c_str(), kShapeHelp);
    return kExitUsage;
  }
  const geo::DistanceResult r = geo::distance(*a, *b);
  if (o.json) {
    auto vec = [](const geo::Vec3& v) { return nlohmann::ordered_json::array({v.x(), v.y(), v.z()}); };
    const nlohmann::ordered_json j = {{"distance", r.distance},
                                      {"point_a", vec(r.point_a)},
                                      {"point_b", vec(r.point_b)},
                                      {"normal", vec(r.normal)},
                                      {"status", geo::to_string(r.status)}};
    std::printf("%s\n", j.dump().c_str());
    return kExitOk;
  }
  std::printf("distance [m]  %+.12f  (%s)\n", r.distance,
              r.distance > 0.0 ? "separated" : (r.distance < 0.0 ? "overlapping" : "touching"));
  std::printf("point_a  [m]  %+.9f %+.9f %+.9f\n", r.point_a.x(), r.point_a.y(), r.point_a.z());
  std::printf("point_b  [m]  %+.9f %+.9f %+.9f\n", r.point_b.x(), r.point_b.y(), r.point_b.z());
  std::printf("normal   a->b %+.9f %+.9f %+.9f\n", r.normal.x(), r.normal.y(), r.normal.z());
  std::printf("status        %s\n", geo::to_string(r.status));
  return kExitOk;
}

}  // namespace

void add_distance_command(CLI::App& app, int& exit_code) {
  const auto [cmd, opts] = add_command<DistanceOptions>(
      app, exit_code, "distance", run_distance,
      std::string("Signed distance between two shapes (negative when overlapping), the witness\n"
                  "points on each and the unit normal from A to B. Shapes:\n") +
          kShapeHelp);
  cmd->add_option("SHAPE_A", opts->a, "First shape")->required();
  cmd->add_option("SHAPE_B", opts->b, "Second shape")->required();
  cmd->add_flag("--json", opts->json,
                "Print {\"distance\":d,\"point_a\":[...],\"point_b\":[...],\"normal\":[...],"
                "\"status\":\"ok\"}");
}

}  // namespace sim::cli
