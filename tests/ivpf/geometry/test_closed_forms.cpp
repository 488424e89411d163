// The closed-form capsule-box and sphere-box against the engine's general path (GJK on the cores,
// SAT penetration: distance_gjk), which was the engine before the closed forms, and against the
// independent oracle. Same signed distance to 1e-12 m, separated and overlapping; the same normal
// and witness points wherever the closest pair is unique; witnesses on the surfaces and the
// normal's conventions everywhere (the field and the safety layer read normal, point_a, point_b).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ivpf/geometry/distance.hpp"
#include "oracles.hpp"
#include "surface.hpp"

#include <CppUTest/TestHarness.h>

using namespace ivpf::geometry;

namespace {

#if defined(__SANITIZE_ADDRESS__) || defined(IVPF_EMULATED_TARGET)
constexpr int kPairs = 10000;
#else
constexpr int kPairs = 100000;
#endif
constexpr double kSame = 1e-12;  // m: closed form vs general path

struct Agreement {
  int pairs = 0;
  int overlapping = 0;
  int unique = 0;  // pairs whose closest pair is well separated from a tie (compared point by point)
  int unique_overlaps = 0;
  double max_overlap_point = 0.0;  // the same, for core overlaps
  double max_overlap_normal = 0.0;
  double max_distance = 0.0;
  double max_point = 0.0;
  double max_normal = 0.0;
  double max_witness = 0.0;
};

// A capsule drawn the way the benches and oracle suites draw them, now and then parallel to a box
// face or along a box axis (ties of the closest pair), or of zero length.
Capsule draw_capsule(oracle::Rng& g, const Box& b) {
  Capsule c = g.capsule(1.0);
  if (g.uniform(0.0, 1.0) < 0.15) {  // near the box: core overlaps and grazes
    const Vec3 shift = b.center + g.point(0.4) - 0.5 * (c.a + c.b);
    c.a += shift;
    c.b += shift;
  }
  const double kind = g.uniform(0.0, 1.0);
  if (kind < 0.05) {  // parallel to a box axis
    const Vec3 m = 0.5 * (c.a + c.b);
    const Vec3 d = b.rotation.col(static_cast<int>(g.uniform(0.0, 2.999))) * g.uniform(0.05, 0.5);
    c.a = m - d;
    c.b = m + d;
  } else if (kind < 0.07) {
    c.b = c.a;
  }
  return c;
}

void compare(const DistanceResult& ours, const DistanceResult& ref, bool unique_pair, Agreement& ag) {
  ++ag.pairs;
  CHECK_EQUAL(static_cast<int>(DistanceStatus::kOk), static_cast<int>(ours.status));
  const double dd = std::fabs(ours.distance - ref.distance);
  ag.max_distance = std::max(ag.max_distance, dd);
  if (dd > kSame) {
    std::printf("\n  distance off: ours %.17g general %.17g\n", ours.distance, ref.distance);
  }
  CHECK(dd <= kSame);
  if (unique_pair) {
    ++ag.unique;
    const double dp = std::max((ours.point_a - ref.point_a).norm(), (ours.point_b - ref.point_b).norm());
    const double dn = (ours.normal - ref.normal).norm();
    ag.max_point = std::max(ag.max_point, dp);
    ag.max_normal = std::max(ag.max_normal, dn);
    CHECK(dp <= 1e-9);
    CHECK(dn <= 1e-6);
  }
}

}  // namespace

TEST_GROUP(ClosedForm){};

