// The distance engine fed arbitrary shape pairs: spheres, capsules, boxes and hulls with sizes and
// positions within a few metres (where the scene lives), and now and then any double at all (NaN,
// infinities, huge and subnormal values). It must never crash or read uninitialised memory; an
// input it accepts gives finite numbers, a unit normal and witness points consistent with the
// distance; an input it rejects says so in its status.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_input.hpp"
#include "ivpf/geometry/distance.hpp"

namespace {

using ivpf::geometry::Vec3;

Vec3 point(ivpf::fuzz::Input& in, double range) {
  const double x = in.number(range);
  const double y = in.number(range);
  const double z = in.number(range);
  return {x, y, z};
}

ivpf::geometry::Shape shape(ivpf::fuzz::Input& in) {
  using namespace ivpf::geometry;
  switch (in.u8() % 4) {
    case 0:
      return Sphere{point(in, 3.0), in.number(1.0)};
    case 1: {
      const Vec3 a = point(in, 3.0);
      const Vec3 b = (in.u8() & 3U) == 0 ? a : point(in, 3.0);  // now and then degenerate
      return Capsule{a, b, in.number(1.0)};
    }
    case 2: {
      Box box;
      box.center = point(in, 3.0);
      if ((in.u8() & 15U) == 15U) {
        for (int i = 0; i < 9; ++i) {
          box.rotation(i / 3, i % 3) = in.number(1.0);  // anything, mostly not a rotation
        }
      } else {
        const double w = in.bounded(1.0);
        const double x = in.bounded(1.0);
        const double y = in.bounded(1.0);
        const double z = in.bounded(1.0);
        Eigen::Quaterniond q(w, x, y, z);
        q = q.norm() < 1e-3 ? Eigen::Quaterniond::Identity() : q.normalized();
        box.rotation = q.toRotationMatrix();
      }
      box.half_extents = point(in, 1.0);
      return box;
    }
    default: {
      ConvexHull hull;
      hull.count = static_cast<int>(in.u8() % (kMaxHullVertices + 2)) - 1;  // -1 .. 33: some invalid
      const Vec3 c = point(in, 3.0);
      for (int i = 0; i < kMaxHullVertices; ++i) {
        hull.vertices[static_cast<std::size_t>(i)] = c + point(in, 0.5);
      }
      hull.radius = in.number(0.2);
      return hull;
    }
  }
}

bool finite(const Vec3& v) { return v.allFinite(); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using ivpf::geometry::DistanceStatus;
  ivpf::fuzz::Input in(data, size);
  const auto a = shape(in);
  const auto b = shape(in);
  const auto r = ivpf::geometry::distance(a, b);
  const bool valid = ivpf::geometry::validate(a) == DistanceStatus::kOk &&
                     ivpf::geometry::validate(b) == DistanceStatus::kOk;
  if (!valid) {
    ivpf::fuzz::check(r.status == DistanceStatus::kInvalidInput || r.status == DistanceStatus::kDegenerateInput,
                      "rejected input reported in the status");
    ivpf::fuzz::check(std::isnan(r.distance), "rejected input gives NaN distance");
    return 0;
  }
  ivpf::fuzz::check(r.status == DistanceStatus::kOk || r.status == DistanceStatus::kIterationCap,
                    "valid input accepted");
  ivpf::fuzz::check(std::isfinite(r.distance), "finite distance");
  ivpf::fuzz::check(finite(r.point_a) && finite(r.point_b) && finite(r.normal), "finite witnesses and normal");
  ivpf::fuzz::check(std::abs(r.normal.norm() - 1.0) < 1e-6, "unit normal");
  if (r.status == DistanceStatus::kOk && r.distance > 1e-6) {
    // Separated: the witness points are the distance apart (1e-6 m plus relative slack).
    const double gap = (r.point_b - r.point_a).norm();
    ivpf::fuzz::check(std::abs(gap - r.distance) <= 1e-6 + 1e-9 * std::abs(r.distance),
                      "witness gap equals the distance");
  }
  return 0;
}
