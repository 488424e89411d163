// Distance engine: the named hard cases, input checks, symmetry, hulls and the no-heap rule.
#include <cmath>
#include <limits>
#include <vector>

#include "alloc_counter.hpp"
#include "ivpf/geometry/distance.hpp"
#include "oracles.hpp"
#include "surface.hpp"

#include <CppUTest/TestHarness.h>

using namespace ivpf::geometry;

namespace {

Box axis_box(const Vec3& c, const Vec3& h) {
  Box b;
  b.center = c;
  b.half_extents = h;
  return b;
}

ConvexHull hull_of(const Box& b, double radius = 0.0) {
  ConvexHull h;
  const auto c = oracle::corners(b);
  for (std::size_t i = 0; i < c.size(); ++i) {
    h.vertices[i] = c[i];
  }
  h.count = 8;
  h.radius = radius;
  return h;
}

int status_of(const DistanceResult& r) { return static_cast<int>(r.status); }
constexpr int kOk = static_cast<int>(DistanceStatus::kOk);
constexpr int kInvalid = static_cast<int>(DistanceStatus::kInvalidInput);
constexpr int kDegenerate = static_cast<int>(DistanceStatus::kDegenerateInput);

}  // namespace

// Given two unit boxes 4 m apart along y (FCL issue #508 gives sqrt(10) with GST_LIBCCD), when
// their distance is queried, then it is exactly 3 along +y.
TEST_GROUP(HardCases){};

TEST(HardCases, Fcl508FaceParallelUnitBoxes) {
  const Box a = axis_box(Vec3::Zero(), Vec3::Constant(0.5));
  const Box b = axis_box(Vec3(0.0, 4.0, 0.0), Vec3::Constant(0.5));
  const DistanceResult r = distance(a, b);
  CHECK_EQUAL(kOk, status_of(r));
  DOUBLES_EQUAL(3.0, r.distance, 1e-12);
  DOUBLES_EQUAL(1.0, r.normal.y(), 1e-12);
  surface::check_witnesses(r, a, b, 1e-12);
}

// Given cubes of side 2 at z = 0 and z = 1.9 (libccd issue #25: EPA depth 0, NaN direction), then
// the signed distance is -0.1 along +z.
TEST(HardCases, Libccd25OverlappingCubes) {
  const Box a = axis_box(Vec3::Zero(), Vec3::Constant(1.0));
  const Box b = axis_box(Vec3(0.0, 0.0, 1.9), Vec3::Constant(1.0));
  const DistanceResult r = distance(a, b);
  CHECK_EQUAL(kOk, status_of(r));
  DOUBLES_EQUAL(-0.1, r.distance, 1e-12);
  DOUBLES_EQUAL(1.0, r.normal.z(), 1e-12);
  surface::check_witnesses(r, a, b, 1e-12);
  // And the same cubes as hulls go through EPA to the same answer.
  const DistanceResult h = distance(Shape{hull_of(a)}, Shape{hull_of(b)});
  CHECK_EQUAL(kOk, status_of(h));
  DOUBLES_EQUAL(-0.1, h.distance, 1e-12);
  DOUBLES_EQUAL(1.0, h.normal.z(), 1e-12);
}

TEST(HardCases, TouchingBoxesFaceToFace) {
  const Box a = axis_box(Vec3::Zero(), Vec3::Constant(0.5));
  const Box b = axis_box(Vec3(1.0, 0.2, -0.1), Vec3::Constant(0.5));
  const DistanceResult r = distance(a, b);
  CHECK_EQUAL(kOk, status_of(r));
  DOUBLES_EQUAL(0.0, r.distance, 1e-12);
  surface::check_witnesses(r, a, b, 1e-12);
}

