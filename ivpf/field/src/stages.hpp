#pragma once
// The stages of one control cycle, in the order of the paper's section 2 (docs/ivpf.md, "One
// cycle"). ivpf::step (IVPF) and ivpf::step_vpf (the plain VPF baseline) in controller.cpp are
// two short sequences of them. Internal to the library: callers use step() and step_vpf().
//
//   stage                                        file
//   input check, kinematics, link bodies, J      controller.cpp, broad_phase.cpp
//   tangential rules, eq. (22) (IVPF)            tangential.cpp
//   attraction, eqs. (9)-(11) or (3), its DLS    attraction.cpp (fields: attractive_field.cpp)
//   repulsion, eqs. (12)-(21) or (2) and (4):    repulsion.cpp (fields: repulsive_field.cpp)
//     broad phase, exact distances per link      broad_phase.cpp
//     point DLS per (link, obstacle) pair        damped_least_squares.cpp
//   sum, speed and position limits               limits.cpp
//
// Every stage takes the model, the cycle's scratch and the input by reference and writes its
// results into StepOutput (or Data); none passes a small Eigen value across a function boundary
// by value beyond what the field and DLS functions already did (docs/performance.md, "memory
// round trips").
#include <array>

#include "ivpf/controller.hpp"

namespace ivpf::stages {

// --- broad_phase.cpp ---------------------------------------------------------------------------
// The closest body of every link (1..6) to one obstacle, and which link is the closest of all.
struct NearestLinks {
  std::array<int, kinematics::kDof + 1> body{};  // index into Model::robot.bodies; -1: not measured
  int closest_link = -1;                         // -1: no body measured
};
// Obstacle j (its shape validated) against the link bodies, nearest bounding sphere first: a body
// whose bound is beyond both rho_0 and the closest pair found so far, or (a validated body) not
// nearer than its own link's closest body so far (by its bounding sphere, or for a capsule beside
// an obstacle box by their slabs), is not measured (the result is the same as measuring them
// all). Every exact distance it does compute is recorded in data.pairs; a failed one is reported
// in diag.distance_status and `status` and left out.
void nearest_links(const Model& model, Data& data, int j, const geometry::Shape& shape,
                   double rho_0, ObstacleDiagnostics& diag, StepStatus& status,
                   NearestLinks& out) noexcept;

// --- tangential.cpp ----------------------------------------------------------------------------
// The tangential mode of section 2.4 (docs/ivpf.md, "tangential velocity"): its start and end
// rules on data's cross-cycle state; while it is on, P_tan and v_tan (eq. 22) into `out`.
void tangential_mode(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept;

// --- attraction.cpp ----------------------------------------------------------------------------
// IVPF: v_att (9)-(10), weighted and plus v_tan while the tangential mode is on, w_att (11) aimed
// at the target or P_tan; qdot_att by the adaptive DLS (24)-(26).
void attraction(const Model& model, const Data& data, const StepInput& in, StepOutput& out) noexcept;
// VPF: v_att (3), w_att = 0 (5); qdot_att by the fixed-damping DLS (7)-(8).
void attraction_vpf(const Model& model, const Data& data, const StepInput& in, StepOutput& out) noexcept;

// --- repulsion.cpp -----------------------------------------------------------------------------
// For every obstacle: rho_0, the nearest links, the field at each link's closest pair in range
// mapped through the linear rows of its point Jacobian (section 2.5), the diagnostics.
// IVPF: rho_0 (21), the improved field (12)-(20), adaptive DLS.
void repulsion(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept;
// VPF: rho_0 = rho_01, the field (2) and (4), fixed-damping DLS.
void repulsion_vpf(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept;

// --- limits.cpp --------------------------------------------------------------------------------
// qdot = qdot_att + qdot_rep, scaled to the speed limits (direction kept), then cut joint by joint
// at the position limits (minus the margin). A non-finite sum gives kInvalidInput, a zero command
// and the tangential mode reset.
void limit_command(const Model& model, Data& data, const StepInput& in, StepOutput& out) noexcept;

}  // namespace ivpf::stages
