// can::Cia402Drive's cyclic part: feedback, EMCY, the power state machine, the per-cycle
// process() and on_frame() (docs/can.md). Its bring-up steps are in drive_config.cpp.
#include "can/master/master.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace can::master {

namespace {
constexpr std::uint16_t kEnableIpMode = 0x0010;  // controlword bit 4 in interpolated position mode
}  // namespace

// ---- Cia402Drive -------------------------------------------------------------------------------

Cia402Drive::Cia402Drive(const DriveConfig& cfg) noexcept : cfg_{cfg}, plan_{make_config_plan(cfg)} {
  // Configured units hold from the start; read ones replace them when the configuration ends.
  if (!co::units_of(cfg_.factor, units_)) {
    units_ = {};
  }
}

void Cia402Drive::set_link(LinkFault f) noexcept {
  if (f != LinkFault::kNone && link_ != f) {
    ++counters_.link_faults;
  }
  link_ = f;
}

int Cia402Drive::emcy_count() const noexcept { return emcy_n_; }

const EmcyRecord& Cia402Drive::emcy(int i) const noexcept {
  const int k = ((emcy_head_ - i) % kEmcyHistory + kEmcyHistory) % kEmcyHistory;
  return emcy_hist_[static_cast<std::size_t>(k)];
}

void Cia402Drive::on_emcy(const co::Emcy& e, std::uint64_t now_us) noexcept {
  const bool reset = e.code == co::emcy::kNoError;  // "error reset or no error" (CiA 301)
  if (reset) {
    ++counters_.emcy_resets;
  } else {
    ++counters_.emcy;
  }
  if (emcy_n_ > 0) {
    EmcyRecord& newest = emcy_hist_[static_cast<std::size_t>(emcy_head_)];
    if (newest.code == e.code && newest.error_register == e.error_register) {
      ++newest.repeats;  // the same condition again: one record, counted
      newest.t_us = now_us;
      return;
    }
  }
  emcy_head_ = (emcy_head_ + 1) % kEmcyHistory;
  emcy_hist_[static_cast<std::size_t>(emcy_head_)] = {e.code, e.error_register, 0, now_us};
  if (emcy_n_ < kEmcyHistory) {
    ++emcy_n_;
  }
  last_emcy_ = e.code;  // 0 after a reset: no active error
}

bool Cia402Drive::send(co::FrameSink& out, const co::Frame& f) noexcept {
  if (out.send(f)) {
    return true;
  }
  ++counters_.send_failures;
  return false;
}

void Cia402Drive::note_sync(std::uint64_t /*now_us*/) noexcept {
  if (phase_ == DrivePhase::kRunning) {
    tpdo_due_ = true;
    tpdo2_due_ = cfg_.velocity_feedback == VelocityFeedback::kVelocityActual;
  }
}

bool Cia402Drive::awaiting_reply() const noexcept {
  switch (phase_) {
    case DrivePhase::kResetting:
    case DrivePhase::kStarting: return true;
    case DrivePhase::kConfiguring: return sdo_outstanding_;
    case DrivePhase::kRunning: return ((tpdo_due_ || tpdo2_due_) && !lost()) || sdo_outstanding_;
    default: return false;
  }
}

hal::DriveState Cia402Drive::state() const noexcept {
  if (lost()) {
    return hal::DriveState::kLost;
  }
  if (phase_ != DrivePhase::kRunning || tpdo_us_ == 0 || check_ != StartCheck::kDone) {
    return hal::DriveState::kUnknown;  // not brought up, no state reported, or the start-up check
  }
  if (following_fault_) {
    return hal::DriveState::kFault;  // the master's own following-error supervision (CSP/IP)
  }
  return co::decode_state(statusword_);
}

hal::JointFeedback Cia402Drive::feedback(std::uint64_t now_us) const noexcept {
  hal::JointFeedback fb;
  fb.position_rad = static_cast<double>(position_) * units_.position_rad;
  fb.velocity_rad_s = feedback_velocity();
  fb.state = state();
  fb.statusword = statusword_;
  fb.last_emcy = last_emcy_;
  fb.link = link_fault();
  fb.stamp_us = tpdo_us_;
  fb.fresh = !lost() && !frozen_ && tpdo_us_ != 0 && now_us >= tpdo_us_ &&
             now_us - tpdo_us_ <= cfg_.feedback_timeout_us;
  return fb;
}

