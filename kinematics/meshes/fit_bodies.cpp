// ivpf-fit-bodies: fits the J2N6S200's collision bodies to Kinova's meshes and measures them
// against today's (kinematics::j2n6s200()). See kinematics/meshes/README.md.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <numbers>
#include <random>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/meshes/fit.hpp"
#include "kinematics/meshes/report.hpp"

#ifndef IVPF_MESHES_DIR
#define IVPF_MESHES_DIR "../shared/meshes/j2n6s200"
#endif

using namespace kinematics;
using namespace kinematics::meshes;

namespace {

constexpr const char* kHelp = R"(usage: ivpf-fit-bodies [--meshes DIR] [--margin M] [--quantum Q] [--steps N] [--quick]

Fits collision bodies (capsules and boxes; and, as an option, convex hulls of <= 32 vertices swept
by a radius) to the J2N6S200's link meshes so that every point of every mesh triangle lies inside by
at least the margin, and prints them as C++ rows, with a table per link of the certified stick-out
and the mean slack for today's bodies (kinematics::j2n6s200()) and for the fitted ones.

  --meshes DIR   folder of Kinova's binary STL meshes (default: the source tree's
                 ../shared/meshes/j2n6s200, )" IVPF_MESHES_DIR R"()
  --margin M     required depth of every mesh point inside the bodies, metres (default 0.002)
  --quantum Q    printed resolution of coordinates, metres; radii and half extents are rounded up
                 so that rounding never shrinks a body (default 0.0001)
  --steps N      finger openings checked over 0 .. 1.51 rad (default 1510; the motion between two
                 checks is added to the stick-out, see README)
  --quick        fewer finger openings (151) for a fast look
  --help         this text

Frames: every body is given in its DH link frame (kinematics::Model's convention); finger bodies of
the "follow the opening" option in the finger's proximal phalanx frame (URDF link_finger_N).
Stick-out: the largest signed distance of a mesh surface point outside the union of the link's own
bodies (negative: inside); "whole arm" in the today-table is the README's measure (all bodies of
the arm, 200 random configurations). Mean gap: (V_bodies - V_mesh) / A_mesh.
Exit: 0 when every fitted piece is inside by the margin, 1 when not, 2 for bad arguments or meshes.
)";

struct Options {
  std::string meshes = IVPF_MESHES_DIR;
  double margin = 0.002;
  double quantum = 1e-4;
  int steps = 1510;
  bool help = false;  // --help: print the usage and leave
};

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "ivpf-fit-bodies: %s: missing value\n", flag);
        return nullptr;
      }
      return argv[++i];
    };
    auto number = [&](const char* flag, double lo, double hi, double& out) {
      const char* v = value(flag);
      if (v == nullptr) return false;
      char* end = nullptr;
      const double x = std::strtod(v, &end);
      if (end == v || *end != '\0' || !std::isfinite(x) || x < lo || x > hi) {
        std::fprintf(stderr, "ivpf-fit-bodies: %s: expected a number in [%g, %g], got '%s'\n", flag, lo, hi, v);
        return false;
      }
      out = x;
      return true;
    };
    if (a == "--help" || a == "-h") {
      o.help = true;
      return true;
    } else if (a == "--meshes") {
      const char* v = value("--meshes");
      if (v == nullptr) return false;
      o.meshes = v;
    } else if (a == "--margin") {
      if (!number("--margin", 0.0, 0.05, o.margin)) return false;
    } else if (a == "--quantum") {
      if (!number("--quantum", 1e-7, 1e-3, o.quantum)) return false;
    } else if (a == "--steps") {
      double s = 0.0;
      if (!number("--steps", 1.0, 100000.0, s)) return false;
      o.steps = static_cast<int>(s);
    } else if (a == "--quick") {
      o.steps = 151;
    } else {
      std::fprintf(stderr, "ivpf-fit-bodies: unknown argument '%s' (see --help)\n", a.c_str());
      return false;
    }
  }
  return true;
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", std::abs(x) < 5e-13 ? 0.0 : x);
  return buf;
}
std::string vec(const Vec3& v) { return "Vec3(" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + ")"; }
std::string mat(const Mat3& m) {
  std::string s = "(Mat3() << ";
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.9f", std::abs(m(i, j)) < 5e-13 ? 0.0 : m(i, j));
      s += buf;
      if (i + j < 4) s += ", ";
    }
  }
  return s + ").finished()";
}
const char* attach_name(Attach a) {
  return a == Attach::kLink ? "Attach::kLink" : a == Attach::kFinger1 ? "Attach::kFinger1" : "Attach::kFinger2";
}