TEST(HardCases, NearTouchingPairsOneNanometreApart) {
  const double gap = 1e-9;
  // spheres
  DistanceResult r = distance(Sphere{Vec3::Zero(), 0.5}, Sphere{Vec3(1.0 + gap, 0, 0), 0.5});
  DOUBLES_EQUAL(gap, r.distance, 1e-15);
  // crossing capsules
  const Capsule c1{Vec3(-1, 0, 0), Vec3(1, 0, 0), 0.1};
  const Capsule c2{Vec3(0, -1, 0.2 + gap), Vec3(0, 1, 0.2 + gap), 0.1};
  r = distance(c1, c2);
  DOUBLES_EQUAL(gap, r.distance, 1e-15);
  surface::check_witnesses(r, c1, c2, 1e-14);
  // capsule over a rotated box's edge
  Box b;
  b.rotation = Eigen::AngleAxisd(M_PI / 4, Vec3::UnitZ()).toRotationMatrix();
  b.half_extents = Vec3(0.5, 0.5, 0.5);
  const double edge = 0.5 * std::sqrt(2.0);
  const Capsule c3{Vec3(edge + 0.1 + gap, 0, -2), Vec3(edge + 0.1 + gap, 0, 2), 0.1};
  r = distance(c3, b);
  CHECK_EQUAL(kOk, status_of(r));
  DOUBLES_EQUAL(gap, r.distance, 1e-14);
  surface::check_witnesses(r, c3, b, 1e-12);
  // box-box, face to face
  const Box b1 = axis_box(Vec3::Zero(), Vec3::Constant(0.5));
  const Box b2 = axis_box(Vec3(0.3, 0.2, 1.0 + gap), Vec3::Constant(0.5));
  r = distance(b1, b2);
  DOUBLES_EQUAL(gap, r.distance, 1e-14);
  surface::check_witnesses(r, b1, b2, 1e-12);
}

TEST(HardCases, ParallelSegments) {
  // side by side, overlapping in extent: the distance between the lines
  const Capsule a{Vec3(0, 0, 0), Vec3(2, 0, 0), 0.1};
  const Capsule b{Vec3(0.5, 1, 0), Vec3(3, 1, 0), 0.2};
  DistanceResult r = distance(a, b);
  DOUBLES_EQUAL(0.7, r.distance, 1e-15);
  surface::check_witnesses(r, a, b, 1e-15);
  // collinear, disjoint: endpoint to endpoint
  const Capsule c{Vec3(3, 0, 0), Vec3(5, 0, 0), 0.1};
  r = distance(a, c);
  DOUBLES_EQUAL(0.8, r.distance, 1e-15);
  DOUBLES_EQUAL(1.0, r.normal.x(), 1e-15);
  // collinear, overlapping: cores intersect, depth = r_a + r_b along a perpendicular
  const Capsule d{Vec3(1, 0, 0), Vec3(5, 0, 0), 0.1};
  r = distance(a, d);
  DOUBLES_EQUAL(-0.2, r.distance, 1e-15);
  DOUBLES_EQUAL(0.0, r.normal.dot(Vec3::UnitX()), 1e-15);
  surface::check_witnesses(r, a, d, 1e-15);
  // antiparallel, nearly parallel (1e-12 rad)
  const Capsule e{Vec3(2, 0.5, 0), Vec3(-1, 0.5 + 3e-12, 0), 0.1};
  r = distance(a, e);
  DOUBLES_EQUAL(0.3, r.distance, 1e-12);
  surface::check_witnesses(r, a, e, 1e-12);
}

