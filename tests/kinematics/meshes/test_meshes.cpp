// Kinova's J2N6S200 meshes against the collision bodies: the binary STL reader on bad input, the
// URDF chain (kinova_description) against kinematics' forward kinematics, and the enclosure of the
// fitted bodies (kinematics/meshes/src/fitted_bodies.cpp) at random configurations.
// The meshes are read from IVPF_MESHES_DIR (../shared/meshes/j2n6s200 beside the project); where
// that folder is absent the mesh tests print a loud SKIPPED line and ctest reports them skipped.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/meshes/fitted_bodies.hpp"
#include "kinematics/meshes/report.hpp"
#include "kinematics/meshes/stl.hpp"
#include "kinematics/meshes/urdf.hpp"

#include <CppUTest/TestHarness.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

using namespace kinematics;
using namespace kinematics::meshes;

namespace {

// A binary STL in memory: header text, count as written, the triangles' vertices.
std::vector<std::byte> stl_bytes(const char* header, std::uint32_t count, const std::vector<float>& vertex_floats,
                                 std::size_t triangles_written) {
  std::vector<std::byte> b(84 + 50 * triangles_written, std::byte{0});
  std::memcpy(b.data(), header, std::min<std::size_t>(std::strlen(header), 80));
  for (int i = 0; i < 4; ++i) b[80 + static_cast<std::size_t>(i)] = static_cast<std::byte>((count >> (8 * i)) & 0xFFU);
  for (std::size_t t = 0; t < triangles_written; ++t) {
    for (std::size_t k = 0; k < 9; ++k) {
      const float f = vertex_floats[(9 * t + k) % vertex_floats.size()];
      std::memcpy(b.data() + 84 + 50 * t + 12 + 4 * k, &f, 4);  // little-endian host (x86, aarch64)
    }
  }
  return b;
}

const std::vector<float> kUnitTriangle = {0.f, 0.f, 0.f, 0.1f, 0.f, 0.f, 0.f, 0.1f, 0.f};

std::string error_of(const hal::Result<Mesh>& r) { return r.ok() ? std::string("(accepted)") : r.message(); }

bool meshes_present() {
  static const bool present = std::filesystem::exists(std::string(IVPF_MESHES_DIR) + "/base.STL");
  static bool told = false;
  if (!present && !told) {
    told = true;
    std::printf(
        "\n**********************************************************************\n"
        "*** SKIPPED: Kinova's meshes are absent: %s\n"
        "*** (the enclosure and placement tests need ../shared/meshes/j2n6s200;\n"
        "***  configure with -DIVPF_MESHES_DIR=... where they live elsewhere)\n"
        "**********************************************************************\n",
        IVPF_MESHES_DIR);
  }
  return present;
}

// Read once per process and kept (outside CppUTest's leak accounting: the cache outlives a test).
const ArmMeshes& arm() {
  static const ArmMeshes* meshes = nullptr;
  if (meshes == nullptr) {
    MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads();
    hal::Result<ArmMeshes> r = load_arm_meshes(IVPF_MESHES_DIR);
    const std::string why = r.ok() ? std::string() : r.message();
    if (r.ok()) meshes = new ArmMeshes(std::move(r).value());
    MemoryLeakWarningPlugin::restoreNewDeleteOverloads();
    if (meshes == nullptr) FAIL(why.c_str());
  }
  return *meshes;
}

JointVector random_q(const Model& m, std::mt19937_64& rng) {
  JointVector q;
  for (int i = 0; i < kDof; ++i) {
    const JointLimit& l = m.limits[static_cast<std::size_t>(i)];
    const double lo = l.continuous ? -2.0 * std::numbers::pi : l.lower;
    const double hi = l.continuous ? 2.0 * std::numbers::pi : l.upper;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

}  // namespace

TEST_GROUP(StlReader){};

TEST(StlReader, GivenAWellFormedFileThenItsTrianglesAreRead) {
  const auto bytes = stl_bytes("solid but binary", 2, {0.f, 0.f, 0.f, 0.1f, 0.f, 0.f, 0.f, 0.1f, 0.f, 1.f, 1.f, 1.f, 1.f, 1.1f, 1.f, 1.f, 1.f, 1.1f}, 2);
  hal::Result<Mesh> r = parse_stl(bytes, "two.stl");
  CHECK_TEXT(r.ok(), error_of(r).c_str());
  CHECK_EQUAL(2U, r.value().triangles.size());
  DOUBLES_EQUAL(0.1, r.value().triangles[0].v[1].x(), 1e-7);
  DOUBLES_EQUAL(1.1, r.value().triangles[1].v[2].z(), 1e-6);
}

TEST(StlReader, GivenFewerBytesThanTheHeaderThenTruncated) {
  const std::vector<std::byte> bytes(50, std::byte{0});
  STRCMP_EQUAL("short.stl: truncated binary STL: 50 bytes, fewer than the 84 of header and triangle count",
               error_of(parse_stl(bytes, "short.stl")).c_str());
  STRCMP_EQUAL("empty.stl: truncated binary STL: 0 bytes, fewer than the 84 of header and triangle count",
               error_of(parse_stl({}, "empty.stl")).c_str());
}

TEST(StlReader, GivenACountThatDisagreesWithTheSizeThenMismatch) {
  const auto cut = stl_bytes("x", 3, kUnitTriangle, 2);
  STRCMP_EQUAL("cut.stl: binary STL size mismatch: the header announces 3 triangles (234 bytes), the file has 184 bytes (truncated)",
               error_of(parse_stl(cut, "cut.stl")).c_str());
  const auto extra = stl_bytes("x", 1, kUnitTriangle, 2);
  STRCMP_EQUAL("extra.stl: binary STL size mismatch: the header announces 1 triangles (134 bytes), the file has 184 bytes (trailing bytes)",
               error_of(parse_stl(extra, "extra.stl")).c_str());
  // A count near 2^32 must not wrap around in the size computation.
  const auto huge = stl_bytes("x", 0xFFFFFFFFU, kUnitTriangle, 1);
  CHECK(error_of(parse_stl(huge, "huge.stl")).find("4294967295 triangles (214748364834 bytes)") != std::string::npos);
}

TEST(StlReader, GivenAsciiStlThenTheReasonSaysSo) {
  const std::string text = "solid cube\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid cube\n";
  std::vector<std::byte> bytes(text.size());
  std::memcpy(bytes.data(), text.data(), text.size());
  const std::string e = error_of(parse_stl(bytes, "cube.stl"));
  CHECK_TEXT(e.find("ASCII STL is not supported") != std::string::npos, e.c_str());
}

TEST(StlReader, GivenNoTrianglesThenRefused) {
  STRCMP_EQUAL("none.stl: binary STL has no triangles", error_of(parse_stl(stl_bytes("x", 0, kUnitTriangle, 0), "none.stl")).c_str());
}

TEST(StlReader, GivenNaNInfinityOrMillimetresThenTheVertexIsNamed) {
  std::vector<float> v = kUnitTriangle;
  v[4] = std::nanf("");
  STRCMP_EQUAL("nan.stl: triangle 0 vertex 1: coordinate is not finite (NaN or infinity)",
               error_of(parse_stl(stl_bytes("x", 1, v, 1), "nan.stl")).c_str());
  v = kUnitTriangle;
  v[8] = std::numeric_limits<float>::infinity();
  STRCMP_EQUAL("inf.stl: triangle 0 vertex 2: coordinate is not finite (NaN or infinity)",
               error_of(parse_stl(stl_bytes("x", 1, v, 1), "inf.stl")).c_str());
  v = {0.f, 0.f, 0.f, 410.f, 0.f, 0.f, 0.f, 82.f, 0.f};
  STRCMP_EQUAL("mm.stl: triangle 0 vertex 1: coordinate beyond 10 m (a mesh in millimetres?)",
               error_of(parse_stl(stl_bytes("x", 1, v, 1), "mm.stl")).c_str());
}

TEST(StlReader, GivenAMissingFileThenItsPathIsNamed) {
  STRCMP_EQUAL("/nonexistent/base.STL: cannot open", error_of(read_stl("/nonexistent/base.STL")).c_str());
}

TEST(StlReader, GivenKinovasMeshesThenAllAreReadClosedAndInMetres) {
  if (!meshes_present()) return;
  for (const Mesh& m : arm().part) {
    CHECK_TEXT(!m.triangles.empty(), m.name.c_str());
    CHECK_TEXT(enclosed_volume(m) > 0.0, m.name.c_str());  // outward-wound and closed enough
    for (const Triangle& t : m.triangles) {
      for (const Vec3& v : t.v) CHECK_TEXT(v.cwiseAbs().maxCoeff() < 0.5, m.name.c_str());
    }
  }
}

TEST_GROUP(UrdfPlacement){};

// The URDF chain reaches the DH chain's frames through the fixed X_k, at random q: rotations to
// rounding, positions to 1e-4 m (the xacro's roundings); the end effector is DH frame 6.
TEST(UrdfPlacement, GivenRandomConfigurationsThenEveryUrdfLinkIsItsDhFrameTimesAFixedTransform) {
  const Model model = j2n6s200();
  Data data;
  std::mt19937_64 rng(28);
  double worst_p = 0.0;
  double worst_r = 0.0;
  for (int s = 0; s < 2000; ++s) {
    const JointVector q = random_q(model, rng);
    forward_kinematics(model, q, data);
    const UrdfPoses u = urdf_poses(q, {0.3, 1.2});
    for (int k = 0; k <= 6; ++k) {
      const Iso3 e = (data.frames[static_cast<std::size_t>(k)] * urdf_link_in_dh(k)).inverse() * u.link[static_cast<std::size_t>(k)];
      worst_p = std::max(worst_p, e.translation().norm());
      worst_r = std::max(worst_r, (e.linear() - Mat3::Identity()).cwiseAbs().maxCoeff());
    }
    // The fingers hang off link_6 by the xacro's origins, whatever q.
    const Iso3 f = (data.frames[6] * finger_in_dh6(UrdfLink::kFingerTip2, 1.2)).inverse() * u[UrdfLink::kFingerTip2];
    worst_p = std::max(worst_p, f.translation().norm());
    worst_r = std::max(worst_r, (f.linear() - Mat3::Identity()).cwiseAbs().maxCoeff());
  }
  CHECK_TEXT(worst_p < 1e-4, ("position " + std::to_string(worst_p)).c_str());
  CHECK_TEXT(worst_r < 1e-9, ("rotation " + std::to_string(worst_r)).c_str());
}

TEST(UrdfPlacement, GivenTheFingerJointsThenTheyTurnAboutTheirOwnAxesAtTheXacrosBases) {
  // joint_finger_1 origin is (-0.0025, 0.03095, -0.11482) in link_6, i.e. (0.03095, -0.0025, -0.04518)
  // in DH frame 6 (docs/kinematics.md); opening moves the tip, never the base.
  for (double opening : {0.0, 0.7, kFingerMax}) {
    const Iso3 f1 = finger_in_dh6(UrdfLink::kFinger1, opening);
    const Iso3 f2 = finger_in_dh6(UrdfLink::kFinger2, opening);
    CHECK((f1.translation() - Vec3(0.03095, -0.0025, -0.04518)).norm() < 1e-4);
    CHECK((f2.translation() - Vec3(-0.03095, -0.0025, -0.04518)).norm() < 1e-4);
    // The finger axes are parallel to y6 (the fingers close in the x6-z6 plane), opposite senses.
    CHECK(std::abs(std::abs(f1.linear().col(2).y()) - 1.0) < 1e-9);
    CHECK(std::abs(f1.linear().col(2).y() + f2.linear().col(2).y()) < 1e-9);
  }
  // Closing swings each tip towards the approach axis (|x6| shrinks).
  const double open_x = finger_in_dh6(UrdfLink::kFingerTip1, 0.0).translation().x();
  const double closed_x = finger_in_dh6(UrdfLink::kFingerTip1, kFingerDriverClosed).translation().x();
  CHECK(closed_x < open_x);
}

TEST_GROUP(Enclosure){};

namespace {

// Every piece's mesh placed by the URDF chain at q, the fitted bodies by kinematics' FK, both in
// the base frame; the certified stick-out of each piece against its own link's bodies.
// Finger openings: uniform over the travel, or fixed at `fixed_opening` (>= 0).
void check_enclosure(const std::vector<Body>& bodies, int configurations, std::uint64_t seed,
                     double fixed_opening = -1.0) {
  const Model model = j2n6s200();
  CHECK(!bodies.empty());
  Data data;
  std::mt19937_64 rng(seed);
  double worst = -1.0;
  std::string where;
  for (int s = 0; s < configurations; ++s) {
    const JointVector q = random_q(model, rng);
    const double drawn = std::uniform_real_distribution<double>(0.0, kFingerMax)(rng);
    const double opening = fixed_opening >= 0.0 ? fixed_opening : drawn;
    forward_kinematics(model, q, data);
    const UrdfPoses u = urdf_poses(q, {opening, opening});
    for (const PieceSpec& piece : arm_pieces()) {
      std::vector<Solid> world;
      for (const Solid& local : solids_for(bodies, piece, opening)) {
        world.emplace_back(moved(local.body(), data.frames[static_cast<std::size_t>(piece.link)]));
      }
      // Triangles in the DH link frame at the URDF's own pose: (DH_k)^-1 URDF_k replaces X_k.
      const Iso3 urdf_to_dh_now = data.frames[static_cast<std::size_t>(piece.link)].inverse() *
                                  u.link[static_cast<std::size_t>(piece.link)] * urdf_link_in_dh(piece.link).inverse();
      Mesh m;
      m.triangles = piece_triangles(arm(), piece.link, piece.piece, opening);
      m = transformed(m, data.frames[static_cast<std::size_t>(piece.link)] * urdf_to_dh_now);
      const Stickout so = max_stickout(world, m.triangles);
      if (so.upper > worst) {
        worst = so.upper;
        where = piece.label + " at configuration " + std::to_string(s);
      }
    }
  }
  char msg[200];
  std::snprintf(msg, sizeof msg, "worst stick-out %.3f mm (%s); required <= -%.1f mm", worst * 1e3, where.c_str(), kFittedMargin * 1e3);
  UT_PRINT(msg);
  CHECK_TEXT(worst <= -kFittedMargin + 1e-4, msg);  // + the URDF/DH chains' 1e-4 m disagreement
}

}  // namespace

// Fit 1 (fingers over their travel) is the model's own (ModelBodies checks the numbers):
// GivenTheModelsBodies below measures it.

TEST(Enclosure, GivenFingerBodiesFollowingTheOpeningThenEveryMeshPointIsInsideBy2mm) {
  if (!meshes_present()) return;
  check_enclosure(fitted_bodies(FittedVariant::kPrimitivesFollow), 200, 2);
}

TEST(Enclosure, GivenHullsThenEveryMeshPointIsInsideBy2mm) {
  if (!meshes_present()) return;
  check_enclosure(fitted_bodies(FittedVariant::kHullsTravel), 100, 3);  // not in the model: fewer
}

// The exact measure, in the link frames over the whole finger travel (the tool's own check).
TEST(Enclosure, GivenTheWholeFingerTravelThenTheCertifiedStickOutIsInsideTheMargin) {
  if (!meshes_present()) return;
  for (FittedVariant v : {FittedVariant::kPrimitivesTravel, FittedVariant::kHullsTravel}) {
    const std::vector<Body> bodies = fitted_bodies(v);
    for (const PieceSpec& piece : arm_pieces()) {
      const PieceStickout s = piece_stickout(arm(), bodies, piece, 0.0, kFingerMax, piece.piece == Piece::kRigid ? 0 : 302);
      CHECK_TEXT(s.upper <= -kFittedMargin + 3e-4, piece.label.c_str());  // 302 steps: +0.22 mm Lipschitz term (rho 0.088 m)
    }
  }
}

// The model's own bodies (kinematics::j2n6s200()): fingers over their travel at random openings,
// and the closed-finger model at the driver's closed state.
TEST(Enclosure, GivenTheModelsBodiesThenEveryMeshPointIsInsideBy2mm) {
  if (!meshes_present()) return;
  check_enclosure(from_model(j2n6s200(HandModel::kFine, Fingers::kTravel)), 200, 4);
}

TEST(Enclosure, GivenTheModelsClosedFingersThenEveryMeshPointIsInsideBy2mm) {
  if (!meshes_present()) return;
  check_enclosure(from_model(j2n6s200(HandModel::kFine, Fingers::kClosed)), 200, 5, kFingerDriverClosed);
}

TEST_GROUP(ModelBodies){};

// The model's bodies are the fitted table's, number for number (fingers over the travel), and its
// closed fingers the opening-following fit placed at the driver's closed state (printed at 1e-6 m).
TEST(ModelBodies, GivenTheModelThenItsBodiesAreTheFittedOnes) {
  const std::vector<Body> model = from_model(j2n6s200(HandModel::kFine, Fingers::kTravel));
  const std::vector<Body> fitted = fitted_bodies(FittedVariant::kPrimitivesTravel);
  LONGS_EQUAL(static_cast<long>(fitted.size()), static_cast<long>(model.size()));
  for (std::size_t i = 0; i < model.size(); ++i) {
    STRCMP_EQUAL(fitted[i].name.c_str(), model[i].name.c_str());
    LONGS_EQUAL(fitted[i].link, model[i].link);
    CHECK(fitted[i].kind == model[i].kind);
    CHECK((fitted[i].a - model[i].a).norm() == 0.0);
    CHECK(fitted[i].kind == Kind::kBox || (fitted[i].b - model[i].b).norm() == 0.0);
    DOUBLES_EQUAL(fitted[i].radius, model[i].radius, 0.0);
    CHECK((fitted[i].rotation - model[i].rotation).norm() == 0.0);
    CHECK((fitted[i].half_extents - model[i].half_extents).norm() == 0.0);
  }
  const std::vector<Body> closed = from_model(j2n6s200(HandModel::kFine, Fingers::kClosed));
  const std::vector<Body> follow = fitted_bodies(FittedVariant::kPrimitivesFollow);
  int fingers = 0;
  for (const Body& f : follow) {
    if (f.attach == Attach::kLink) continue;
    const Iso3 place = finger_in_dh6(f.attach == Attach::kFinger1 ? UrdfLink::kFinger1 : UrdfLink::kFinger2,
                                     kFingerDriverClosed);
    const auto it = std::find_if(closed.begin(), closed.end(), [&](const Body& b) { return b.name == f.name; });
    CHECK(it != closed.end());
    CHECK((it->a - place * f.a).norm() < 1e-6);
    CHECK((it->rotation - place.linear() * f.rotation).norm() < 1e-8);
    CHECK((it->half_extents - f.half_extents).norm() == 0.0);
    ++fingers;
  }
  LONGS_EQUAL(2, fingers);
}
