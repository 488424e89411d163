// When the executive's loop ends (firmware/executive/exit_policy.hpp).
#include "firmware/executive/exit_policy.hpp"

#include "hal/base/enum_names.hpp"

namespace firmware::executive {

using cycle::State;

const char* to_string(ExitReason r) noexcept {
  static constexpr hal::EnumNames<ExitReason::kFaultStop> kNames{
      "running", "start refused", "operator quit", "duration reached", "start-up limit reached",
      "arrived and settled", "latched fault stop"};
  return kNames.name(r);
}

ExitReason ExitWatch::check(const ExitInputs& in) noexcept {
  const auto since_s = [&in](std::uint64_t t_us) {
    return in.now_us > t_us ? static_cast<double>(in.now_us - t_us) * 1e-6 : 0.0;
  };
  if (in.state == State::kStartFailed) return ExitReason::kStartFailed;
  if (in.quit) return ExitReason::kOperatorQuit;
  if (policy_.duration_s > 0.0 && in.control_time_s >= policy_.duration_s) return ExitReason::kDuration;
  if (policy_.startup_limit_s > 0.0 && in.state == State::kStartup && since_s(in.started_us) > policy_.startup_limit_s) {
    return ExitReason::kStartupLimit;
  }
  if (policy_.on_arrival && in.arrived) {
    if (arrived_at_us_ == 0) arrived_at_us_ = in.now_us;
    if (since_s(arrived_at_us_) >= policy_.settle_s) return ExitReason::kArrived;
  }
  if (policy_.fault_stop_linger_s >= 0.0 && in.state == State::kStopped && since_s(in.fault_us) > policy_.fault_stop_linger_s) {
    return ExitReason::kFaultStop;
  }
  return ExitReason::kNone;
}

int exit_status(ExitReason r, State s) noexcept {
  if (r == ExitReason::kStartFailed) return 1;
  if (s == State::kStopped || s == State::kStopping) return 3;
  return 0;
}

}  // namespace firmware::executive
