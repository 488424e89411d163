// The controller step: kinematics -> distances -> fields -> damped least squares -> limits.
#include "ivpf/controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

namespace ivpf {

using kinematics::JointVector;

const char* to_string(StepStatus s) noexcept {
  switch (s) {
    case StepStatus::kOk:
      return "ok";
    case StepStatus::kInvalidInput:
      return "invalid input";
    case StepStatus::kInvalidParameters:
      return "invalid parameters";
    case StepStatus::kDistanceFailure:
      return "distance failure";
  }
  return "unknown";
}

bool make_model(const kinematics::Model& robot, const Parameters& params, Model& out,
                const char** error) noexcept {
  const char* msg = validate(params);
  if (error != nullptr) {
    *error = msg;
  }
  if (msg != nullptr) {
    return false;
  }
  out.robot = robot;
  out.params = params;
  return true;
}

Bound bound_of(const geometry::Shape& shape) noexcept {
  if (const auto* sp = std::get_if<geometry::Sphere>(&shape)) {
    return {sp->center, sp->radius};
  }
  if (const auto* c = std::get_if<geometry::Capsule>(&shape)) {
    return {0.5 * (c->a + c->b), 0.5 * (c->b - c->a).norm() + c->radius};
  }
  if (const auto* b = std::get_if<geometry::Box>(&shape)) {
    return {b->center, b->half_extents.norm()};
  }
  const auto* hp = std::get_if<geometry::ConvexHull>(&shape);
  if (hp == nullptr) {
    return {};
  }
  const geometry::ConvexHull& h = *hp;
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < h.count; ++i) {
    c += h.vertices[static_cast<std::size_t>(i)];
  }
  c /= std::max(1, h.count);
  double r = 0.0;
  for (int i = 0; i < h.count; ++i) {
    r = std::max(r, (h.vertices[static_cast<std::size_t>(i)] - c).norm());
  }
  return {c, r + h.radius};
}

namespace {

// The same shape, coefficient for coefficient (what makes a recorded distance reusable).
bool same_shape(const geometry::Shape& x, const geometry::Shape& y) noexcept {
  if (x.index() != y.index()) {
    return false;
  }
  if (const auto* a = std::get_if<geometry::Sphere>(&x)) {
    const auto& b = *std::get_if<geometry::Sphere>(&y);
    return a->center == b.center && a->radius == b.radius;
  }
  if (const auto* a = std::get_if<geometry::Capsule>(&x)) {
    const auto& b = *std::get_if<geometry::Capsule>(&y);
    return a->a == b.a && a->b == b.b && a->radius == b.radius;
  }
  if (const auto* a = std::get_if<geometry::Box>(&x)) {
    const auto& b = *std::get_if<geometry::Box>(&y);
    return a->center == b.center && a->rotation == b.rotation && a->half_extents == b.half_extents;
  }
  const auto* a = std::get_if<geometry::ConvexHull>(&x);
  const auto* b = std::get_if<geometry::ConvexHull>(&y);
  if (a == nullptr || b == nullptr || a->count != b->count || a->radius != b->radius) {
    return false;
  }
  for (int i = 0; i < a->count && i < geometry::kMaxHullVertices; ++i) {
    if (a->vertices[static_cast<std::size_t>(i)] != b->vertices[static_cast<std::size_t>(i)]) {
      return false;
    }
  }
  return true;
}

}  // namespace

const geometry::DistanceResult* PairDistances::find(int body, int obstacle,
                                                    const geometry::Shape& obstacle_shape) const noexcept {
  if (body < 0 || body >= kinematics::kMaxBodies || obstacle < 0 || obstacle >= kMaxObstacles) {
    return nullptr;
  }
  if ((computed[static_cast<std::size_t>(obstacle)] & (1U << body)) == 0U ||
      !same_shape(shape[static_cast<std::size_t>(obstacle)], obstacle_shape)) {
    return nullptr;
  }
  return &result[static_cast<std::size_t>(obstacle * kinematics::kMaxBodies + body)];
}

