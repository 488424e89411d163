// `ivpf-sim fk` and `ivpf-sim ik` as a user runs them: output values, exit codes, help. The binary's path comes in
// as IVPF_SIM_BINARY (CMake's $<TARGET_FILE:ivpf-sim>).
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include <kdl/chainfksolverpos_recursive.hpp>

#include "kinematics/forward_kinematics.hpp"
#include "kinematics/orientation.hpp"
#include "urdf_chain.hpp"

#include <CppUTest/TestHarness.h>

using namespace kinematics;

namespace {

struct Run {
  int exit_code;
  std::string output;
};

// Runs `ivpf-sim ARGS`; stderr joins stdout unless `stdout_only`.
Run run_sim(const std::string& args, bool stdout_only = false) {
  const std::string cmd =
      std::string("'") + IVPF_SIM_BINARY + "' " + args + (stdout_only ? " 2>/dev/null" : " 2>&1");
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) {
    return {-1, ""};
  }
  std::string out;
  char buf[512];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) {
    out.append(buf, n);
  }
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// Every number inside the JSON value that follows "key": (an array, possibly nested).
std::vector<double> json_numbers(const std::string& json, const std::string& key) {
  std::vector<double> v;
  std::size_t i = json.find("\"" + key + "\":");
  if (i == std::string::npos) {
    return v;
  }
  i = json.find('[', i);
  int depth = 0;
  for (; i < json.size(); ++i) {
    const char c = json[i];
    if (c == '[') {
      ++depth;
    } else if (c == ']') {
      if (--depth == 0) {
        break;
      }
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      char* end = nullptr;
      v.push_back(std::strtod(json.c_str() + i, &end));
      i = static_cast<std::size_t>(end - json.c_str()) - 1;
    }
  }
  return v;
}

bool contains(const std::string& s, const char* what) { return s.find(what) != std::string::npos; }

// Runs `ivpf-sim ik ARGS --json` and reads its q_deg into q (radians) and deg; false (after a failed
// check) when it did not exit 0 with six angles.
bool ik_solution(const std::string& args, JointVector& q, std::vector<double>& deg) {
  const Run r = run_sim("ik " + args + " --json", true);
  CHECK_EQUAL(0, r.exit_code);
  deg = json_numbers(r.output, "q_deg");
  CHECK_EQUAL(6U, deg.size());
  if (r.exit_code != 0 || deg.size() != 6) {
    return false;
  }
  for (int i = 0; i < kDof; ++i) q[i] = deg[static_cast<std::size_t>(i)] * std::numbers::pi / 180.0;
  return true;
}

}  // namespace

TEST_GROUP(FkCli){};

// Given Kinova's home configuration in degrees, when `fk --json` runs, then position, Euler XYZ and
// the 7 DH frame origins are our FK's to the last digit printed (%.17g round-trips), and the pose
// agrees with the URDF chain (KDL) to 0.1 mm.
TEST(FkCli, JsonMatchesForwardKinematics) {
  const Run r = run_sim("fk --deg 275 167.5 57 240 82.5 75 --json", true);
  CHECK_EQUAL(0, r.exit_code);
  const std::vector<double> pos = json_numbers(r.output, "position");
  const std::vector<double> eul = json_numbers(r.output, "euler_xyz");
  const std::vector<double> frames = json_numbers(r.output, "frames");
  CHECK_EQUAL(3U, pos.size());
  CHECK_EQUAL(3U, eul.size());
  CHECK_EQUAL(21U, frames.size());
  if (pos.size() != 3 || eul.size() != 3 || frames.size() != 21) {
    return;
  }
  const double d2r = std::numbers::pi / 180.0;
  JointVector q;
  q << 275 * d2r, 167.5 * d2r, 57 * d2r, 240 * d2r, 82.5 * d2r, 75 * d2r;
  const Model model = j2n6s200();
  Data data;
  forward_kinematics(model, q, data);
  const Vec3 euler = euler_xyz_from_matrix(tool_pose(data).linear());
  for (int k = 0; k < 3; ++k) {
    DOUBLES_EQUAL(tool_pose(data).translation()[k], pos[static_cast<std::size_t>(k)], 1e-15);
    DOUBLES_EQUAL(euler[k], eul[static_cast<std::size_t>(k)], 1e-15);
  }
  for (int f = 0; f <= kDof; ++f) {
    for (int k = 0; k < 3; ++k) {
      DOUBLES_EQUAL(data.frames[static_cast<std::size_t>(f)].translation()[k],
                    frames[static_cast<std::size_t>(3 * f + k)], 1e-15);
    }
  }
  const KDL::Chain chain = test::make_urdf_chain();
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::Frame ee;
  CHECK_EQUAL(0, fk.JntToCart(test::to_kdl(q), ee));
  CHECK_TRUE((Vec3(pos[0], pos[1], pos[2]) - test::to_eigen(ee.p)).norm() < 1e-4);
  CHECK_TRUE((matrix_from_euler_xyz(Vec3(eul[0], eul[1], eul[2])) - test::to_eigen(ee.M)).cwiseAbs().maxCoeff() < 1e-9);
}

