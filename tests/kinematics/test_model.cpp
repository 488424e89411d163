// Model sanity: the DH table, limits and link bodies against the reference, and the bodies'
// end points against the frames they claim, at random configurations.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <vector>

#include <kdl/chainfksolverpos_recursive.hpp>

#include "kinematics/forward_kinematics.hpp"
#include "random_config.hpp"
#include "urdf_chain.hpp"

#include <CppUTest/TestHarness.h>

using namespace kinematics;
using namespace kinematics::test;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double deg(double d) { return d * kPi / 180.0; }

const LinkBody* find_body(const Model& m, const char* name) {
  for (int b = 0; b < m.num_bodies; ++b) {
    if (std::strcmp(m.bodies[static_cast<std::size_t>(b)].name, name) == 0) {
      return &m.bodies[static_cast<std::size_t>(b)];
    }
  }
  return nullptr;
}

Vec3 world(const Data& d, const LinkBody& body, const Vec3& local) {
  return d.frames[static_cast<std::size_t>(body.link)] * local;
}

}  // namespace

TEST_GROUP(Model) {
  Model model = j2n6s200();
};

// The DH table is the reference's (docs/kinematics.md), derived lengths to their 6 printed digits.
TEST(Model, DhTableIsTheReference) {
  struct Row {
    double alpha, a, d, sign, offset;
  };
  const Row ref[kDof] = {
      {kPi / 2, 0.0, 0.2755, -1, 0.0},          {kPi, 0.41, 0.0, 1, -kPi / 2},
      {kPi / 2, 0.0, -0.0098, 1, kPi / 2},      {kPi / 3, 0.0, -0.250082, 1, 0.0},
      {kPi / 3, 0.0, -0.085563, 1, -kPi},       {kPi, 0.0, -0.202782, 1, kPi / 2},
  };
  for (int i = 0; i < kDof; ++i) {
    const DhRow& row = model.dh[static_cast<std::size_t>(i)];
    DOUBLES_EQUAL(ref[i].alpha, row.alpha, 1e-15);
    DOUBLES_EQUAL(ref[i].a, row.a, 1e-15);
    DOUBLES_EQUAL(ref[i].d, row.d, 5e-7);
    DOUBLES_EQUAL(ref[i].sign, row.theta_sign, 0.0);
    DOUBLES_EQUAL(ref[i].offset, row.theta_offset, 1e-15);
  }
  CHECK_TRUE(model.tool.isApprox(Iso3::Identity(), 0.0));
}

TEST(Model, LimitsAreTheReference) {
  const bool continuous[kDof] = {true, false, false, true, true, true};
  const double speed_deg[kDof] = {36, 36, 36, 48, 48, 48};
  for (int i = 0; i < kDof; ++i) {
    const JointLimit& lim = model.limits[static_cast<std::size_t>(i)];
    CHECK_EQUAL(continuous[i], lim.continuous);
    DOUBLES_EQUAL(deg(speed_deg[i]), lim.max_speed, 1e-15);
  }
  DOUBLES_EQUAL(deg(47), model.limits[1].lower, 1e-15);
  DOUBLES_EQUAL(deg(313), model.limits[1].upper, 1e-15);
  DOUBLES_EQUAL(deg(19), model.limits[2].lower, 1e-15);
  DOUBLES_EQUAL(deg(341), model.limits[2].upper, 1e-15);
}

// Given configurations at and around the limits, within_limits says which are inside.
TEST(Model, WithinLimits) {
  JointVector q;
  q << 0.0, kPi, kPi, 0.0, 0.0, 0.0;
  CHECK_TRUE(within_limits(model, q));
  q[1] = deg(47);
  CHECK_TRUE(within_limits(model, q));
  q[1] = deg(46.999);
  CHECK_FALSE(within_limits(model, q));
  q[1] = deg(313.001);
  CHECK_FALSE(within_limits(model, q));
  q[1] = deg(48);
  CHECK_TRUE(within_limits(model, q, deg(0.5)));
  CHECK_FALSE(within_limits(model, q, deg(2)));
  q[1] = kPi;
  q[2] = deg(18.9);
  CHECK_FALSE(within_limits(model, q));
  q[2] = deg(341.1);
  CHECK_FALSE(within_limits(model, q));
  q[2] = kPi;
  // Continuous joints have no position limit, but must be finite.
  q[0] = 100.0;
  q[3] = -100.0;
  q[4] = 50.0;
  q[5] = -7.0;
  CHECK_TRUE(within_limits(model, q));
  for (int i = 0; i < kDof; ++i) {
    JointVector bad = q;
    bad[i] = std::numeric_limits<double>::quiet_NaN();
    CHECK_FALSE(within_limits(model, bad));
    bad[i] = std::numeric_limits<double>::infinity();
    CHECK_FALSE(within_limits(model, bad));
  }
  RandomConfigs gen(model, 81);
  for (int s = 0; s < 1000; ++s) {
    CHECK_TRUE(within_limits(model, gen.next()));
  }
}