// Assigning a variant alternative made of fixed-size Eigen members (no allocation, no throwing
// constructor) cannot throw; clang-tidy's analysis cannot see that.
// NOLINTNEXTLINE(bugprone-exception-escape)
void update_link_bodies(const Model& model, Data& data) noexcept {
  data.pairs.clear();  // the bodies move: no recorded distance holds any more
  for (int i = 0; i < model.robot.num_bodies; ++i) {
    const kinematics::LinkBody& b = model.robot.bodies[static_cast<std::size_t>(i)];
    const kinematics::Iso3& f = data.kin.frames[static_cast<std::size_t>(b.link)];
    if (b.shape == kinematics::BodyShape::kCapsule) {
      data.bodies[static_cast<std::size_t>(i)] = geometry::Capsule{f * b.a, f * b.b, b.radius};
    } else {
      data.bodies[static_cast<std::size_t>(i)] =
          geometry::Box{f * b.a, f.linear() * b.rotation, b.half_extents};
    }
    data.body_bounds[static_cast<std::size_t>(i)] = bound_of(data.bodies[static_cast<std::size_t>(i)]);
    data.body_status[static_cast<std::size_t>(i)] = geometry::validate(data.bodies[static_cast<std::size_t>(i)]);
  }
}

namespace {

bool finite(const Vec3& v) { return v.allFinite(); }

bool valid_input(const StepInput& in) noexcept {
  if (!in.q.allFinite() || !finite(in.target.position) ||
      !in.target.orientation.coeffs().allFinite()) {
    return false;
  }
  if (in.num_obstacles < 0 || in.num_obstacles > kMaxObstacles) {
    return false;
  }
  for (int j = 0; j < in.num_obstacles; ++j) {
    if (!in.obstacles[static_cast<std::size_t>(j)].velocity.allFinite()) {
      return false;
    }
  }
  return true;
}

// Scales the whole vector to the speed limits, keeping its direction, then cuts joint speeds
// that would carry a joint past its position limit (minus the margin).
void apply_limits(const Model& model, const JointVector& q, JointVector& qdot,
                  StepOutput& out) noexcept {
  const Parameters& p = model.params;
  // Speed limits first, on the whole vector (direction kept)...
  double scale = 1.0;
  for (int i = 0; i < kinematics::kDof; ++i) {
    double vmax = p.speed_scale * model.robot.limits[static_cast<std::size_t>(i)].max_speed;
    if (p.max_joint_speed > 0.0) {
      vmax = std::min(vmax, p.max_joint_speed);
    }
    const double mag = std::abs(qdot[i]);
    if (mag > vmax) {
      scale = std::min(scale, vmax / mag);
    }
  }
  if (scale < 1.0) {
    qdot *= scale;
    out.limits_mask |= kLimitSpeed;
  }
  out.speed_scale = scale;
  // ...then position limits, joint by joint: the speed towards a limit is at most limit_gain
  // times what is left to it, so a joint slows down exponentially and never passes it.
  out.position_limited_joints = 0;
  for (int i = 0; i < kinematics::kDof; ++i) {
    const kinematics::JointLimit& lim = model.robot.limits[static_cast<std::size_t>(i)];
    if (lim.continuous) {
      continue;
    }
    const double lo = lim.lower + p.joint_margin;
    const double hi = lim.upper - p.joint_margin;
    const double up = p.limit_gain * std::max(0.0, hi - q[i]);
    const double down = -p.limit_gain * std::max(0.0, q[i] - lo);
    const double clipped = std::clamp(qdot[i], down, up);
    if (clipped != qdot[i]) {
      qdot[i] = clipped;
      out.position_limited_joints =
          static_cast<std::uint8_t>(out.position_limited_joints | (1U << i));
      out.limits_mask |= kLimitPosition;
    }
  }
}

int find_obstacle_by_id(const StepInput& in, int id) noexcept {
  for (int j = 0; j < in.num_obstacles; ++j) {
    if (in.obstacles[static_cast<std::size_t>(j)].id == id) {
      return j;
    }
  }
  return -1;
}

// True when the end effector is beyond the wall's slab on the target's side.
bool passed_wall(const Vec3& ee, const Vec3& target, const geometry::Box& box) noexcept {
  int w = 0;
  box.half_extents.minCoeff(&w);
  const Vec3 axis = box.rotation.col(w);
  const double e = axis.dot(ee - box.center);
  const double t = axis.dot(target - box.center);
  return (e > box.half_extents[w] && t > 0.0) || (e < -box.half_extents[w] && t < 0.0);
}

// True when the path a -> b -> c, swept by `radius`, keeps clear of every obstacle but `skip`.
bool legs_clear(const StepInput& in, int skip, const Vec3& a, const Vec3& b, const Vec3& c,
                double radius) noexcept {
  for (int j = 0; j < in.num_obstacles; ++j) {
    if (j == skip) {
      continue;
    }
    const geometry::Shape& s = in.obstacles[static_cast<std::size_t>(j)].shape;
    if (geometry::distance(geometry::Capsule{a, b, radius}, s).distance <= 0.0 ||
        geometry::distance(geometry::Capsule{b, c, radius}, s).distance <= 0.0) {
      return false;
    }
  }
  return true;
}

// The tangential rule of section 2.4 (docs/ivpf.md, "tangential velocity"): starts when a box
// obstacle within tangent_activation of the end effector stands between it and the target
// (wall_separates); ends when the end effector comes within
// tangent_reach of P_tan, when the end effector is no longer on the far side of the wall, or
// when the obstacle is gone.
void update_tangential(const Model& model, Data& data, const StepInput& in, const Vec3& ee) noexcept {
  const Parameters& p = model.params;
  if (!p.tangential || p.vpf) {
    data.reset();
    return;
  }
  if (data.tangential_active) {
    const int j = find_obstacle_by_id(in, data.tangential_obstacle_id);
    const geometry::Box* box =
        j >= 0 ? std::get_if<geometry::Box>(&in.obstacles[static_cast<std::size_t>(j)].shape)
               : nullptr;
    // Once started the mode ends only near P_tan (the paper's rule), or when the end effector
    // has passed the wall to the target's side: it does not stop half-way because the straight
    // segment to the target happens to clear an edge.
    if (box == nullptr || passed_wall(ee, in.target.position, *box) ||
        (ee - data.p_tan).norm() < p.tangent_reach) {
      data.reset();
    } else {
      data.tangential_obstacle = j;
      return;
    }
  }
  for (int j = 0; j < in.num_obstacles; ++j) {
    const Obstacle& ob = in.obstacles[static_cast<std::size_t>(j)];
    const auto* box = std::get_if<geometry::Box>(&ob.shape);
    if (box == nullptr || !wall_separates(ee, in.target.position, *box, p.trigger_margin)) {
      continue;
    }
    const geometry::DistanceResult d = geometry::distance(geometry::Sphere{ee, 0.0}, *box);
    if (d.status != geometry::DistanceStatus::kOk || d.distance > p.tangent_activation) {
      continue;
    }
    std::array<Vec3, 4> cands;
    const int n = tangent_candidates(p, *box, ee, in.target.position, cands);
    if (n == 0) {
      continue;
    }
    // The cheapest tangent point whose two legs (end effector -> P_tan -> target), swept by half
    // the margin, touch no other obstacle; the cheapest one if every side is blocked.
    int pick = 0;
    for (int c = 0; c < n; ++c) {
      if (legs_clear(in, j, ee, cands[static_cast<std::size_t>(c)], in.target.position,
                     0.5 * p.wall_margin)) {
        pick = c;
        break;
      }
    }
    data.tangential_active = true;
    data.tangential_obstacle = j;
    data.tangential_obstacle_id = ob.id;
    data.p_tan = cands[static_cast<std::size_t>(pick)];
    return;
  }
}

}  // namespace

