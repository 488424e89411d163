// ivpf-sim distance: signed distance, witness points and normal between two shapes, for debugging
// a scene by hand.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <utility>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "hal/base/result.hpp"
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
hal::Result<std::vector<double>> parse_numbers(const std::string& body) {
  std::vector<double> out;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = body.find(',', pos);
    const std::string item = body.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    if (item.empty()) {
      return hal::failure("empty value");
    }
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || errno == ERANGE) {
      return hal::failure("'" + item + "' is not a number");
    }
    if (!std::isfinite(v)) {
      return hal::failure("'" + item + "' is not finite");
    }
    out.push_back(v);
    if (comma == std::string::npos) {
      return out;
    }
    pos = comma + 1;
  }
}

hal::Result<geo::Shape> parse_shape(const std::string& text) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos) {
    return hal::failure("missing 'kind:' prefix");
  }
  const std::string kind = text.substr(0, colon);
  hal::Result<std::vector<double>> numbers = parse_numbers(text.substr(colon + 1));
  if (!numbers) {
    return numbers.error();
  }
  const std::vector<double> v = std::move(numbers).value();
  // Empty when v has n numbers (the last a radius >= 0 when `radius`), else why not.
  auto wrong = [&](std::size_t n, bool radius) -> std::string {
    if (v.size() != n) return kind + " takes " + std::to_string(n) + " numbers, got " + std::to_string(v.size());
    if (radius && v[n - 1] < 0.0) return "negative radius";
    return "";
  };
  if (kind == "sphere") {
    if (const std::string why = wrong(4, true); !why.empty()) return hal::failure(why);
    return geo::Shape{geo::Sphere{geo::Vec3(v[0], v[1], v[2]), v[3]}};
  }
  if (kind == "capsule") {
    if (const std::string why = wrong(7, true); !why.empty()) return hal::failure(why);
    return geo::Shape{geo::Capsule{geo::Vec3(v[0], v[1], v[2]), geo::Vec3(v[3], v[4], v[5]), v[6]}};
  }
  if (kind == "box") {
    if (const std::string why = wrong(10, false); !why.empty()) return hal::failure(why);
    Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    const double n = q.norm();
    if (std::fabs(n - 1.0) > kQuaternionNormTolerance) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "quaternion norm %.9g is not 1 (tolerance %g)", n,
                    kQuaternionNormTolerance);
      return hal::failure(buf);
    }
    q.normalize();
    if (v[7] < 0.0 || v[8] < 0.0 || v[9] < 0.0) {
      return hal::failure("negative half extent");
    }
    geo::Box b;
    b.center = geo::Vec3(v[0], v[1], v[2]);
    b.rotation = q.toRotationMatrix();
    b.half_extents = geo::Vec3(v[7], v[8], v[9]);
    return geo::Shape{b};
  }
  return hal::failure("unknown shape kind '" + kind + "' (sphere, capsule or box)");
}

int run_distance(const DistanceOptions& o) {
  const hal::Result<geo::Shape> a = parse_shape(o.a);
  if (!a) {
    std::fprintf(stderr, "ivpf-sim distance: SHAPE_A '%s': %s\n  expected %s\n", o.a.c_str(),
                 a.message().c_str(), kShapeHelp);
    return kExitUsage;
  }
  const hal::Result<geo::Shape> b = parse_shape(o.b);
  if (!b) {
    std::fprintf(stderr, "ivpf-sim distance: SHAPE_B '%s': %s\n  expected %s\n", o.b.c_str(),
                 b.message().c_str(), kShapeHelp);
    return kExitUsage;
  }
  const geo::DistanceResult r = geo::distance(a.value(), b.value());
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