// Given the same configuration in radians, --rad prints the same pose.
TEST(FkCli, RadiansEqualDegrees) {
  const Run deg = run_sim("fk --deg 90 180 180 0 0 0 --json", true);
  const Run rad = run_sim("fk --rad 1.5707963267948966 3.141592653589793 3.141592653589793 0 0 0 --json", true);
  CHECK_EQUAL(0, deg.exit_code);
  CHECK_EQUAL(0, rad.exit_code);
  const std::vector<double> a = json_numbers(deg.output, "position");
  const std::vector<double> b = json_numbers(rad.output, "position");
  CHECK_EQUAL(3U, a.size());
  CHECK_EQUAL(3U, b.size());
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) {
    DOUBLES_EQUAL(a[k], b[k], 1e-12);
  }
}

// Given no --json, the pose is printed for people: position, Euler angles and the frames.
TEST(FkCli, TextOutput) {
  const Run r = run_sim("fk --deg 275 167.5 57 240 82.5 75");
  CHECK_EQUAL(0, r.exit_code);
  CHECK_TRUE(contains(r.output, "position"));
  CHECK_TRUE(contains(r.output, "euler_xyz"));
  CHECK_TRUE(contains(r.output, "frame 6"));
}

// Given a wrong number of angles, a non-number, a non-finite number, no angles or both units,
// the tool says what is wrong and exits with 2.
TEST(FkCli, BadInputExitsWithTwo) {
  const char* bad[] = {
      "fk --deg 1 2 3 4 5",           "fk --deg 1 2 3 4 5 6 7", "fk --deg 1 2 three 4 5 6",
      "fk --rad 1 2 3 4 5 nan",       "fk --rad 1 2 3 4 5 inf", "fk",
      "fk --deg 1 2 3 4 5 6 --rad 1 2 3 4 5 6", "fk --deg", "nonsense",
  };
  for (const char* args : bad) {
    const Run r = run_sim(args);
    if (r.exit_code != 2) {
      std::printf("\n  `ivpf-sim %s` exited %d:\n%s\n", args, r.exit_code, r.output.c_str());
    }
    CHECK_EQUAL(2, r.exit_code);
    CHECK_FALSE(r.output.empty());  // a message, not silence
  }
}

// Given --help, the usage is printed and the exit code is 0.
TEST(FkCli, HelpExitsWithZero) {
  const Run top = run_sim("--help");
  CHECK_EQUAL(0, top.exit_code);
  CHECK_TRUE(contains(top.output, "fk"));
  const Run fk = run_sim("fk --help");
  CHECK_EQUAL(0, fk.exit_code);
  CHECK_TRUE(contains(fk.output, "--deg"));
  CHECK_TRUE(contains(fk.output, "--rad"));
  CHECK_TRUE(contains(fk.output, "--json"));
}

TEST_GROUP(IkCli){};