TEST(HardCases, ZeroLengthCapsules) {
  const Capsule p{Vec3(1, 1, 1), Vec3(1, 1, 1), 0.25};
  const Capsule q{Vec3(1, 1, 3), Vec3(1, 1, 3), 0.25};
  DistanceResult r = distance(p, q);
  DOUBLES_EQUAL(1.5, r.distance, 1e-15);
  surface::check_witnesses(r, p, q, 1e-15);
  const Capsule s{Vec3(-1, 0, 0), Vec3(3, 0, 0), 0.25};
  r = distance(p, s);
  DOUBLES_EQUAL(std::sqrt(2.0) - 0.5, r.distance, 1e-15);
  surface::check_witnesses(r, p, s, 1e-14);
  r = distance(s, p);
  DOUBLES_EQUAL(std::sqrt(2.0) - 0.5, r.distance, 1e-15);
  r = distance(p, Sphere{Vec3(1, 1, 1), 0.5});  // concentric
  DOUBLES_EQUAL(-0.75, r.distance, 1e-15);
  DOUBLES_EQUAL(1.0, r.normal.norm(), 1e-15);
  const Box b = axis_box(Vec3::Zero(), Vec3::Constant(0.5));
  r = distance(p, b);
  DOUBLES_EQUAL(std::sqrt(0.75) - 0.25, r.distance, 1e-14);
  surface::check_witnesses(r, p, b, 1e-14);
  const Capsule inside{Vec3(0.1, 0.2, 0.0), Vec3(0.1, 0.2, 0.0), 0.05};
  r = distance(inside, b);
  DOUBLES_EQUAL(-0.35, r.distance, 1e-14);  // 0.3 to the +y face, plus the radius
  DOUBLES_EQUAL(-1.0, r.normal.y(), 1e-14);
  surface::check_witnesses(r, inside, b, 1e-14);
}

// Given a capsule whose core lies entirely inside a box, then the signed distance is minus the
// smallest translation that brings the whole capsule out (exact, from the box's face normals and
// the cross products with the segment).
TEST(HardCases, CapsuleEntirelyInsideBox) {
  const Box b = axis_box(Vec3::Zero(), Vec3::Constant(1.0));
  const Capsule c{Vec3(-0.2, 0.1, 0.0), Vec3(0.3, 0.1, 0.0), 0.1};
  DistanceResult r = distance(c, b);
  CHECK_EQUAL(kOk, status_of(r));
  DOUBLES_EQUAL(-1.0, r.distance, 1e-14);
  DOUBLES_EQUAL(-1.0, r.normal.y(), 1e-14);  // b moves along -y, i.e. a leaves through +y
  surface::check_witnesses(r, c, b, 1e-14);
  // moving b by -distance along the normal brings them into contact
  Box moved = b;
  moved.center += -r.distance * r.normal;
  DOUBLES_EQUAL(0.0, distance(c, moved).distance, 1e-12);
  // and a tilted capsule inside a rotated box
  Box rb = b;
  rb.rotation = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  rb.half_extents = Vec3(1.0, 0.6, 0.8);
  const Capsule t{Vec3(-0.3, 0.1, 0.05), Vec3(0.25, -0.05, 0.1), 0.05};
  r = distance(t, rb);
  CHECK(r.distance < 0.0);
  Box out = rb;
  out.center += -r.distance * r.normal;
  DOUBLES_EQUAL(0.0, distance(t, out).distance, 1e-12);
  out.center += 1e-6 * r.normal;
  DOUBLES_EQUAL(1e-6, distance(t, out).distance, 1e-12);
}

TEST(HardCases, FarFromTheOrigin) {
  oracle::Rng rng(7);
  const Vec3 offset(1e3, -1e3, 1e3);
  for (int i = 0; i < 2000; ++i) {
    Capsule c = rng.capsule(1.0);
    Box b = rng.box(1.0);
    Capsule k = rng.capsule(1.0);
    const DistanceResult r0 = distance(c, b);
    const DistanceResult r2 = distance(c, k);
    c.a += offset;
    c.b += offset;
    b.center += offset;
    k.a += offset;
    k.b += offset;
    const DistanceResult r1 = distance(c, b);
    const DistanceResult r3 = distance(c, k);
    DOUBLES_EQUAL(r0.distance, r1.distance, 1e-9);
    DOUBLES_EQUAL(r2.distance, r3.distance, 1e-9);
    if (r1.distance > 0.0) {
      DOUBLES_EQUAL(oracle::segment_box(c.a, c.b, b) - c.radius, r1.distance, 1e-9);
      surface::check_witnesses(r1, c, b, 1e-9);
    }
    surface::check_witnesses(r3, c, k, 1e-9);
  }
}

TEST_GROUP(InputChecks){};

