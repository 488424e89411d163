// Penetration depth: our fixed-array EPA and libccd's MPR (ccdMPRPenetration) measured against the
// exact depth of overlapping sphere/capsule pairs, which the engine itself computes in closed form.
// GJK + EPA/MPR are forced on the full (radius-included) support mappings of the shapes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "alloc_counter.hpp"
#include "ivpf/geometry/detail/closed_forms.hpp"
#include "ivpf/geometry/detail/epa.hpp"
#include "ivpf/geometry/detail/gjk.hpp"
#include "ivpf/geometry/detail/mpr.hpp"
#include "ivpf/geometry/detail/support.hpp"
#include "ivpf/geometry/distance.hpp"
#include "oracles.hpp"

#include <CppUTest/TestHarness.h>

using namespace ivpf::geometry;
using detail::PointCore;
using detail::SegmentCore;
using detail::Swept;

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr int kPairs = 1000;
#else
constexpr int kPairs = 20000;
#endif

struct Distribution {
  std::vector<double> e;
  int failures = 0;
  double quantile(double q) {
    if (e.empty()) {
      return NAN;
    }
    std::sort(e.begin(), e.end());
    const auto i = static_cast<std::size_t>(q * static_cast<double>(e.size() - 1));
    return e[i];
  }
  void print(const char* what) {
    std::printf("  %-34s n %zu  median %.2e  p90 %.2e  p99 %.2e  max %.2e m  (failed %d)\n", what,
                e.size(), quantile(0.5), quantile(0.9), quantile(0.99), quantile(1.0), failures);
  }
};

struct Measured {
  Distribution epa;
  Distribution mpr;
  Distribution engine;
  Distribution epa_normal;  // |n - n_exact|
  Distribution mpr_normal;
};

template <class A, class B>
void measure(const A& sa, const B& sb, double exact_depth, const Vec3& exact_normal,
             double engine_distance, Measured& m) {
  const detail::GjkResult g = detail::gjk(sa, sb);
  if (!g.overlap) {
    ++m.epa.failures;
    ++m.mpr.failures;
    return;
  }
  detail::EpaSettings es;
  es.tolerance = 1e-9;
  const detail::Penetration pe = detail::epa(sa, sb, g.simplex, es);
  if (pe.ok) {
    m.epa.e.push_back(std::fabs(pe.depth - exact_depth));
    m.epa_normal.e.push_back((pe.normal - exact_normal).norm());
  } else {
    ++m.epa.failures;
  }
  const detail::Penetration pm = detail::mpr_penetration(sa, sb, 100, 1e-10);
  if (pm.ok) {
    m.mpr.e.push_back(std::fabs(pm.depth - exact_depth));
    m.mpr_normal.e.push_back((pm.normal - exact_normal).norm());
  } else {
    ++m.mpr.failures;
  }
  m.engine.e.push_back(std::fabs(-engine_distance - exact_depth));
}

}  // namespace

TEST_GROUP(Penetration){};

// Given overlapping capsule (r 0.1, half-length 0.2) / sphere (r 0.15) pairs, the configuration of
// the reference measurement, when depth is computed by GJK+EPA and by MPR on the swept supports,
// then the errors against the exact depth r_a + r_b - |core distance| are reported; EPA must stay
// within 1e-6 m at the median, 1e-7 m at p99 and 2 mm at worst (curved shapes converge slowly and
// hit the 128-vertex cap; the engine never runs EPA on them), and the engine's closed form is exact.
TEST(Penetration, CapsuleSphereDepthErrorDistribution) {
  oracle::Rng rng(201);
  Measured m;
  for (int i = 0; i < kPairs; ++i) {
    const Vec3 c = rng.point(0.05);
    const Vec3 d = rng.quaternion() * Vec3::UnitX() * 0.2;
    const Capsule cap{c - d, c + d, 0.1};
    const Sphere sph{rng.point(0.3), 0.15};
    const Vec3 q = detail::closest_on_segment(cap.a, cap.b, sph.center);
    const double core = (sph.center - q).norm();
    if (core >= 0.25 || core < 1e-6) {
      continue;
    }
    const Swept<SegmentCore> sa{{cap.a, cap.b}, cap.radius};
    const Swept<PointCore> sb{{sph.center}, sph.radius};
    measure(sa, sb, 0.25 - core, (sph.center - q) / core, distance(cap, sph).distance, m);
  }
  std::printf("\n capsule-sphere overlap (exact depth known):\n");
  m.engine.print("engine (closed form)");
  m.epa.print("GJK + EPA (ours, fixed arrays)");
  m.mpr.print("libccd MPR (ccdMPRPenetration)");
  m.epa_normal.print("EPA   |normal error|");
  m.mpr_normal.print("MPR   |normal error|");
  CHECK(m.engine.quantile(1.0) <= 1e-12);
  CHECK(m.epa.failures == 0);
  CHECK(m.epa.quantile(0.5) <= 1e-6);
  CHECK(m.epa.quantile(0.99) <= 1e-7);
  CHECK(m.epa.quantile(1.0) <= 2e-3);  // smooth shapes: the 128-vertex cap bounds the worst case
  CHECK(m.epa.quantile(0.5) < m.mpr.quantile(0.5));
}

