// ivpf-sim ik: inverse kinematics of the J2N6S200 for a tool pose (position, optionally the
// orientation), by ivpf::world's goal search (damped-least-squares descents) from a seed
// configuration and from seeds drawn around it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "ivpf/world/goal_search.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "kinematics/orientation.hpp"

namespace sim::cli {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kPositionTolerance = 1e-6;     // m
constexpr double kOrientationTolerance = 1e-5;  // rad
constexpr int kIterations = 400;
constexpr double kSeedSpread = 1.6;             // rad: drawn seeds within +-0.8 rad of --seed-deg

struct IkOptions {
  std::vector<double> position;
  std::vector<double> euler;
  std::vector<double> quat;
  std::vector<double> seed_deg{275.0, 167.5, 57.0, 240.0, 82.5, 75.0};  // Kinova's home pose
  int attempts = 20;
  unsigned rng_seed = 1;
  bool json = false;
};

bool all_finite(const std::vector<double>& v) {
  for (const double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

int run_ik(const IkOptions& o) {
  if (!all_finite(o.position) || !all_finite(o.euler) || !all_finite(o.quat) || !all_finite(o.seed_deg)) {
    std::fprintf(stderr, "ivpf-sim ik: every number must be finite\n");
    return kExitUsage;
  }
  if (o.attempts < 1) {
    std::fprintf(stderr, "ivpf-sim ik: --attempts must be >= 1\n");
    return kExitUsage;
  }
  const kinematics::Vec3 target(o.position[0], o.position[1], o.position[2]);
  kinematics::Quat orientation = kinematics::Quat::Identity();
  const bool oriented = !o.euler.empty() || !o.quat.empty();
  if (!o.euler.empty()) {
    orientation = kinematics::quaternion_from_euler_xyz(kinematics::Vec3(o.euler[0], o.euler[1], o.euler[2]));
  } else if (!o.quat.empty()) {
    orientation = kinematics::Quat(o.quat[0], o.quat[1], o.quat[2], o.quat[3]);
    if (!(orientation.norm() > 1e-9)) {
      std::fprintf(stderr, "ivpf-sim ik: --quat must not be zero\n");
      return kExitUsage;
    }
    orientation.normalize();
  }
  const kinematics::Model model = kinematics::j2n6s200();
  kinematics::JointVector seed;
  for (int i = 0; i < kinematics::kDof; ++i) seed[i] = o.seed_deg[static_cast<std::size_t>(i)] * kDegToRad;

  // Every attempt descends from the seed (the first) or from a seed drawn around it; of the
  // solutions inside the joint limits the nearest to the seed is kept (the continuous joints
  // wrapped to the seed's turn).
  ivpf::world::GoalSearchOptions search;
  search.attempts = o.attempts;
  search.iterations = kIterations;
  search.spread = kSeedSpread;
  search.uniform_every = 0;  // every drawn seed near --seed-deg
  search.lo.fill(-std::numeric_limits<double>::infinity());
  search.hi.fill(std::numeric_limits<double>::infinity());
  search.position_tolerance = kPositionTolerance;
  search.orientation_tolerance = std::nextafter(kOrientationTolerance, 0.0);  // strictly below it
  search.max_goals = 1;
  ivpf::world::EngineUnit<std::mt19937> unit(o.rng_seed);
  const ivpf::world::GoalSearchResult r =
      ivpf::world::search_goals(model, seed, target, oriented ? &orientation : nullptr, search, unit, nullptr);
  const bool found = r.count > 0;
  const kinematics::JointVector best = found ? r.goals[0].q : seed;
  const double best_position_error = found ? r.goals[0].position_error : std::numeric_limits<double>::infinity();
  const double best_orientation_error = found ? r.goals[0].orientation_error : 0.0;
  const double closest = r.closest;
  const int converged = r.converged;
  const int outside_limits = r.outside_limits;
  if (o.json) {
    nlohmann::ordered_json j;
    j["found"] = found;
    if (found) {
      nlohmann::ordered_json deg = nlohmann::ordered_json::array();
      for (int i = 0; i < kinematics::kDof; ++i) deg.push_back(best[i] / kDegToRad);
      j["q_deg"] = deg;
      j["position_error_m"] = best_position_error;
      j["orientation_error_rad"] = oriented ? best_orientation_error : 0.0;
    }
    j["attempts"] = o.attempts;
    j["converged"] = converged;
    j["outside_limits"] = outside_limits;
    j["closest_approach_m"] = closest;
    std::printf("%s\n", j.dump().c_str());
    return found ? kExitOk : kExitFailure;
  }
  if (!found) {
    std::fprintf(stderr,
                 "ivpf-sim ik: no solution inside the joint limits: %d of %d descents converged, %d of "
                 "them outside the limits; the closest tool point came within %.4f m\n",
                 converged, o.attempts, outside_limits, closest);
    return kExitFailure;
  }
  std::printf("q [deg]  %.4f %.4f %.4f %.4f %.4f %.4f\n", best[0] / kDegToRad, best[1] / kDegToRad,
              best[2] / kDegToRad, best[3] / kDegToRad, best[4] / kDegToRad, best[5] / kDegToRad);
  std::printf("position error %.3g m, orientation error %.3g rad%s (%d of %d descents converged)\n",
              best_position_error, oriented ? best_orientation_error : 0.0,
              oriented ? "" : " (position only: the orientation is the descent's)", converged, o.attempts);
  return kExitOk;
}

constexpr const char* kIkDescription =
    "Inverse kinematics: six joint angles (Kinova API angles, degrees) that put the tool point\n"
    "at --position (m) and, with --euler or --quat, the hand in that orientation; the nearest\n"
    "solution to --seed-deg inside the joint limits. Exit 1 when none is found.";

}  // namespace

void add_ik_command(CLI::App& app, int& exit_code) {
  const auto [ik, opts] = add_command<IkOptions>(app, exit_code, "ik", run_ik, kIkDescription);
  ik->add_option("--position", opts->position, "Tool point x y z (m)")->expected(3)->required();
  auto* euler = ik->add_option("--euler", opts->euler,
                               "Orientation as Euler XYZ (rad, R = Rx(a) Ry(b) Rz(c), as `fk` prints it)")
                    ->expected(3);
  auto* quat = ik->add_option("--quat", opts->quat, "Orientation as a quaternion w x y z")->expected(4);
  euler->excludes(quat);
  ik->add_option("--seed-deg", opts->seed_deg, "Seed configuration (deg; default Kinova's home pose)")->expected(6);
  ik->add_option("--attempts", opts->attempts,
                 "Descents: the first from the seed, the others from seeds drawn within +-0.8 rad of it "
                 "(default 20)");
  ik->add_option("--rng-seed", opts->rng_seed, "Seed of the drawn seeds (default 1)");
  ik->add_flag("--json", opts->json,
               "Print {\"found\":..,\"q_deg\":[..],\"position_error_m\":..,\"orientation_error_rad\":..,...}");
}

}  // namespace sim::cli