double Cia402Drive::feedback_velocity() const noexcept {
  return cfg_.velocity_feedback == VelocityFeedback::kVelocityActual
             ? static_cast<double>(velocity32_) * units_.velocity_rad_s
             : static_cast<double>(velocity_) * units_.velocity16_rad_s;
}

void Cia402Drive::set_target_velocity(double rad_s) noexcept {
  bool ok = true;
  target_ = units_.velocity_rad_s > 0.0 ? co::to_i32(rad_s, units_.velocity_rad_s, ok) : 0;
  target_rad_s_ = std::isfinite(rad_s) ? rad_s : 0.0;
  if (!std::isfinite(rad_s)) {
    target_ = 0;
  }
  if (!ok) {
    ++counters_.rejected_commands;
  }
}

void Cia402Drive::request(hal::DriveRequest r) noexcept {
  switch (r) {
    case hal::DriveRequest::kEnable: goal_ = Goal::kEnabled; break;
    case hal::DriveRequest::kQuickStop: goal_ = Goal::kQuickStop; break;
    case hal::DriveRequest::kDisable: goal_ = Goal::kDisabled; break;
    case hal::DriveRequest::kFaultReset:
      fault_reset_pending_ = true;
      following_fault_ = false;
      // The explicit recovery of a drive that left the master's control (NMT state, bit 9) or
      // whose bring-up failed is a new bring-up, from reset communication.
      if (link_ != LinkFault::kNone || phase_ == DrivePhase::kFailed) {
        rebring_up_ = true;
      }
      break;
  }
}

std::uint16_t Cia402Drive::next_controlword() noexcept {
  const hal::DriveState s = co::decode_state(statusword_);
  if (s == hal::DriveState::kFault || s == hal::DriveState::kFaultReactionActive) {
    if (fault_reset_pending_ && s == hal::DriveState::kFault) {
      // Fault reset is the rising edge of bit 7: alternate until the drive leaves Fault.
      return (controlword_ & co::cw::kFaultReset) != 0 ? co::cw::kDisableVoltage
                                                            : co::cw::kFaultReset;
    }
    return co::cw::kDisableVoltage;
  }
  if (tpdo_us_ != 0) {
    fault_reset_pending_ = false;  // a reported state that is no Fault: the reset is done (or moot)
  }
  switch (goal_) {
    case Goal::kEnabled:
      if (following_fault_) {
        return co::cw::kQuickStop;
      }
      if (cfg_.mode == OperatingMode::kInterpolatedPosition && s == hal::DriveState::kOperationEnabled) {
        return static_cast<std::uint16_t>(co::cw::kEnableOperation | kEnableIpMode);
      }
      return co::next_enable_command(s);
    case Goal::kQuickStop: return co::cw::kQuickStop;
    case Goal::kDisabled: break;
  }
  return co::cw::kDisableVoltage;
}

std::int32_t Cia402Drive::position_setpoint(bool drive_it) noexcept {
  // CSP/IP: the velocity command integrated over the SYNC period into the position set-point;
  // while not driven the set-point is the actual position, so enabling never jumps.
  // With setpoint_accel_rad_s2 the set-point's speed ramps towards the command within the drive's
  // acceleration, so a drive that follows its set-point never falls v^2/2a behind a step.
  const double actual = static_cast<double>(position_);
  const double dt = static_cast<double>(cfg_.cycle_us) * 1e-6;
  if (!drive_it || units_.position_rad <= 0.0) {
    setpoint_ = actual;
    setpoint_rad_s_ = 0.0;
    driven_ = false;
  } else {
    if (!driven_) {
      setpoint_ = actual;  // the first driven SYNC starts from where the joint is, at its speed
      setpoint_rad_s_ = feedback_velocity();
      driven_ = true;
    }
    double v = target_rad_s_;
    if (cfg_.setpoint_accel_rad_s2 > 0.0) {
      const double dv = cfg_.setpoint_accel_rad_s2 * dt;
      v = std::fmax(setpoint_rad_s_ - dv, std::fmin(setpoint_rad_s_ + dv, v));
    }
    setpoint_rad_s_ = v;
    setpoint_ += v * dt / units_.position_rad;
    if (std::fabs(setpoint_ - actual) * units_.position_rad > cfg_.following_error_rad && !following_fault_) {
      following_fault_ = true;  // state() reports Fault until a fault reset
      ++counters_.following_errors;
      setpoint_ = actual;
      setpoint_rad_s_ = 0.0;
    }
  }
  constexpr double kMax = 2147483647.0;
  return static_cast<std::int32_t>(std::lround(std::fmax(-kMax, std::fmin(kMax, setpoint_))));
}