// A row for kinematics/src/model.cpp (capsule() and box() helpers there; an oriented box and a
// hull need the helpers named in the README).
std::string model_row(const Body& b) {
  const std::string head = "\"" + b.name + "\", " + std::to_string(b.link) + ", ";
  switch (b.kind) {
    case Kind::kCapsule:
      return "capsule(" + head + vec(b.a) + ", " + vec(b.b) + ", " + num(b.radius) + ")";
    case Kind::kBox:
      if (b.rotation.isIdentity(1e-12)) return "box(" + head + vec(b.a) + ", " + vec(b.half_extents) + ")";
      return "oriented_box(" + head + vec(b.a) + ", " + mat(b.rotation) + ", " + vec(b.half_extents) + ")";
    case Kind::kHull: {
      std::string s = "hull(" + head + "{";
      for (std::size_t i = 0; i < b.vertices.size(); ++i) s += (i ? ", " : "") + vec(b.vertices[i]);
      return s + "}, " + num(b.radius) + ")";
    }
  }
  return "";
}

// A row for kinematics/meshes/src/fitted_bodies.cpp (the table the tests read).
std::string table_row(const Body& b) {
  std::string s = "add(" + std::string(b.kind == Kind::kCapsule ? "capsule_body" : b.kind == Kind::kBox ? "box_body" : "hull_body") +
                  "(\"" + b.name + "\", " + std::to_string(b.link) + ", ";
  switch (b.kind) {
    case Kind::kCapsule: s += vec(b.a) + ", " + vec(b.b) + ", " + num(b.radius); break;
    case Kind::kBox: s += vec(b.a) + ", " + mat(b.rotation) + ", " + vec(b.half_extents); break;
    case Kind::kHull:
      s += "{";
      for (std::size_t i = 0; i < b.vertices.size(); ++i) s += (i ? ", " : "") + vec(b.vertices[i]);
      s += "}, " + num(b.radius);
      break;
  }
  return s + "), " + attach_name(b.attach) + ");";
}

struct Fitted {
  std::string label;
  std::vector<Body> bodies;
};