// Found by fuzz_distance: a sphere at z = -5e303 (finite) gave an infinite distance with status ok.
TEST(InputChecks, CoordinatesBeyondAMillionMetresAreInvalidInput) {
  const Sphere origin{Vec3::Zero(), 0.0};
  const DistanceResult r = distance(Sphere{Vec3(0.0, 0.98, -5.48746e303), 0.0078}, origin);
  CHECK_EQUAL(kInvalid, status_of(r));
  CHECK(std::isnan(r.distance));
  CHECK_EQUAL(kInvalid, status_of(distance(Sphere{Vec3::Zero(), 2e6}, origin)));
  CHECK_EQUAL(kInvalid, status_of(distance(axis_box(Vec3(0, 0, 0), Vec3(1e7, 1, 1)), origin)));
  // 1e3 m from the origin is still a scene (the hard case of the reference list).
  const DistanceResult far = distance(Sphere{Vec3(1e3, 0, 0), 0.5}, Sphere{Vec3(1e3 + 2.0, 0, 0), 0.5});
  CHECK_EQUAL(kOk, status_of(far));
  DOUBLES_EQUAL(1.0, far.distance, 1e-12);
}

TEST(InputChecks, NanAndInfAreInvalidInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Sphere s{Vec3::Zero(), 1.0};
  const Capsule c{Vec3::Zero(), Vec3::UnitX(), 0.1};
  const Box b = axis_box(Vec3(3, 0, 0), Vec3::Constant(0.5));
  DistanceResult r = distance(Sphere{Vec3(nan, 0, 0), 1.0}, s);
  CHECK_EQUAL(kInvalid, status_of(r));
  CHECK(std::isnan(r.distance));
  CHECK_EQUAL(kInvalid, status_of(distance(Capsule{Vec3::Zero(), Vec3(0, inf, 0), 0.1}, s)));
  CHECK_EQUAL(kInvalid, status_of(distance(c, Capsule{Vec3::Zero(), Vec3::UnitX(), nan})));
  Box bad = b;
  bad.rotation(1, 2) = nan;
  CHECK_EQUAL(kInvalid, status_of(distance(c, bad)));
  bad = b;
  bad.half_extents.z() = inf;
  CHECK_EQUAL(kInvalid, status_of(distance(s, bad)));
  bad = b;
  bad.center.x() = -inf;
  CHECK_EQUAL(kInvalid, status_of(distance(bad, b)));
  ConvexHull h = hull_of(b);
  h.vertices[3].y() = nan;
  CHECK_EQUAL(kInvalid, status_of(distance(Shape{c}, Shape{h})));
  CHECK_EQUAL(kInvalid, status_of(distance(Shape{h}, Shape{s})));
}

TEST(InputChecks, NegativeSizesNonOrthonormalRotationsAndEmptyHullsAreDegenerate) {
  const Sphere s{Vec3::Zero(), 1.0};
  const Box b = axis_box(Vec3(3, 0, 0), Vec3::Constant(0.5));
  CHECK_EQUAL(kDegenerate, status_of(distance(Sphere{Vec3::Zero(), -0.1}, s)));
  CHECK_EQUAL(kDegenerate, status_of(distance(Capsule{Vec3::Zero(), Vec3::UnitX(), -1e-3}, b)));
  Box bad = b;
  bad.half_extents.y() = -0.1;
  CHECK_EQUAL(kDegenerate, status_of(distance(s, bad)));
  bad = b;
  bad.rotation *= 1.01;
  CHECK_EQUAL(kDegenerate, status_of(distance(bad, b)));
  ConvexHull h;
  CHECK_EQUAL(kDegenerate, status_of(distance(Shape{s}, Shape{h})));
  h.count = kMaxHullVertices + 1;
  CHECK_EQUAL(kDegenerate, status_of(distance(Shape{h}, Shape{b})));
  // zero sizes are fine: a box of zero extent is a point
  bad = b;
  bad.half_extents.setZero();
  const DistanceResult r = distance(s, bad);
  CHECK_EQUAL(kOk, status_of(r));
  DOUBLES_EQUAL(2.0, r.distance, 1e-15);
  STRCMP_EQUAL("ok", to_string(DistanceStatus::kOk));
  STRCMP_EQUAL("invalid_input", to_string(DistanceStatus::kInvalidInput));
}