TEST(Penetration, CapsuleCapsuleDepthErrorDistribution) {
  oracle::Rng rng(202);
  Measured m;
  for (int i = 0; i < kPairs; ++i) {
    const Capsule a = rng.capsule(0.15);
    const Capsule b = rng.capsule(0.15);
    Vec3 p;
    Vec3 q;
    detail::closest_segment_segment(a.a, a.b, b.a, b.b, p, q);
    const double core = (q - p).norm();
    if (core >= a.radius + b.radius || core < 1e-6) {
      continue;
    }
    const Swept<SegmentCore> sa{{a.a, a.b}, a.radius};
    const Swept<SegmentCore> sb{{b.a, b.b}, b.radius};
    measure(sa, sb, a.radius + b.radius - core, (q - p) / core, distance(a, b).distance, m);
  }
  std::printf("\n capsule-capsule overlap (exact depth known):\n");
  m.engine.print("engine (closed form)");
  m.epa.print("GJK + EPA (ours, fixed arrays)");
  m.mpr.print("libccd MPR (ccdMPRPenetration)");
  m.epa_normal.print("EPA   |normal error|");
  m.mpr_normal.print("MPR   |normal error|");
  CHECK(m.engine.quantile(1.0) <= 1e-12);
  CHECK(m.epa.failures == 0);
  CHECK(m.epa.quantile(0.5) <= 1e-6);
  CHECK(m.epa.quantile(0.99) <= 1e-7);
  CHECK(m.epa.quantile(1.0) <= 2e-3);  // smooth shapes: the 128-vertex cap bounds the worst case
}

// Given overlapping boxes (polytopes: EPA and SAT are both exact), then EPA on the corner hulls
// matches the engine's SAT depth; MPR's depth along the centre ray is reported for comparison.
TEST(Penetration, BoxBoxEpaMatchesSatMprReported) {
  oracle::Rng rng(203);
  Distribution epa;
  Distribution mpr;
  for (int i = 0; i < kPairs / 4; ++i) {
    const Box a = rng.box(0.3);
    const Box b = rng.box(0.3);
    const DistanceResult r = distance(a, b);
    if (!(r.distance < 0.0)) {
      continue;
    }
    ConvexHull ha;
    ConvexHull hb;
    const auto ca = oracle::corners(a);
    const auto cb = oracle::corners(b);
    for (std::size_t k = 0; k < 8; ++k) {
      ha.vertices[k] = ca[k];
      hb.vertices[k] = cb[k];
    }
    ha.count = hb.count = 8;
    epa.e.push_back(std::fabs(distance(ha, hb).distance - r.distance));
    const detail::Penetration pm = detail::mpr_penetration(detail::core_of(a), detail::core_of(b));
    if (pm.ok) {
      mpr.e.push_back(std::fabs(pm.depth + r.distance));
    } else {
      ++mpr.failures;
    }
  }
  std::printf("\n box-box overlap (exact: SAT over the 15 axes):\n");
  epa.print("GJK + EPA on 8-vertex hulls");
  mpr.print("libccd MPR");
  CHECK(epa.quantile(1.0) <= 1e-9);
}

TEST(Penetration, EpaAndMprAllocateNothing) {
  if (!ivpf::test::alloc_counting_available()) {
    UT_PRINT("allocation counting unavailable; skipped");
    return;
  }
  const Swept<SegmentCore> sa{{Vec3(-0.2, 0, 0), Vec3(0.2, 0, 0)}, 0.1};
  const Swept<PointCore> sb{{Vec3(0.1, 0.15, 0.02)}, 0.15};
  double sum = 0.0;
  ivpf::test::AllocScope scope;
  for (int i = 0; i < 100; ++i) {
    const detail::GjkResult g = detail::gjk(sa, sb);
    sum += detail::epa(sa, sb, g.simplex).depth;
    sum += detail::mpr_penetration(sa, sb).depth;
  }
  CHECK_EQUAL(0U, scope.stats().allocations);
  CHECK(sum > 0.0);
}
