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

// Both hand models: every link 1..6 carries a body, the names are unique, radii and extents are
// the documented ones.
TEST(Model, BodiesAreComplete) {
  const Model coarse = j2n6s200(HandModel::kCoarse);
  CHECK_EQUAL(8, model.num_bodies);
  CHECK_EQUAL(6, coarse.num_bodies);
  const Model* const models[] = {&model, &coarse};
  for (const Model* m : models) {
    for (int link = 1; link <= kDof; ++link) {
      bool found = false;
      for (int b = 0; b < m->num_bodies; ++b) {
        found = found || m->bodies[static_cast<std::size_t>(b)].link == link;
      }
      CHECK_TRUE(found);
    }
    for (int b = 0; b < m->num_bodies; ++b) {
      const LinkBody& body = m->bodies[static_cast<std::size_t>(b)];
      CHECK_TRUE(find_body(*m, body.name) == &body);
      CHECK_TRUE((body.rotation.transpose() * body.rotation - Mat3::Identity()).isZero(1e-15));
    }
    for (const char* name : {"shoulder", "upper_arm", "forearm"}) {
      DOUBLES_EQUAL(0.045, find_body(*m, name)->radius, 0.0);
    }
    for (const char* name : {"wrist_1", "wrist_2"}) {
      DOUBLES_EQUAL(0.035, find_body(*m, name)->radius, 0.0);
    }
  }
  DOUBLES_EQUAL(0.06, find_body(coarse, "hand")->radius, 0.0);
  const LinkBody* palm = find_body(model, "palm");
  CHECK_TRUE(palm != nullptr && palm->shape == BodyShape::kBox);
  DOUBLES_EQUAL(0.0543, palm->half_extents.x(), 0.0);
  DOUBLES_EQUAL(0.0315, palm->half_extents.y(), 0.0);
  DOUBLES_EQUAL(0.010, find_body(model, "finger_1")->radius, 0.0);
  DOUBLES_EQUAL(0.010, find_body(model, "finger_2")->radius, 0.0);
}

// Given random configurations, each body's end points sit where they claim to in the world:
// arm capsules between DH frame origins, the wrist-2 capsule and the hand ending at the joint-6
// actuator (URDF joint 6 origin), the finger bases at the URDF's, the palm's bottom face on the
// joint-6 actuator and its top face at the finger bases.
TEST(Model, BodiesEndWhereTheyClaim) {
  const Model coarse = j2n6s200(HandModel::kCoarse);
  const KDL::Chain chain = make_urdf_chain();
  KDL::ChainFkSolverPos_recursive fk(chain);
  std::vector<KDL::Frame> urdf(kUrdfSegments);
  RandomConfigs gen(model, 91);
  Data d;
  constexpr double kExact = 1e-12;  // frames of the same DH chain
  constexpr double kUrdf = 1e-4;    // against the URDF chain (its rounding, as in the FK test)
  for (int s = 0; s < 1000; ++s) {
    const JointVector q = gen.next();
    forward_kinematics(model, q, d);
    CHECK_EQUAL(0, fk.JntToCart(to_kdl(q), urdf));
    auto o = [&d](int i) { return d.frames[static_cast<std::size_t>(i)].translation(); };
    const Vec3 joint1_origin = to_eigen(urdf[static_cast<std::size_t>(urdf_joint_origin_segments(1) - 1)].p);
    const Vec3 joint6_origin = to_eigen(urdf[static_cast<std::size_t>(urdf_joint_origin_segments(6) - 1)].p);
    const KDL::Frame& link6 = urdf[static_cast<std::size_t>(urdf_link_segments(6) - 1)];
    const Vec3 z6 = d.frames[6].linear().col(2);

    const LinkBody& shoulder = *find_body(model, "shoulder");
    CHECK_TRUE((world(d, shoulder, shoulder.a) - joint1_origin).norm() < kUrdf);
    CHECK_TRUE((world(d, shoulder, shoulder.a) - Vec3(0, 0, 0.15675)).norm() < kExact);
    CHECK_TRUE((world(d, shoulder, shoulder.b) - o(1)).norm() < kExact);
    const LinkBody& upper = *find_body(model, "upper_arm");
    CHECK_TRUE((world(d, upper, upper.a) - o(1)).norm() < kExact);
    CHECK_TRUE((world(d, upper, upper.b) - o(2)).norm() < kExact);
    const LinkBody& fore = *find_body(model, "forearm");
    CHECK_TRUE((world(d, fore, fore.a) - o(2)).norm() < kExact);
    CHECK_TRUE((world(d, fore, fore.b) - o(4)).norm() < kExact);
    const LinkBody& w1 = *find_body(model, "wrist_1");
    CHECK_TRUE((world(d, w1, w1.a) - o(4)).norm() < kExact);
    CHECK_TRUE((world(d, w1, w1.b) - o(5)).norm() < kExact);
    const LinkBody& w2 = *find_body(model, "wrist_2");
    CHECK_TRUE((world(d, w2, w2.a) - o(5)).norm() < kExact);
    CHECK_TRUE((world(d, w2, w2.b) - joint6_origin).norm() < kUrdf);

    const LinkBody& palm = *find_body(model, "palm");
    const Vec3 palm_bottom = world(d, palm, palm.a - palm.half_extents.z() * Vec3::UnitZ());
    const Vec3 palm_top = world(d, palm, palm.a + palm.half_extents.z() * Vec3::UnitZ());
    CHECK_TRUE((palm_bottom - joint6_origin).norm() < kUrdf);
    for (int f = 1; f <= 2; ++f) {
      const LinkBody& finger = *find_body(model, f == 1 ? "finger_1" : "finger_2");
      const Vec3 urdf_base = to_eigen(link6 * KDL::Vector(urdf_finger_base_in_link6(f).x(),
                                                          urdf_finger_base_in_link6(f).y(),
                                                          urdf_finger_base_in_link6(f).z()));
      CHECK_TRUE((world(d, finger, finger.a) - urdf_base).norm() < kUrdf);
      // The finger bases lie on the palm's top face (to 0.5 mm), inside its width.
      DOUBLES_EQUAL(0.0, (world(d, finger, finger.a) - palm_top).dot(z6), 5e-4);
      CHECK_TRUE(std::abs(finger.a.x()) < palm.half_extents.x());
      // The fingertips reach past the tool point towards the approach direction.
      CHECK_TRUE(finger.b.z() > 0.0);
    }

    forward_kinematics(coarse, q, d);
    const LinkBody& hand = *find_body(coarse, "hand");
    CHECK_TRUE((world(d, hand, hand.a) - joint6_origin).norm() < kUrdf);
    CHECK_TRUE((world(d, hand, hand.b) - (o(6) + 0.04 * z6)).norm() < kExact);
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