// Given a pose (the paper's dynamic I target with the hand level, narrow side across the gap),
// when `ik --json` runs, then the joint angles it prints put the tool there: checked by the URDF
// chain (KDL), an independent FK, to 0.1 mm (the URDF's rounding) and 1e-6 in the rotation.
TEST(IkCli, SolutionReachesThePoseInTheUrdfChain) {
  JointVector q;
  std::vector<double> deg;
  if (!ik_solution("--position 0.45 0 0.4 --quat 0.7071067811865476 0 0.7071067811865476 0 "
                   "--seed-deg 161.7 183.3 65.2 230.6 63.4 -1.3",
                   q, deg)) {
    return;
  }
  CHECK_TRUE(within_limits(j2n6s200(), q));
  const KDL::Chain chain = test::make_urdf_chain();
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::Frame ee;
  CHECK_EQUAL(0, fk.JntToCart(test::to_kdl(q), ee));
  CHECK_TRUE((Vec3(0.45, 0.0, 0.4) - test::to_eigen(ee.p)).norm() < 1e-4);
  const Mat3 want = Quat(std::sqrt(0.5), 0.0, std::sqrt(0.5), 0.0).toRotationMatrix();
  CHECK_TRUE((want - test::to_eigen(ee.M)).cwiseAbs().maxCoeff() < 1e-6);
  // Our own FK: the descent's tolerance (1e-6 m).
  Data data;
  forward_kinematics(j2n6s200(), q, data);
  CHECK_TRUE((Vec3(0.45, 0.0, 0.4) - tool_pose(data).translation()).norm() < 1e-6);
}

// Given Euler angles as `fk` prints them, `ik` finds a configuration with that pose: the FK of
// home, fed back, comes out as a configuration whose FK is home's pose (not necessarily home).
TEST(IkCli, EulerRoundTripsThroughFk) {
  const Run f = run_sim("fk --deg 275 167.5 57 240 82.5 75 --json", true);
  const std::vector<double> pos = json_numbers(f.output, "position");
  const std::vector<double> eul = json_numbers(f.output, "euler_xyz");
  CHECK_EQUAL(3U, pos.size());
  CHECK_EQUAL(3U, eul.size());
  if (pos.size() != 3 || eul.size() != 3) {
    return;
  }
  char args[512];
  std::snprintf(args, sizeof args, "--position %.17g %.17g %.17g --euler %.17g %.17g %.17g", pos[0], pos[1], pos[2],
                eul[0], eul[1], eul[2]);
  JointVector q;
  std::vector<double> deg;
  if (!ik_solution(args, q, deg)) {
    return;
  }
  Data data;
  forward_kinematics(j2n6s200(), q, data);
  CHECK_TRUE((Vec3(pos[0], pos[1], pos[2]) - tool_pose(data).translation()).norm() < 1e-6);
  CHECK_TRUE((matrix_from_euler_xyz(Vec3(eul[0], eul[1], eul[2])) - tool_pose(data).linear()).cwiseAbs().maxCoeff() <
             1e-5);
  // From home as the seed, the nearest solution is home itself.
  DOUBLES_EQUAL(275.0, deg[0], 1e-3);
  DOUBLES_EQUAL(167.5, deg[1], 1e-3);
}

// Given a point out of reach, `ik` says so with the closest approach and exits with 1; given bad
// numbers, exits with 2.
TEST(IkCli, UnreachableAndBadInput) {
  const Run far = run_sim("ik --position 2 0 0.4");
  CHECK_EQUAL(1, far.exit_code);
  CHECK_TRUE(contains(far.output, "no solution"));
  CHECK_TRUE(contains(far.output, "closest tool point"));
  const Run far_json = run_sim("ik --position 2 0 0.4 --json", true);
  CHECK_EQUAL(1, far_json.exit_code);
  CHECK_TRUE(contains(far_json.output, "\"found\":false"));
  const char* bad[] = {"ik", "ik --position 0.3 0.3", "ik --position 0.3 0.3 nan",
                       "ik --position 0.3 0.3 0.4 --quat 0 0 0 0", "ik --position 0.3 0.3 0.4 --attempts 0",
                       "ik --position 0.3 0.3 0.4 --euler 0 0 0 --quat 1 0 0 0"};
  for (const char* args : bad) {
    const Run r = run_sim(args);
    if (r.exit_code != 2) std::printf("\n  `ivpf-sim %s` exited %d:\n%s\n", args, r.exit_code, r.output.c_str());
    CHECK_EQUAL(2, r.exit_code);
    CHECK_FALSE(r.output.empty());
  }
}