// As update_link_bodies(): only fixed-size Eigen and std::array/variant copies, none of which
// can throw.
// NOLINTNEXTLINE(bugprone-exception-escape)
void step(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept {
  const Parameters& p = model.params;
  out = StepOutput{};
  out.num_obstacles = std::clamp(in.num_obstacles, 0, kMaxObstacles);
  out.min_distance = std::numeric_limits<double>::infinity();
  data.pairs.clear();
  if (!valid_input(in)) {
    out.status = StepStatus::kInvalidInput;
    data.reset();
    return;
  }

  // Kinematics: every frame, the link bodies in world, the tool Jacobian.
  kinematics::forward_kinematics(model.robot, in.q, data.kin);
  update_link_bodies(model, data);
  kinematics::tool_jacobian(data.kin, data.jac_tool);
  const kinematics::Iso3& tool = kinematics::tool_pose(data.kin);
  const Vec3 ee = tool.translation();
  const Vec3 actuator = ee - model.hand_length * tool.linear().col(2);
  out.ee_position = ee;
  out.d0 = (in.target.position - ee).norm();

  // Attraction (eqs. 9-11, or eq. 3 and w = 0 for the plain VPF) and the tangential mode (22).
  Vec3 aim = in.target.position;
  if (p.vpf) {
    out.v_att = p.zeta * (in.target.position - ee);  // eq. (3)
    out.w_att.setZero();                              // eq. (5): VPF has no angular attraction
  } else {
    update_tangential(model, data, in, ee);
    out.v_att = attractive_linear_velocity(p, ee, in.target.position);
    if (data.tangential_active) {
      out.tangential_active = true;
      out.tangential_obstacle = data.tangential_obstacle;
      out.p_tan = data.p_tan;
      out.v_tan = tangential_velocity(p, ee, data.p_tan);
      out.v_att = p.attraction_weight_tangential * out.v_att + out.v_tan;
      aim = data.p_tan;
    }
    out.w_att = attractive_angular_velocity(p, tool.linear(), actuator, aim, in.target);
  }
  kinematics::Twist xdot;
  xdot << out.v_att, out.w_att;
  const DlsResult att =
      p.vpf ? dls_twist_fixed(data.jac_tool, xdot, p.vpf_damping) : dls_twist(p, data.jac_tool, xdot);
  out.qdot_att = att.qdot;
  out.lambda_att = att.lambda;
  out.c_att = att.c;

  // Repulsion (eqs. 12-21, or eqs. 2 and 4), for every (link, obstacle) pair, mapped through the
  // point Jacobian of O_j on that link (section 2.5).
  out.qdot_rep.setZero();
  for (int j = 0; j < out.num_obstacles; ++j) {
    const Obstacle& ob = in.obstacles[static_cast<std::size_t>(j)];
    ObstacleDiagnostics& diag = out.obstacles[static_cast<std::size_t>(j)];
    diag.id = ob.id;
    diag.rho_b = std::numeric_limits<double>::infinity();
    const double rho_0 = p.vpf ? p.rho_01 : range_of_action(p, ob.velocity.norm());
    // The obstacle's share of eqs. (13) and (19)-(21): computed once, for its first pair in range.
    ObstacleMotion motion;
    bool have_motion = false;
    const geometry::DistanceStatus valid = geometry::validate(ob.shape);
    if (valid != geometry::DistanceStatus::kOk) {
      diag.distance_status = valid;  // a broken obstacle is reported and ignored
      out.status = StepStatus::kDistanceFailure;
      continue;
    }
    // Broad phase: bounding-sphere lower bounds, visited nearest first. A body whose bound is
    // beyond both the range of action and the closest pair found so far can change nothing, so
    // its exact distance is not computed (the result is the same as computing them all).
    data.pairs.shape[static_cast<std::size_t>(j)] = ob.shape;
    const Bound ob_bound = bound_of(ob.shape);
    const int nb = model.robot.num_bodies;
    std::array<double, kinematics::kMaxBodies> lower{};
    std::array<int, kinematics::kMaxBodies> order{};
    for (int bi = 0; bi < nb; ++bi) {
      const Bound& bb = data.body_bounds[static_cast<std::size_t>(bi)];
      const double lb = (bb.center - ob_bound.center).norm() - bb.radius - ob_bound.radius;
      int k = bi;
      while (k > 0 && lower[static_cast<std::size_t>(k - 1)] > lb) {
        lower[static_cast<std::size_t>(k)] = lower[static_cast<std::size_t>(k - 1)];
        order[static_cast<std::size_t>(k)] = order[static_cast<std::size_t>(k - 1)];
        --k;
      }
      lower[static_cast<std::size_t>(k)] = lb;
      order[static_cast<std::size_t>(k)] = bi;
    }
    // The closest body of every link (index 1..6) to this obstacle; its result is the one
    // recorded in data.pairs.
    const geometry::DistanceResult* const results =
        &data.pairs.result[static_cast<std::size_t>(j * kinematics::kMaxBodies)];
    std::array<int, kinematics::kDof + 1> link_body{};
    link_body.fill(-1);
    double closest = std::numeric_limits<double>::infinity();
    int closest_link = -1;
    for (int k = 0; k < nb; ++k) {
      const int bi = order[static_cast<std::size_t>(k)];
      if (lower[static_cast<std::size_t>(k)] >= rho_0 && lower[static_cast<std::size_t>(k)] >= closest) {
        break;  // sorted: every remaining body is at least as far
      }
      const geometry::DistanceResult d = data.body_distance(bi, ob.shape);  // ob.shape validated above
      data.pairs.store(bi, j, d);
      if (d.status == geometry::DistanceStatus::kInvalidInput ||
          d.status == geometry::DistanceStatus::kDegenerateInput) {
        diag.distance_status = d.status;
        out.status = StepStatus::kDistanceFailure;
        continue;
      }
      const int link = model.robot.bodies[static_cast<std::size_t>(bi)].link;
      const auto li = static_cast<std::size_t>(link);
      if (link_body[li] < 0 || d.distance < results[link_body[li]].distance) {
        link_body[li] = bi;
      }
      if (d.distance < closest) {
        closest = d.distance;
        closest_link = link;
      }
    }
    for (int link = 1; link <= kinematics::kDof; ++link) {
      const auto li = static_cast<std::size_t>(link);
      if (link_body[li] < 0) {
        continue;
      }
      const geometry::DistanceResult& best = results[link_body[li]];
      const bool is_closest = link == closest_link;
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
        g.dn_do = p.vpf ? Mat3::Zero()
                        : obstacle_direction_jacobian(ob.shape, g.p_j, g.n_hat, g.rho_b);
        if (!p.vpf && !have_motion) {
          motion = obstacle_motion(p, ob.velocity);
          have_motion = true;
        }
        if (p.vpf) {
          terms = vpf_repulsive_field(p, g);
        } else {
          repulsive_field(p, g, in.target.position, motion, terms);
        }
      } else {
        terms.rho_b = best.distance;
        terms.rho_0 = rho_0;
      }
      if (terms.in_range) {
        ++diag.pairs_in_range;
        // The linear rows of the point Jacobian of O_j (kinematics::point_jacobian's top 3 rows,
        // the same columns to the bit), without the angular rows the point solve does not use.
        PointJacobian jv = PointJacobian::Zero();
        for (int c = 0; c < link; ++c) {
          const auto cc = static_cast<std::size_t>(c);
          jv.col(c) = data.kin.axis_world[cc].cross(g.o_j - data.kin.axis_origin[cc]);
        }
        const DlsResult rep = p.vpf ? dls_point_linear_fixed(jv, link, terms.velocity, p.vpf_damping)
                                    : dls_point_linear(p, jv, link, terms.velocity);
        out.qdot_rep += rep.qdot;
        out.max_lambda_rep = std::max(out.max_lambda_rep, rep.lambda);
      }
      if (is_closest) {
        diag.rho_b = best.distance;
        diag.link = link;
        diag.body = link_body[li];
        diag.o_j = g.o_j;
        diag.p_j = g.p_j;
        diag.terms = terms;
      }
    }
    out.min_distance = std::min(out.min_distance, diag.rho_b);
  }

  JointVector qdot = out.qdot_att + out.qdot_rep;
  if (!qdot.allFinite()) {
    out.status = StepStatus::kInvalidInput;
    out.qdot.setZero();
    data.reset();
    return;
  }
  apply_limits(model, in.q, qdot, out);
  out.qdot = qdot;
}

}  // namespace ivpf
