#include "firmware/cycle/telemetry.hpp"

namespace firmware::cycle {

void write_csv_header(std::FILE* f) noexcept {
  std::fputs(
      "cycle,t_us,t,state,cause,q1,q2,q3,q4,q5,q6,v1,v2,v3,v4,v5,v6,qd_ivpf1,qd_ivpf2,qd_ivpf3,qd_ivpf4,qd_ivpf5,qd_ivpf6,"
      "qd1,qd2,qd3,qd4,qd5,qd6,envelope_scale,envelope_margin,min_distance,d0,obstacles,stale,step_status,"
      "wake_late_us,feedback_us,step_us,sync_to_command_us,safety,safety_constraints,route\n",
      f);
}

void write_csv_record(std::FILE* f, const CycleRecord& r) noexcept {
  std::fprintf(f, "%llu,%llu,%.6f,%u,%u", static_cast<unsigned long long>(r.cycle),
               static_cast<unsigned long long>(r.t_us), r.t_s, r.state, r.cause);
  for (double v : r.q) std::fprintf(f, ",%.9g", v);
  for (double v : r.v) std::fprintf(f, ",%.9g", v);
  for (double v : r.qdot_ivpf) std::fprintf(f, ",%.9g", v);
  for (double v : r.qdot_cmd) std::fprintf(f, ",%.9g", v);
  std::fprintf(f, ",%.6g,%.6g,%.6g,%.6g,%u,%u,%u,%d,%d,%d,%d,%u,%u,%u\n", r.envelope_scale, r.envelope_margin_m,
               r.min_distance_m, r.d0_m, r.obstacles, r.stale, r.step_status, r.wake_late_us, r.feedback_us,
               r.step_us, r.sync_to_command_us, r.safety, r.safety_constraints, r.route);
}

}  // namespace firmware::cycle