// Fit, then certify: grow until the certified stick-out is <= -margin, round, certify again.
std::vector<Body> fit_certified(const ArmMeshes& arm, const PieceSpec& spec, const std::vector<Triangle>& tris,
                                Family family, const std::string& name, Attach attach, double lo, double hi,
                                const Options& o) {
  std::fprintf(stderr, "fitting %s (%s)...\n", name.c_str(), family == Family::kHull ? "hull" : "primitives");
  std::vector<Body> bodies = fit_piece(tris, o.margin + 5e-5, family, name, spec.link);
  for (Body& b : bodies) b.attach = attach;  // a following finger's triangles are in its own frame
  for (int round = 0; round < 6; ++round) {
    std::vector<Body> r;
    r.reserve(bodies.size());
    for (const Body& b : bodies) r.push_back(rounded(b, o.quantum));
    const PieceStickout s = piece_stickout(arm, r, spec, lo, hi, attach == Attach::kLink ? o.steps : 0);
    if (s.upper <= -o.margin) return r;
    grow(bodies, s.upper + o.margin + 1e-6);
  }
  std::fprintf(stderr, "ivpf-fit-bodies: %s: could not certify\n", spec.label.c_str());
  return bodies;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) return 2;
  if (o.help) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  hal::Result<ArmMeshes> loaded = load_arm_meshes(o.meshes);
  if (!loaded) {
    std::fprintf(stderr, "ivpf-fit-bodies: %s\n", loaded.message().c_str());
    return 2;
  }
  const ArmMeshes& arm = loaded.value();
  const std::vector<PieceSpec> pieces = arm_pieces();
  const char* names[] = {"base", "shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "hand"};

  // The variants: primitives with fingers covering their travel; primitives with finger bodies
  // that follow the opening; hulls (same two finger options, travel shown).
  struct Variant {
    const char* title;
    Family family;
    bool follow_fingers;
    std::vector<Body> bodies;
  };
  std::vector<Variant> variants = {{"primitives, fingers over their whole travel", Family::kPrimitive, false, {}},
                                   {"primitives, fingers following the opening", Family::kPrimitive, true, {}},
                                   {"hulls (<= 32 vertices + radius), fingers over their whole travel", Family::kHull, false, {}}};
  for (std::size_t vi = 0; vi < variants.size(); ++vi) {
    Variant& v = variants[vi];
    for (const PieceSpec& spec : pieces) {
      if (spec.piece == Piece::kRigid && vi == 1) {  // the same rigid links as the first variant
        for (const Body& b : variants[0].bodies) {
          if (b.link == spec.link && b.name.rfind("finger", 0) != 0) v.bodies.push_back(b);
        }
        continue;
      }
      if (spec.piece == Piece::kRigid) {
        const auto tris = piece_triangles(arm, spec.link, Piece::kRigid, 0.0);
        auto b = fit_certified(arm, spec, tris, v.family, names[spec.link], Attach::kLink, 0.0, kFingerMax, o);
        v.bodies.insert(v.bodies.end(), b.begin(), b.end());
        continue;
      }
      const bool f1 = spec.piece == Piece::kFinger1;
      const std::string name = f1 ? "finger_1" : "finger_2";
      if (v.follow_fingers) {
        const auto tris = piece_triangles(arm, 6, spec.piece, 0.0, true);
        auto b = fit_certified(arm, spec, tris, v.family, name, f1 ? Attach::kFinger1 : Attach::kFinger2, 0.0, 0.0, o);
        v.bodies.insert(v.bodies.end(), b.begin(), b.end());
      } else {
        std::vector<Triangle> tris;  // the swept finger: 16 openings for the fit, all checked after
        for (int i = 0; i <= 15; ++i) {
          const auto t = piece_triangles(arm, 6, spec.piece, kFingerMax * i / 15.0);
          tris.insert(tris.end(), t.begin(), t.end());
        }
        auto b = fit_certified(arm, spec, tris, v.family, name, Attach::kLink, 0.0, kFingerMax, o);
        v.bodies.insert(v.bodies.end(), b.begin(), b.end());
      }
    }
  }

  // Today's bodies: own-link measure and the README's whole-arm measure.
  const std::vector<Body> today = from_model(j2n6s200());
  std::printf("# ivpf-fit-bodies: margin %.4g m, meshes %s\n\n", o.margin, o.meshes.c_str());
  for (const Variant& v : variants) {
    std::printf("## %s\n\nrows for kinematics/src/model.cpp (DH link frames%s):\n", v.title,
                v.follow_fingers ? "; finger bodies in their proximal phalanx frames" : "");
    for (const Body& b : v.bodies) std::printf("  %s%s\n", model_row(b).c_str(), b.attach == Attach::kLink ? "" : "  // follows the finger");
    std::printf("\nrows for kinematics/meshes/src/fitted_bodies.cpp:\n");
    for (const Body& b : v.bodies) std::printf("  %s\n", table_row(b).c_str());
    std::printf("\n");
  }

  std::printf("## per piece: certified stick-out (mm; <= -%.1f required) and mean gap (mm)\n\n", o.margin * 1e3);
  // The README's measure of today's bodies: every piece against all the arm's bodies, placed at
  // 200 random configurations (meshes by the URDF chain, bodies by kinematics' FK).
  std::vector<double> whole_arm(pieces.size(), -1.0);
  std::vector<double> whole_arm_open(pieces.size(), -1.0);
  {
    const Model model = j2n6s200();
    Data data;
    std::mt19937_64 rng(200);
    for (int c = 0; c < 200; ++c) {
      JointVector q;
      for (int i = 0; i < kDof; ++i) {
        const JointLimit& l = model.limits[static_cast<std::size_t>(i)];
        q[i] = std::uniform_real_distribution<double>(l.continuous ? -std::numbers::pi : l.lower,
                                                      l.continuous ? std::numbers::pi : l.upper)(rng);
      }
      forward_kinematics(model, q, data);
      const bool closed = c % 2 == 0;
      const double opening = closed ? kFingerDriverClosed : kFingerOpen;
      const UrdfPoses u = urdf_poses(q, {opening, opening});
      std::vector<Solid> world;
      world.reserve(today.size());
      for (const Body& b : today) world.emplace_back(moved(b, data.frames[static_cast<std::size_t>(b.link)]));
      for (std::size_t i = 0; i < pieces.size(); ++i) {
        const PieceSpec& spec = pieces[i];
        if (spec.piece != Piece::kRigid && c >= 2 && (c % 10) >= 2) continue;  // fingers: 40 configurations
        const auto k = static_cast<std::size_t>(spec.link);
        Mesh m;
        m.triangles = piece_triangles(arm, spec.link, spec.piece, opening);
        m = transformed(m, u.link[k] * urdf_link_in_dh(spec.link).inverse());
        const double s = max_stickout(world, m.triangles).upper;
        double& cell = (spec.piece == Piece::kRigid || closed) ? whole_arm[i] : whole_arm_open[i];
        cell = std::max(cell, s);
      }
    }
  }
  std::printf("| piece | today: stick-out, own link | today: stick-out, whole arm | today: gap | ");
  for (std::size_t i = 0; i < variants.size(); ++i) std::printf("fit %zu: stick-out | fit %zu: gap | fit %zu: bodies | ", i + 1, i + 1, i + 1);
  std::printf("\n|---|---|---|---|");
  for (std::size_t i = 0; i < variants.size(); ++i) std::printf("---|---|---|");
  std::printf("\n");
  bool ok = true;
  for (const PieceSpec& spec : pieces) {
    // A piece's own bodies: a finger's are named finger_N*, the link's are the others.
    auto own = [&](const std::vector<Body>& all) {
      std::vector<Body> out;
      for (const Body& b : all) {
        if (b.link != spec.link) continue;
        const bool finger_body = b.name.rfind("finger", 0) == 0;
        const std::string mine = spec.piece == Piece::kFinger1 ? "finger_1" : "finger_2";
        if (spec.piece == Piece::kRigid ? !finger_body : b.name.rfind(mine, 0) == 0) out.push_back(b);
      }
      return out;
    };
    auto gap_of = [&](const std::vector<Body>& all_bodies) -> std::string {
      const std::vector<Body> bodies = own(all_bodies);
      if (spec.piece != Piece::kRigid) {
        // Fingers: the slack at the assumed state, closed as the driver closes them.
        const auto s = slack(solids_for(bodies, spec, kFingerDriverClosed),
                             piece_triangles(arm, 6, spec.piece, kFingerDriverClosed), 1e-3);
        char buf[48];
        std::snprintf(buf, sizeof buf, "%.1f (closed)", s.mean_gap * 1e3);
        return buf;
      }
      const auto solids = solids_for(bodies, spec, 0.0);
      if (solids.empty()) return "-";
      const auto s = slack(solids, piece_triangles(arm, spec.link, Piece::kRigid, 0.0), 1e-3);
      char buf[48];
      std::snprintf(buf, sizeof buf, "%.1f", s.mean_gap * 1e3);
      return buf;
    };
    std::string today_cell;
    if (spec.piece == Piece::kRigid) {
      const auto s = piece_stickout(arm, today, spec, 0.0, 0.0, 0);
      today_cell = std::isfinite(s.upper) ? num(std::round(s.upper * 1e4) / 10.0) : "no body";
    } else {
      const auto closed = piece_stickout(arm, today, spec, kFingerDriverClosed, kFingerDriverClosed, 0);
      const auto open = piece_stickout(arm, today, spec, 0.0, 0.0, 0);
      today_cell = num(std::round(closed.upper * 1e4) / 10.0) + " closed, " + num(std::round(open.upper * 1e4) / 10.0) + " open";
    }
    char arm_cell[64];
    const std::size_t idx = static_cast<std::size_t>(&spec - pieces.data());
    if (spec.piece == Piece::kRigid) {
      std::snprintf(arm_cell, sizeof arm_cell, "%.1f", whole_arm[idx] * 1e3);
    } else {
      std::snprintf(arm_cell, sizeof arm_cell, "%.1f closed, %.1f open", whole_arm[idx] * 1e3, whole_arm_open[idx] * 1e3);
    }
    std::printf("| %s | %s | %s | %s | ", spec.label.c_str(), today_cell.c_str(), arm_cell, gap_of(today).c_str());
    for (const Variant& v : variants) {
      const bool follows = v.follow_fingers && spec.piece != Piece::kRigid;
      const auto s = piece_stickout(arm, v.bodies, spec, 0.0, spec.piece == Piece::kRigid ? 0.0 : kFingerMax,
                                    spec.piece == Piece::kRigid ? 0 : (follows ? 0 : o.steps));
      ok = ok && s.upper <= -o.margin;
      std::string kinds;
      for (const Body& b : v.bodies) {
        const bool mine = b.link == spec.link &&
                          ((spec.piece == Piece::kRigid && b.attach == Attach::kLink && b.name.rfind("finger", 0) != 0) ||
                           (spec.piece != Piece::kRigid && b.name.rfind(spec.piece == Piece::kFinger1 ? "finger_1" : "finger_2", 0) == 0));
        if (!mine) continue;
        kinds += std::string(kinds.empty() ? "" : "+") + (b.kind == Kind::kCapsule ? "capsule" : b.kind == Kind::kBox ? "box" : "hull" + std::to_string(b.vertices.size()));
      }
      std::printf("%.2f | %s | %s | ", s.upper * 1e3, gap_of(v.bodies).c_str(), kinds.c_str());
    }
    std::printf("\n");
  }
  std::printf("\n%s\n", ok ? "every fitted piece is inside by the margin" : "SOME FITTED PIECE IS NOT INSIDE BY THE MARGIN");
  return ok ? 0 : 1;
}