// Both hand models and both finger models: every link 0..6 carries a body, the names are unique,
// the box axes orthonormal; the base is the only link-0 body; the finger models differ in the
// finger bodies only, and the coarse hand only in the link-6 bodies.
TEST(Model, BodiesAreComplete) {
  const Model coarse = j2n6s200(HandModel::kCoarse);
  const Model closed = j2n6s200(HandModel::kFine, Fingers::kClosed);
  CHECK_EQUAL(9, model.num_bodies);
  CHECK_EQUAL(9, closed.num_bodies);
  CHECK_EQUAL(7, coarse.num_bodies);
  const Model* const models[] = {&model, &coarse, &closed};
  for (const Model* m : models) {
    for (int link = 0; link <= kDof; ++link) {
      int found = 0;
      for (int b = 0; b < m->num_bodies; ++b) found += m->bodies[static_cast<std::size_t>(b)].link == link ? 1 : 0;
      CHECK_TRUE(found >= 1);
      if (link < kDof) CHECK_EQUAL(1, found);
    }
    STRCMP_EQUAL("base", m->bodies[0].name);
    for (int b = 0; b < m->num_bodies; ++b) {
      const LinkBody& body = m->bodies[static_cast<std::size_t>(b)];
      CHECK_TRUE(find_body(*m, body.name) == &body);
      CHECK_TRUE((body.rotation.transpose() * body.rotation - Mat3::Identity()).isZero(1e-8));
    }
  }
  for (int b = 0; b < model.num_bodies; ++b) {
    const LinkBody& travel = model.bodies[static_cast<std::size_t>(b)];
    const LinkBody& shut = closed.bodies[static_cast<std::size_t>(b)];
    const bool finger = std::strncmp(travel.name, "finger_", 7) == 0;
    CHECK_EQUAL(!finger, (travel.a - shut.a).norm() == 0.0 && (travel.half_extents - shut.half_extents).norm() == 0.0);
    if (travel.link < kDof) {
      const LinkBody& c = coarse.bodies[static_cast<std::size_t>(b)];
      STRCMP_EQUAL(travel.name, c.name);
      CHECK_TRUE((travel.a - c.a).norm() == 0.0);
    }
  }
}

// The base box stands on the base's foot (2.1 mm below it, the fit's margin) and reaches above the
// top of the base, where the URDF's joint 1 sits; the shoulder capsule starts within 1 mm of it.
TEST(Model, BaseAndShoulderMeetAtJointOne) {
  const KDL::Chain chain = make_urdf_chain();
  KDL::ChainFkSolverPos_recursive fk(chain);
  std::vector<KDL::Frame> urdf(kUrdfSegments);
  RandomConfigs gen(model, 91);
  Data d;
  const LinkBody& base = *find_body(model, "base");
  const LinkBody& shoulder = *find_body(model, "shoulder");
  DOUBLES_EQUAL(-0.0021, base.a.z() - base.half_extents.z(), 1e-12);
  for (int s = 0; s < 200; ++s) {
    const JointVector q = gen.next();
    forward_kinematics(model, q, d);
    CHECK_EQUAL(0, fk.JntToCart(to_kdl(q), urdf));
    const Vec3 joint1_origin = to_eigen(urdf[static_cast<std::size_t>(urdf_joint_origin_segments(1) - 1)].p);
    CHECK_TRUE(world(d, base, base.a).z() + base.half_extents.z() > joint1_origin.z());
    CHECK_TRUE((world(d, shoulder, shoulder.a) - joint1_origin).norm() < 1e-3);
  }
}

namespace {

// The forward kinematics as it was first written (each A_i as a 4x4 of Rz Tz Tx Rx, sin and cos of
// alpha every call, one Eigen transform product per frame): the reference of the structured one.
void reference_fk(const Model& model, const JointVector& q, std::array<Iso3, kNumFrames>& frames) {
  frames[0] = Iso3::Identity();
  for (int i = 0; i < kDof; ++i) {
    const DhRow& row = model.dh[static_cast<std::size_t>(i)];
    const double theta = row.theta_sign * q[i] + row.theta_offset;
    const double ct = std::cos(theta);
    const double st = std::sin(theta);
    const double ca = std::cos(row.alpha);
    const double sa = std::sin(row.alpha);
    Iso3 a_i;
    a_i.matrix() << ct, -st * ca, st * sa, row.a * ct,  //
        st, ct * ca, -ct * sa, row.a * st,              //
        0.0, sa, ca, row.d,                             //
        0.0, 0.0, 0.0, 1.0;
    frames[static_cast<std::size_t>(i + 1)] = frames[static_cast<std::size_t>(i)] * a_i;
  }
  frames[kToolFrame] = frames[kDof] * model.tool;
}

}  // namespace

// The DH-structured FK (precomputed alpha, the zero of A_i skipped) forms the same sums in the same
// order as the product it replaced: equal to 1e-15 (measured 3e-16: rounding), far inside the
// 1e-12 the KDL oracle suites allow. Also when the model changes between
// calls (the cached sin/cos of alpha must follow).
TEST(Model, StructuredFkEqualsTheProductOfTheDhMatrices) {
  Model m = j2n6s200();
  RandomConfigs gen(m, 77);
  Data d;
  std::array<Iso3, kNumFrames> ref;
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    if (k == 1000) m.dh[3].alpha += 0.01;  // another model: the cache must notice
    const JointVector q = gen.next();
    forward_kinematics(m, q, d);
    reference_fk(m, q, ref);
    for (int f = 0; f < kNumFrames; ++f) {
      const double e = (d.frames[static_cast<std::size_t>(f)].matrix() - ref[static_cast<std::size_t>(f)].matrix())
                           .cwiseAbs()
                           .maxCoeff();
      worst = std::max(worst, e);
    }
  }
  std::printf("\n  structured FK vs the DH product: max |difference| %.2e", worst);
  CHECK(worst <= 1e-15);
}