TEST(ClosedForm, CapsuleBoxIsTheGeneralPathsDistanceSeparatedAndOverlapping) {
  oracle::Rng g(2601);
  Agreement ag;
  for (int i = 0; i < kPairs; ++i) {
    const Box b = g.box(1.0);
    const Capsule a = draw_capsule(g, b);
    const DistanceResult ours = distance(a, b);
    const DistanceResult ref = distance_gjk(a, b);
    const double core = oracle::segment_box(a.a, a.b, b);
    const bool overlap = !(core > 1e-9);
    ag.overlapping += overlap ? 1 : 0;
    // Ties (several closest pairs): a segment parallel to a box axis, or a zero-length one, where
    // the two paths may pick different (equally valid) witnesses; and grazing contacts.
    const Vec3 u = b.rotation.transpose() * (a.b - a.a);
    const double un = u.norm();
    const bool parallel = un == 0.0 || u.cwiseAbs().minCoeff() < 1e-6 * un ||
                          (u.cwiseAbs().array() > (1.0 - 1e-9) * un).any();
    compare(ours, ref, !parallel && std::fabs(core) > 1e-6 && !overlap, ag);
    if (overlap && !parallel) {
      ++ag.unique_overlaps;
      ag.max_overlap_point = std::max(ag.max_overlap_point, std::max((ours.point_a - ref.point_a).norm(),
                                                                     (ours.point_b - ref.point_b).norm()));
      ag.max_overlap_normal = std::max(ag.max_overlap_normal, (ours.normal - ref.normal).norm());
    }
    // Conventions: witnesses on the surfaces; separated, p_b - p_a = distance * normal; core
    // overlap, moving b by -distance * normal brings the shapes into contact.
    const double we = std::max({std::fabs(surface::signed_to(ours.point_a, a)),
                                std::fabs(surface::signed_to(ours.point_b, b)),
                                std::fabs((ours.point_b - ours.point_a).norm() - std::fabs(ours.distance))});
    ag.max_witness = std::max(ag.max_witness, we);
    CHECK(we <= 1e-9);
    DOUBLES_EQUAL(1.0, ours.normal.norm(), 1e-12);
    if (!overlap) {
      CHECK((ours.point_b - ours.point_a - ours.distance * ours.normal).norm() <= 1e-9);
      DOUBLES_EQUAL(core - a.radius, ours.distance, 1e-9);
    } else {
      Box moved = b;
      moved.center += -ours.distance * ours.normal;
      DOUBLES_EQUAL(0.0, oracle::segment_box(a.a, a.b, moved) - a.radius, 1e-9);
    }
  }
  std::printf("\n  capsule-box closed form vs general path: %d pairs (%d core overlaps), max |distance diff| "
              "%.2e m; on %d pairs with a unique closest pair max |point diff| %.2e m, |normal diff| %.2e; max "
              "witness error %.2e m; core overlaps not parallel to an axis: %d, max |point diff| %.2e m, |normal "
              "diff| %.2e",
              ag.pairs, ag.overlapping, ag.max_distance, ag.unique, ag.max_point, ag.max_normal, ag.max_witness,
              ag.unique_overlaps, ag.max_overlap_point, ag.max_overlap_normal);
  CHECK(ag.max_overlap_point <= 1e-9);  // the same SAT axis and the same touching point
  CHECK(ag.max_overlap_normal <= 1e-9);
  CHECK(ag.overlapping > kPairs / 20);
  CHECK(ag.unique > kPairs / 2);
}

// Segments that run through the box, end inside it, lie along a face, or touch an edge: the walk's
// corner cases, each against the general path and the oracle.
TEST(ClosedForm, CapsuleBoxCornerCases) {
  Box b;
  b.center = Vec3(0.1, -0.2, 0.3);
  b.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())).toRotationMatrix();
  b.half_extents = Vec3(0.2, 0.1, 0.05);
  const auto world = [&](const Vec3& l) { return Vec3(b.center + b.rotation * l); };
  struct Case {
    Vec3 a;
    Vec3 b;
    double expected_core;  // the core distance (negative: minus the depth)
  };
  const Case cases[] = {
      {Vec3(-0.5, 0.0, 0.0), Vec3(0.5, 0.0, 0.0), -0.05},    // through the box along x
      {Vec3(0.0, 0.0, 0.0), Vec3(0.0, 0.0, 0.5), -0.05},     // from the centre out through +z
      {Vec3(0.0, 0.0, 0.2), Vec3(0.0, 0.0, 0.5), 0.15},      // above +z, along z
      {Vec3(-0.1, 0.0, 0.15), Vec3(0.1, 0.0, 0.15), 0.10},   // parallel to the +z face
      {Vec3(0.3, 0.2, 0.0), Vec3(0.3, 0.2, 0.0), std::sqrt(0.02)},  // zero length, off an edge
      {Vec3(0.3, 0.3, -0.2), Vec3(0.3, -0.3, 0.2), 0.1},     // crossing past the x = 0.2 face
      {Vec3(0.19, 0.0, 0.0), Vec3(0.5, 0.0, 0.0), -0.01},    // one end just inside the x face
  };
  for (const Case& c : cases) {
    const Capsule cap{world(c.a), world(c.b), 0.02};
    const DistanceResult ours = distance(cap, b);
    const DistanceResult ref = distance_gjk(cap, b);
    DOUBLES_EQUAL(c.expected_core - 0.02, ours.distance, 1e-12);
    DOUBLES_EQUAL(ref.distance, ours.distance, kSame);
    surface::check_witnesses(ours, cap, b);
  }
}

TEST(ClosedForm, SphereBoxIsTheGeneralPathsDistance) {
  oracle::Rng g(2602);
  Agreement ag;
  for (int i = 0; i < kPairs; ++i) {
    const Box b = g.box(1.0);
    Sphere a = g.sphere(1.0);
    if (g.uniform(0.0, 1.0) < 0.1) a.center = b.center + g.point(0.4);  // overlaps and grazes
    const DistanceResult ours = distance(a, b);
    const DistanceResult ref = distance_gjk(a, b);
    const double core = oracle::point_box_signed(a.center, b);
    ag.overlapping += core < 0.0 ? 1 : 0;
    compare(ours, ref, std::fabs(core) > 1e-6 && core > 0.0, ag);
  }
  std::printf("\n  sphere-box closed form vs general path: %d pairs (%d core overlaps), max |distance diff| %.2e m, "
              "max |point diff| %.2e m, |normal diff| %.2e (separated)",
              ag.pairs, ag.overlapping, ag.max_distance, ag.max_point, ag.max_normal);
  CHECK(ag.overlapping > kPairs / 50);
}
