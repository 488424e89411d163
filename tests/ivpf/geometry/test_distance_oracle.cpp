// 100,000 seeded random pairs per shape pair against the independent closed-form oracles
// (oracles.hpp) at 1e-9 m, and against FCL 0.7 (reported; FCL's GJK paths are less accurate).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "fcl_oracle.hpp"
#include "ivpf/geometry/distance.hpp"
#include "oracles.hpp"
#include "surface.hpp"

#include <CppUTest/TestHarness.h>

using namespace ivpf::geometry;

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr int kPairs = 4000;
#else
constexpr int kPairs = 100000;
#endif
constexpr double kTol = 1e-9;
constexpr double kFclAgree = 1e-6;

struct Stats {
  const char* name;
  int pairs = 0;
  int checked = 0;  // pairs checked against the independent oracle
  double max_err = 0.0;
  double max_witness = 0.0;
  double max_fcl_indep = 0.0;
  double max_fcl_ccd = -1.0;
  int fcl_indep_off = 0;  // |ours - FCL| > 1e-6 on a separated pair
  int fcl_ccd_off = 0;
  int fcl_off_where_oracle_agrees_with_us = 0;

  void print() const {
    std::printf(
        "\n  %-15s pairs %d, oracle-checked %d: max |err| %.2e m, max witness err %.2e m;"
        "\n  %-15s FCL GST_INDEP max |diff| %.2e (%d > 1e-6)",
        name, pairs, checked, max_err, max_witness, "", max_fcl_indep, fcl_indep_off);
    if (max_fcl_ccd >= 0.0) {
      std::printf(", GST_LIBCCD max |diff| %.2e (%d > 1e-6)", max_fcl_ccd, fcl_ccd_off);
    }
    std::printf("; FCL off where the oracle agrees with us: %d\n", fcl_off_where_oracle_agrees_with_us);
  }
};

double witness_error(const DistanceResult& r, double sa, double sb) {
  return std::max({std::fabs(sa), std::fabs(sb),
                   std::fabs((r.point_b - r.point_a).norm() - std::fabs(r.distance))});
}

template <class A, class B, class Gen, class Oracle>
Stats run_pairs(const char* name, std::uint64_t seed, Gen gen, Oracle exact, bool oracle_on_overlap,
          bool with_ccd) {
  Stats st;
  st.name = name;
  oracle::Rng rng(seed);
  for (int i = 0; i < kPairs; ++i) {
    A a;
    B b;
    gen(rng, a, b);
    const DistanceResult r = distance(a, b);
    CHECK_EQUAL(static_cast<int>(DistanceStatus::kOk), static_cast<int>(r.status));
    ++st.pairs;
    const double o = exact(a, b);
    const bool separated = o > 0.0;
    if (separated || oracle_on_overlap) {
      const double err = std::fabs(r.distance - o);
      st.max_err = std::max(st.max_err, err);
      ++st.checked;
      if (err > kTol) {
        std::printf("\n  %s pair %d: ours %.17g oracle %.17g\n", name, i, r.distance, o);
      }
      CHECK(err <= kTol);
    }
    const double we = witness_error(r, surface::signed_to(r.point_a, a), surface::signed_to(r.point_b, b));
    st.max_witness = std::max(st.max_witness, we);
    CHECK(we <= kTol);
    CHECK(std::fabs(r.normal.norm() - 1.0) <= 1e-12);
    if (separated) {
      const double fi = fcl_oracle::distance(a, b, fcl::GST_INDEP);
      const double di = std::fabs(fi - r.distance);
      st.max_fcl_indep = std::max(st.max_fcl_indep, di);
      if (di > kFclAgree) {
        ++st.fcl_indep_off;
        st.fcl_off_where_oracle_agrees_with_us += std::fabs(o - r.distance) <= kTol ? 1 : 0;
      }
      if (with_ccd) {
        const double fc = fcl_oracle::distance(a, b, fcl::GST_LIBCCD, 1e-9);
        const double dc = std::fabs(fc - r.distance);
        st.max_fcl_ccd = std::max(st.max_fcl_ccd, dc);
        st.fcl_ccd_off += dc > kFclAgree ? 1 : 0;
      }
    }
  }
  st.print();
  return st;
}

// Scenes: shapes in a 2 m cube, so that roughly 70-90 % of the pairs are separated.
constexpr double kHalf = 1.0;

}  // namespace

TEST_GROUP(Oracle){};