void Cia402Drive::process(std::uint64_t now_us, co::FrameSink& out) noexcept {
  if (rebring_up_) {
    const bool reset_pending = fault_reset_pending_;
    start(now_us);
    fault_reset_pending_ = reset_pending;
  }
  // Monitoring first: heartbeat consumer and feedback freshness.
  if (heartbeat_seen_ && !lost_ && now_us > heartbeat_us_ && now_us - heartbeat_us_ > cfg_.heartbeat_timeout_us) {
    lost_ = true;
    ++counters_.heartbeat_timeouts;
  }
  const bool fresh = !lost() && !frozen_ && tpdo_us_ != 0 && now_us >= tpdo_us_ &&
                     now_us - tpdo_us_ <= cfg_.feedback_timeout_us;
  if (was_fresh_ && !fresh) {
    ++counters_.feedback_timeouts;
  }
  was_fresh_ = fresh;

  switch (phase_) {
    case DrivePhase::kFailed:
      if (rollback_pending_ && send(out, co::encode_nmt(co::NmtCommand::kResetCommunication, cfg_.node))) {
        rollback_pending_ = false;
        ++counters_.rollbacks;
      }
      return;
    case DrivePhase::kIdle:
      return;
    case DrivePhase::kResetting:
    case DrivePhase::kStarting: {
      const bool resetting = phase_ == DrivePhase::kResetting;
      const std::uint32_t timeout = resetting ? cfg_.boot_timeout_us : cfg_.heartbeat_timeout_us;
      if (!send_pending_ && now_us - phase_since_us_ > timeout) {
        if (++tries_ > cfg_.boot_retries) {
          fail(resetting ? BringUpError::Kind::kNoBootUp : BringUpError::Kind::kNoOperational, 0);
          return;
        }
        send_pending_ = true;
      }
      if (send_pending_) {
        const co::NmtCommand cmd = resetting ? co::NmtCommand::kResetCommunication : co::NmtCommand::kStart;
        if (send(out, co::encode_nmt(cmd, cfg_.node))) {
          send_pending_ = false;
          phase_since_us_ = now_us;
        }
      }
      return;
    }
    case DrivePhase::kConfiguring: {
      const ConfigStep& st = plan_.steps[static_cast<std::size_t>(sdo_index_)];
      if (sdo_outstanding_ && now_us - sdo_sent_us_ > cfg_.sdo_timeout_us) {
        ++counters_.sdo_timeouts;
        sdo_outstanding_ = false;
        if (++tries_ > cfg_.sdo_retries) {
          send(out, co::encode_sdo_request(cfg_.node, {co::SdoKind::kAbort, st.index, st.subindex,
                                                       co::abort_code::kTimeout, 0}));
          fail(BringUpError::Kind::kSdoTimeout, co::abort_code::kTimeout);
          return;
        }
      }
      if (!sdo_outstanding_) {
        const bool upload = st.kind == co::SdoKind::kUploadRequest;
        const co::Sdo req{st.kind, st.index, st.subindex, upload ? 0 : st.value, upload ? std::uint8_t{0} : st.size};
        if (send(out, co::encode_sdo_request(cfg_.node, req))) {
          sdo_outstanding_ = true;
          sdo_sent_us_ = now_us;
        }
      }
      return;
    }
    case DrivePhase::kRunning: {
      start_check_process(now_us, out);
      if (phase_ != DrivePhase::kRunning) {
        return;  // the start-up check failed the bring-up
      }
      controlword_ = next_controlword();
      const bool drive_it = goal_ == Goal::kEnabled && state() == hal::DriveState::kOperationEnabled && fresh;
      sent_rad_s_ = drive_it ? target_rad_s_ : 0.0;
      if (position_mode(cfg_.mode)) {
        sent_target_ = position_setpoint(drive_it);
      } else {
        sent_target_ = drive_it ? target_ : 0;
      }
      send(out, co::encode_rpdo1(cfg_.node, {controlword_, sent_target_}));
      return;
    }
  }
}

namespace {
// A decoder's answer on a frame of this node: true (and counted) when the frame is malformed.
bool malformed(co::Status decoded, std::uint32_t& bad_frames) noexcept {
  if (decoded == co::Status::kOk) return false;
  ++bad_frames;
  return true;
}
}  // namespace

