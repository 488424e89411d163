#pragma once
// firmware::cycle::SeparationMonitor: a speed-and-separation monitor in the spirit of ISO/TS 15066,
// independent of the potential field. For every obstacle's closest (link, obstacle) pair:
//
//   S_p(v_r) = S_h + S_r + S_s + C + Z_d + Z_r                         (ISO/TS 15066, eq. 1)
//   S_h = v_h (T_r + T_s),  S_r = v_r T_r,  S_s = v_r^2 / (2 a_s),  T_s = v_r / a_s
//
// v_r: speed of the arm's closest point towards the obstacle under the candidate command,
// v_h: the obstacle's speed towards that point (at least v_h_min). The command is scaled by the
// largest factor in [0, 1] whose v_r keeps S_p(v_r) <= the current separation d; a pair that
// moves apart (v_r <= 0) never limits. The factor only ever scales down (docs/firmware.md).
#include <cstdint>

#include "firmware/cycle/config.hpp"
#include "ivpf/controller.hpp"

namespace firmware::cycle {

struct EnvelopeResult {
  double scale = 1.0;          // applied to the whole command
  double min_margin_m = 0.0;   // min over pairs of d - S_p(v_r) before scaling (inf: no pair)
  int limiting_obstacle = -1;  // index into StepOutput::obstacles of the pair that set scale
  double v_r = 0.0;            // approach speed of that pair before scaling
};

// Largest approach speed v >= 0 with S_p(v) <= d (0 when even v = 0 violates it).
double allowed_approach_speed(const EnvelopeConfig& e, double d, double v_h) noexcept;
// S_p for approach speed v_r >= 0 and obstacle approach speed v_h >= 0.
double protective_distance(const EnvelopeConfig& e, double v_r, double v_h) noexcept;

class SeparationMonitor {
 public:
  // data.kin must hold the forward kinematics at in.q (ivpf::step leaves it there).
  EnvelopeResult evaluate(const EnvelopeConfig& e, const ivpf::Data& data, const ivpf::StepInput& in,
                          const ivpf::StepOutput& out, const kinematics::JointVector& qdot) noexcept;

 private:
};

}  // namespace firmware::cycle