TEST_GROUP(Dispatch){};

// Given any ordered pair of shapes, when swapped, then the distance is the same and the normal
// and witness points swap.
TEST(Dispatch, GenericEntryPointIsSymmetric) {
  oracle::Rng rng(11);
  for (int i = 0; i < 500; ++i) {
    const Box bx = rng.box(1.0);
    const Shape shapes[5] = {rng.sphere(1.0), rng.capsule(1.0), rng.box(1.0), hull_of(bx, 0.05),
                             rng.capsule(1.0)};
    for (const Shape& a : shapes) {
      for (const Shape& b : shapes) {
        const DistanceResult ab = distance(a, b);
        const DistanceResult ba = distance(b, a);
        CHECK_EQUAL(kOk, status_of(ab));
        DOUBLES_EQUAL(ab.distance, ba.distance, 1e-9);
        if (ab.distance > 1e-6) {
          CHECK((ab.normal + ba.normal).norm() < 1e-6);
          CHECK((ab.point_a - ba.point_b).norm() < 1e-6);
        }
        CHECK((ab.point_b - ab.point_a - ab.distance * ab.normal).norm() < 1e-9);
      }
    }
  }
}

// Given a box and the hull of its 8 corners (with and without a radius), then distances agree
// whether separated or overlapping (GJK + SAT against GJK + EPA).
TEST(Dispatch, HullOfBoxCornersMatchesBox) {
  oracle::Rng rng(13);
  for (int i = 0; i < 5000; ++i) {
    const Box a = rng.box(1.0);
    const Box b = rng.box(1.0);
    const Capsule c = rng.capsule(1.0);
    const Sphere s = rng.sphere(1.0);
    const ConvexHull ha = hull_of(a);
    const ConvexHull hb = hull_of(b);
    DOUBLES_EQUAL(distance(a, b).distance, distance(ha, hb).distance, 1e-9);
    DOUBLES_EQUAL(distance(a, b).distance, distance(a, hb).distance, 1e-9);
    DOUBLES_EQUAL(distance(c, b).distance, distance(c, hb).distance, 1e-9);
    DOUBLES_EQUAL(distance(s, b).distance, distance(s, hb).distance, 1e-9);
    // a swept hull is the box with rounded edges: outside, core distance minus the radius
    const DistanceResult rs = distance(c, b);
    if (rs.distance > 0.0) {
      DOUBLES_EQUAL(rs.distance - 0.05, distance(c, hull_of(b, 0.05)).distance, 1e-9);
    }
  }
}

TEST_GROUP(NoHeap){};

// Given a batch of queries over every pair type, separated and overlapping, then nothing
// allocates.
TEST(NoHeap, BatchOfQueriesAllocatesNothing) {
  if (!ivpf::test::alloc_counting_available()) {
    UT_PRINT("allocation counting unavailable; skipped");
    return;
  }
  oracle::Rng rng(17);
  std::vector<Shape> shapes;
  for (int i = 0; i < 64; ++i) {
    shapes.push_back(rng.sphere(0.6));
    shapes.push_back(rng.capsule(0.6));
    shapes.push_back(rng.box(0.6));
    shapes.push_back(hull_of(rng.box(0.6), 0.02));
  }
  double sum = 0.0;
  int overlapping = 0;
  ivpf::test::AllocScope scope;
  for (const Shape& a : shapes) {
    for (const Shape& b : shapes) {
      const DistanceResult r = distance(a, b);
      sum += r.distance;
      overlapping += r.distance < 0.0 ? 1 : 0;
    }
  }
  const Capsule c{Vec3::Zero(), Vec3::UnitX(), 0.1};
  const Box b = axis_box(Vec3(0.5, 0, 0), Vec3::Constant(0.3));
  for (int i = 0; i < 100; ++i) {
    sum += distance(c, b).distance + distance(c, c).distance + distance(b, b).distance;
    sum += distance(c, Sphere{Vec3(0, 0.1 * i, 0), 0.1}).distance;
  }
  const auto stats = scope.stats();
  CHECK_EQUAL(0U, stats.allocations);
  CHECK(std::isfinite(sum));
  CHECK(overlapping > 1000);
}