TEST(Oracle, SphereSphere) {
  const Stats s = run_pairs<Sphere, Sphere>(
      "sphere-sphere", 101, [](oracle::Rng& g, Sphere& a, Sphere& b) { a = g.sphere(kHalf); b = g.sphere(kHalf); },
      [](const Sphere& a, const Sphere& b) { return (a.center - b.center).norm() - a.radius - b.radius; },
      true, false);
  CHECK(s.max_fcl_indep <= kTol);
}

TEST(Oracle, CapsuleSphere) {
  const Stats s = run_pairs<Capsule, Sphere>(
      "capsule-sphere", 102,
      [](oracle::Rng& g, Capsule& a, Sphere& b) { a = g.capsule(kHalf); b = g.sphere(kHalf); },
      [](const Capsule& a, const Sphere& b) {
        return oracle::point_segment(b.center, a.a, a.b) - a.radius - b.radius;
      },
      true, false);
  CHECK(s.max_fcl_indep <= kTol);
}

TEST(Oracle, CapsuleCapsule) {
  const Stats s = run_pairs<Capsule, Capsule>(
      "capsule-capsule", 103,
      [](oracle::Rng& g, Capsule& a, Capsule& b) {
        a = g.capsule(kHalf);
        b = g.capsule(kHalf);
        if (g.uniform(0.0, 1.0) < 0.1) {  // 10 % exactly parallel
          const Vec3 c = 0.5 * (b.a + b.b);
          const Vec3 d = (a.b - a.a) * g.uniform(-1.5, 1.5);
          b.a = c - 0.5 * d;
          b.b = c + 0.5 * d;
        }
      },
      [](const Capsule& a, const Capsule& b) {
        return oracle::segment_segment(a.a, a.b, b.a, b.b) - a.radius - b.radius;
      },
      true, false);
  CHECK(s.fcl_indep_off == s.fcl_off_where_oracle_agrees_with_us);
}

TEST(Oracle, CapsuleBox) {
  const Stats s = run_pairs<Capsule, Box>(
      "capsule-box", 104, [](oracle::Rng& g, Capsule& a, Box& b) { a = g.capsule(kHalf); b = g.box(kHalf); },
      [](const Capsule& a, const Box& b) {
        const double core = oracle::segment_box(a.a, a.b, b);
        return core > 0.0 ? core - a.radius : -1.0;  // core overlap: no independent oracle here
      },
      false, true);
  CHECK(s.fcl_indep_off == s.fcl_off_where_oracle_agrees_with_us);
}

TEST(Oracle, SphereBox) {
  const Stats s = run_pairs<Sphere, Box>(
      "sphere-box", 105, [](oracle::Rng& g, Sphere& a, Box& b) { a = g.sphere(kHalf); b = g.box(kHalf); },
      [](const Sphere& a, const Box& b) { return oracle::point_box_signed(a.center, b) - a.radius; },
      true, false);
  CHECK(s.fcl_indep_off == s.fcl_off_where_oracle_agrees_with_us);
}

TEST(Oracle, BoxBox) {
  const Stats s = run_pairs<Box, Box>(
      "box-box", 106,
      [](oracle::Rng& g, Box& a, Box& b) {
        a = g.box(kHalf * 1.5);
        b = g.box(kHalf * 1.5);
        if (g.uniform(0.0, 1.0) < 0.1) {  // 10 % face-parallel
          b.rotation = a.rotation;
        }
      },
      [](const Box& a, const Box& b) { return oracle::box_box(a, b); }, false, true);
  CHECK(s.fcl_indep_off == s.fcl_off_where_oracle_agrees_with_us);
}

// Given a capsule whose core overlaps a box (no closed-form oracle), when b is moved by the
// reported translation -distance * normal, then the pair touches; a little further and it is
// separated (the translation is feasible; its minimality is checked against EPA on hulls in
// test_distance and in the penetration suite).
TEST(Oracle, CapsuleBoxCoreOverlapTranslationSeparates) {
  oracle::Rng rng(107);
  int n = 0;
  for (int i = 0; i < kPairs / 5; ++i) {
    const Capsule a = rng.capsule(0.3);
    Box b = rng.box(0.3);
    if (oracle::segment_box(a.a, a.b, b) > 0.0) {
      continue;
    }
    ++n;
    const DistanceResult r = distance(a, b);
    CHECK(r.distance <= -a.radius + 1e-12);
    b.center += -r.distance * r.normal;
    DOUBLES_EQUAL(0.0, oracle::segment_box(a.a, a.b, b) - a.radius, 1e-9);
  }
  std::printf("\n  capsule-box core-overlap pairs checked: %d\n", n);
  CHECK(n > kPairs / 50);  // about 45 % of the draws overlap; kPairs is scaled down under ASan
}
