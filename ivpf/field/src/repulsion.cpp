// The repulsion stage of the step: for every obstacle, the field at the closest pair of each link
// in range, mapped through the point Jacobian of O_j on that link (section 2.5). One loop for both
// methods; what differs (rho_0, the field, the damping) is the Field policy's (the fields
// themselves: repulsive_field.cpp).
#include <algorithm>
#include <limits>

#include "ivpf/controller.hpp"
#include "point_solve.hpp"
#include "repulsive_field_kernel.hpp"
#include "stages.hpp"

namespace ivpf::stages {
namespace {

// IVPF: rho_0 by eq. (21), the improved field (12)-(20), the adaptive DLS (24)-(26).
class IvpfField {
 public:
  IvpfField(const Parameters& p, const Vec3& target) noexcept : p_(p), target_(target) {}
  double range(const Obstacle& ob) noexcept {
    have_motion_ = false;
    return range_of_action(p_, ob.velocity.norm());
  }
  void terms(const Obstacle& ob, RepulsiveGeometry& g, RepulsiveTerms& out) noexcept {
    field_kernel::direction_jacobian(ob.shape, g.p_j, g.n_hat, g.rho_b, g.dn_do);  // built in place
    // The obstacle's share of eqs. (13) and (19)-(21): computed once, for its first pair in range.
    if (!have_motion_) {
      motion_ = obstacle_motion(p_, ob.velocity);
      have_motion_ = true;
    }
    field_kernel::repulsive_terms(p_, g, target_, motion_, out);
  }
  [[nodiscard]] DlsResult solve(const PointJacobian& jv, int link, const Vec3& v) const noexcept {
    return point_solve::adaptive(p_, jv, link, v);
  }

 private:
  const Parameters& p_;
  const Vec3& target_;
  ObstacleMotion motion_;
  bool have_motion_ = false;
};

// VPF: rho_0 = rho_01, the field (2) and (4), fixed damping (7)-(8).
class VpfField {
 public:
  explicit VpfField(const Parameters& p) noexcept : p_(p) {}
  [[nodiscard]] double range(const Obstacle& /*ob*/) const noexcept { return p_.rho_01; }
  void terms(const Obstacle& /*ob*/, RepulsiveGeometry& g, RepulsiveTerms& out) const noexcept {
    g.dn_do = Mat3::Zero();
    out = vpf_repulsive_field(p_, g);
  }
  [[nodiscard]] DlsResult solve(const PointJacobian& jv, int link, const Vec3& v) const noexcept {
    return point_solve::fixed(jv, link, v, p_.vpf_damping);
  }

 private:
  const Parameters& p_;
};

// acc += q for the first `link` joints, one scalar each. The point solve writes q one joint at a
// time; the whole vector read back in packets waited for those stores (a store-forwarding stall
// per pair), and so did a loop, which GCC vectorised. The cases fall through, so no two additions
// share a block to be paired. The rest of q is +0, and acc (from +0, never -0) is unchanged by
// adding it: the sum is the one of acc += q.
[[gnu::always_inline]] inline void add_link_joints(int link, const kinematics::JointVector& q,
                                                   kinematics::JointVector& acc) noexcept {
  switch (link) {
    case 6:
      acc[5] += q[5];
      [[fallthrough]];
    case 5:
      acc[4] += q[4];
      [[fallthrough]];
    case 4:
      acc[3] += q[3];
      [[fallthrough]];
    case 3:
      acc[2] += q[2];
      [[fallthrough]];
    case 2:
      acc[1] += q[1];
      [[fallthrough]];
    case 1:
      acc[0] += q[0];
      break;
    default:
      break;
  }
}

template <class Field>
void repulse(const Model& model, Data& data, const StepInput& in, StepOutput& out, Field& field) noexcept {
  out.qdot_rep.setZero();
  for (int j = 0; j < out.num_obstacles; ++j) {
    const Obstacle& ob = in.obstacles[static_cast<std::size_t>(j)];
    ObstacleDiagnostics& diag = out.obstacles[static_cast<std::size_t>(j)];
    diag.id = ob.id;
    diag.rho_b = std::numeric_limits<double>::infinity();
    const double rho_0 = field.range(ob);
    const geometry::DistanceStatus valid = geometry::validate(ob.shape);
    if (valid != geometry::DistanceStatus::kOk) {
      diag.distance_status = valid;  // a broken obstacle is reported and ignored
      out.status = StepStatus::kDistanceFailure;
      continue;
    }
    NearestLinks near;
    nearest_links(model, data, j, ob.shape, rho_0, diag, out.status, near);
    const geometry::DistanceResult* const results =
        &data.pairs.result[static_cast<std::size_t>(j * kinematics::kMaxBodies)];
    for (int link = 1; link <= kinematics::kDof; ++link) {
      const auto li = static_cast<std::size_t>(link);
      if (near.body[li] < 0) {
        continue;
      }
      const geometry::DistanceResult& best = results[near.body[li]];
      const bool is_closest = link == near.closest_link;
      if (!(best.distance < rho_0) && !is_closest) {
        continue;
      }
      RepulsiveGeometry g;
      g.o_j = best.point_a;
      g.p_j = best.point_b;
      g.n_hat = -best.normal;
      g.rho_b = best.distance;
      RepulsiveTerms terms;
      if (best.distance < rho_0) {
        field.terms(ob, g, terms);
      } else {
        terms.rho_b = best.distance;
        terms.rho_0 = rho_0;
      }
      if (terms.in_range) {
        ++diag.pairs_in_range;
        // The linear rows of the point Jacobian of O_j (kinematics::point_jacobian's top 3 rows,
        // the same columns to the bit), without the angular rows the point solve does not use.
        // The columns beyond the link are zeroed one by one: PointJacobian::Zero() became a
        // `rep stos` of 144 bytes per pair, whose start-up cost showed in the profile.
        PointJacobian jv;
        for (int c = 0; c < link; ++c) {
          const auto cc = static_cast<std::size_t>(c);
          jv.col(c) = data.kin.axis_world[cc].cross(g.o_j - data.kin.axis_origin[cc]);
        }
        for (int c = link; c < kinematics::kDof; ++c) {
          jv.col(c).setZero();
        }
        const DlsResult rep = field.solve(jv, link, terms.velocity);
        add_link_joints(link, rep.qdot, out.qdot_rep);
        out.max_lambda_rep = std::max(out.max_lambda_rep, rep.lambda);
      }
      if (is_closest) {
        diag.rho_b = best.distance;
        diag.link = link;
        diag.body = near.body[li];
        diag.o_j = g.o_j;
        diag.p_j = g.p_j;
        diag.terms = terms;
      }
    }
    out.min_distance = std::min(out.min_distance, diag.rho_b);
  }
}

}  // namespace

// As ivpf::step(): only fixed-size Eigen and std::array/variant copies, none of which can throw.
// NOLINTNEXTLINE(bugprone-exception-escape)
void repulsion(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept {
  IvpfField field(model.params, in.target.position);
  repulse(model, data, in, out, field);
}

// NOLINTNEXTLINE(bugprone-exception-escape): see repulsion().
void repulsion_vpf(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept {
  VpfField field(model.params);
  repulse(model, data, in, out, field);
}

}  // namespace ivpf::stages