TEST_GROUP(Prevalidated){};

// distance_prevalidated() is distance() without the input checks: for shapes validate() accepts,
// the same result to the bit, for every pair of shape types (overlapping pairs included).
TEST(Prevalidated, SameResultAsTheCheckedEntryPoint) {
  using namespace ivpf::geometry;
  std::uint64_t state = 99;
  const auto u = [&state] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * (2.0 / 9007199254740992.0) - 1.0;
  };
  const auto v3 = [&] { return Vec3(u(), u(), u()); };
  const auto shape = [&](int kind) -> Shape {
    const Vec3 c = 0.3 * v3();
    switch (kind) {
      case 0:
        return Sphere{c, 0.1 * std::abs(u())};
      case 1:
        return Capsule{c, c + 0.3 * v3(), 0.05 * std::abs(u())};
      case 2:
        return Box{c, Eigen::AngleAxisd(3.0 * u(), v3().normalized()).toRotationMatrix(),
                   Vec3(0.01 + 0.1 * std::abs(u()), 0.01 + 0.1 * std::abs(u()), 0.01 + 0.1 * std::abs(u()))};
      default: {
        ConvexHull h;
        h.count = 5;
        for (int k = 0; k < h.count; ++k) {
          h.vertices[static_cast<std::size_t>(k)] = c + 0.1 * v3();
        }
        h.radius = 0.01 * std::abs(u());
        return h;
      }
    }
  };
  for (int t = 0; t < 4000; ++t) {
    const Shape a = shape(t % 4);
    const Shape b = shape((t / 4) % 4);
    CHECK(validate(a) == DistanceStatus::kOk && validate(b) == DistanceStatus::kOk);
    const DistanceResult x = distance(a, b);
    const DistanceResult y = distance_prevalidated(a, b);
    CHECK(x.status == y.status);
    CHECK(x.iterations == y.iterations);
    CHECK(x.distance == y.distance);
    CHECK(x.point_a == y.point_a);
    CHECK(x.point_b == y.point_b);
    CHECK(x.normal == y.normal);
  }
}

TEST_GROUP(TinyGaps){};

// Gaps whose squared norm is subnormal (1e-159 m): the normal must still be a unit vector and the
// distance the exact penetration (minus the radii), on the closed forms and on the general path.
// The first pair is the fuzzer's: a capsule whose end sits 1e-159 m from a point-sized box.
TEST(TinyGaps, NormalStaysUnitWhenTheSquaredGapUnderflows) {
  const double tiny = 1e-159;
  const Capsule cap{Vec3::Zero(), Vec3(2.5078, 0.0015, -1.0225), 0.0608};
  const Box point_box{Vec3(tiny, 0.0, 0.0), Mat3::Identity(), Vec3::Zero()};
  const Sphere point_sphere{Vec3(0.0, tiny, tiny), 0.0};
  const Capsule crossing{Vec3(-tiny, -1.0, tiny), Vec3(-tiny, 1.0, tiny), 0.01};
  const DistanceResult results[] = {distance(cap, point_box),         distance_gjk(cap, point_box),
                                    distance(cap, point_sphere),      distance(cap, crossing),
                                    distance(point_sphere, point_box), distance_gjk(point_sphere, point_box)};
  const double depth[] = {cap.radius, cap.radius, cap.radius, cap.radius + crossing.radius, 0.0, 0.0};
  for (int i = 0; i < 6; ++i) {
    CHECK(results[i].status == DistanceStatus::kOk);
    DOUBLES_EQUAL(1.0, results[i].normal.norm(), 1e-12);
    DOUBLES_EQUAL(-depth[i], results[i].distance, 1e-12);
  }
}