bool Cia402Drive::on_frame(const co::Frame& f, std::uint64_t now_us) noexcept {
  const std::uint32_t n = cfg_.node;
  if (f.is_error() || f.is_extended()) {
    return false;
  }
  if (f.id == co::kHeartbeatBase + n) {
    co::Heartbeat hb{};
    if (malformed(co::decode_heartbeat(f, hb), counters_.bad_frames)) return true;
    if (hb.state == co::NmtState::kBootUp) {
      if (phase_ == DrivePhase::kResetting) {
        phase_ = DrivePhase::kConfiguring;
        sdo_index_ = 0;
        sdo_outstanding_ = false;
        tries_ = 0;
      } else if (phase_ == DrivePhase::kConfiguring || phase_ == DrivePhase::kStarting ||
                 phase_ == DrivePhase::kRunning) {
        ++counters_.unexpected_bootups;
        start(now_us);
        phase_ = DrivePhase::kConfiguring;
        send_pending_ = false;
      }
      nmt_state_ = hb.state;
      heartbeat_seen_ = false;
      return true;
    }
    heartbeat_us_ = now_us;
    heartbeat_seen_ = true;
    lost_ = false;
    nmt_state_ = hb.state;
    if (phase_ == DrivePhase::kStarting && hb.state == co::NmtState::kOperational) {
      phase_ = DrivePhase::kRunning;
    } else if (phase_ == DrivePhase::kRunning && hb.state != co::NmtState::kOperational) {
      // The drive left Operational on its own (its 0x1029 reaction, a local NMT command, another
      // master): no PDOs flow any more; it stays lost until an explicit recovery re-brings it up.
      set_link(hb.state == co::NmtState::kStopped ? LinkFault::kStopped : LinkFault::kPreOperational);
    }
    return true;
  }
  if (f.id == co::kSdoTxBase + n) {
    std::uint8_t node = 0;
    co::Sdo s{};
    if (malformed(co::decode_sdo_response(f, node, s), counters_.bad_frames)) {
      if (phase_ == DrivePhase::kConfiguring && sdo_outstanding_) {
        sdo_outstanding_ = false;
        fail(BringUpError::Kind::kBadResponse, co::abort_code::kBadCommand);
      }
      return true;
    }
    on_sdo(s, now_us);
    return true;
  }
  const bool standard = cfg_.velocity_feedback == VelocityFeedback::kVelocityActual;
  if (standard && f.id == co::kTpdo2Base + n) {
    std::uint8_t node = 0;
    co::Tpdo2 p{};
    if (malformed(co::decode_tpdo2(f, node, p), counters_.bad_frames)) return true;
    velocity32_ = p.velocity;
    tpdo2_due_ = false;
    return true;
  }
  if (f.id == co::kTpdo1Base + n) {
    std::uint8_t node = 0;
    co::Tpdo1 p{};
    const co::Status st = standard ? co::decode_tpdo1_standard(f, node, p) : co::decode_tpdo1(f, node, p);
    if (malformed(st, counters_.bad_frames)) return true;
    const bool moving_cmd = std::fabs(sent_rad_s_) >= cfg_.frozen_min_speed_rad_s;
    if (tpdo_us_ != 0 && moving_cmd && p.position == position_ &&
        co::decode_state(p.statusword) == hal::DriveState::kOperationEnabled) {
      if (++frozen_count_ >= cfg_.frozen_cycles && !frozen_) {
        frozen_ = true;
        ++counters_.frozen_feedback;
      }
    } else if (p.position != position_) {
      frozen_count_ = 0;
      frozen_ = false;
    }
    statusword_ = p.statusword;
    position_ = p.position;
    velocity_ = p.velocity;
    tpdo_us_ = now_us;
    tpdo_due_ = false;
    if (phase_ == DrivePhase::kStarting) {
      phase_ = DrivePhase::kRunning;  // PDOs flow only in Operational
    }
    if (phase_ == DrivePhase::kRunning && check_ != StartCheck::kDone) {
      start_check_tpdo(p.statusword);
    }
    // Statusword bit 9 (remote): 0 means the drive takes no commands from the bus.
    if (phase_ == DrivePhase::kRunning) {
      if ((p.statusword & co::sw::kRemote) == 0) {
        set_link(LinkFault::kNotRemote);
      } else if (link_ == LinkFault::kNotRemote) {
        set_link(LinkFault::kNone);  // back under bus control: nothing else was lost
      }
    }
    return true;
  }
  if (f.id == co::kEmcyBase + n) {
    co::Emcy e{};
    if (malformed(co::decode_emcy(f, e), counters_.bad_frames)) return true;
    on_emcy(e, now_us);
    return true;
  }
  return false;
}

}  // namespace can::master
