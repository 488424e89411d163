#include "can/master.hpp"

#include <cmath>

namespace can {

const char* to_string(DrivePhase p) noexcept {
  switch (p) {
    case DrivePhase::kIdle: return "idle";
    case DrivePhase::kResetting: return "resetting";
    case DrivePhase::kConfiguring: return "configuring";
    case DrivePhase::kStarting: return "starting";
    case DrivePhase::kRunning: return "running";
    case DrivePhase::kFailed: return "failed";
  }
  return "?";
}

// ---- Cia402Drive -------------------------------------------------------------------------------

void Cia402Drive::start(std::uint64_t now_us) noexcept {
  phase_ = DrivePhase::kResetting;
  phase_since_us_ = now_us;
  tries_ = 0;
  send_pending_ = true;
  sdo_outstanding_ = false;
  sdo_index_ = 0;
  last_abort_ = 0;
  statusword_ = 0;
  tpdo_us_ = 0;
  tpdo_due_ = false;
  was_fresh_ = false;
  frozen_ = false;
  frozen_count_ = 0;
  heartbeat_seen_ = false;
  lost_ = false;
  fault_reset_pending_ = false;
}

Cia402Drive::SdoStep Cia402Drive::step(int i) const noexcept {
  using co::SdoKind;
  namespace obj = cia402::obj;
  switch (i) {
    case 0:
      return {SdoKind::kDownloadRequest, obj::kModesOfOperation, 0,
              static_cast<std::uint8_t>(cia402::kModeCyclicSyncVelocity), 1};
    case 1:
      return {SdoKind::kDownloadRequest, obj::kCyclePeriod, 0, cfg_.cycle_us, 4};
    case 2:
      return {SdoKind::kDownloadRequest, obj::kProducerHeartbeat, 0, cfg_.producer_heartbeat_ms, 2};
    case 3:
      return {SdoKind::kDownloadRequest, obj::kConsumerHeartbeat, 1,
              (static_cast<std::uint32_t>(cfg_.master_node) << 16) | cfg_.consumer_heartbeat_ms, 4};
    default:
      return {SdoKind::kUploadRequest, obj::kModesDisplay, 0,
              static_cast<std::uint8_t>(cia402::kModeCyclicSyncVelocity), 1};
  }
}

bool Cia402Drive::send(FrameSink& out, const Frame& f) noexcept {
  if (out.send(f)) {
    return true;
  }
  ++counters_.send_failures;
  return false;
}

void Cia402Drive::note_sync(std::uint64_t /*now_us*/) noexcept {
  if (phase_ == DrivePhase::kRunning) {
    tpdo_due_ = true;
  }
}

bool Cia402Drive::awaiting_reply() const noexcept {
  switch (phase_) {
    case DrivePhase::kResetting:
    case DrivePhase::kStarting: return true;
    case DrivePhase::kConfiguring: return sdo_outstanding_;
    case DrivePhase::kRunning: return tpdo_due_ && !lost_;
    default: return false;
  }
}

hal::DriveState Cia402Drive::state() const noexcept {
  if (lost_) {
    return hal::DriveState::kLost;
  }
  if (phase_ != DrivePhase::kRunning || tpdo_us_ == 0) {
    return hal::DriveState::kUnknown;
  }
  return cia402::decode_state(statusword_);
}

hal::JointFeedback Cia402Drive::feedback(std::uint64_t now_us) const noexcept {
  hal::JointFeedback fb;
  fb.position_rad = static_cast<double>(position_) * map::kPositionUnitRad;
  fb.velocity_rad_s = static_cast<double>(velocity_) * map::kVelocity16UnitRadS;
  fb.state = state();
  fb.statusword = statusword_;
  fb.last_emcy = last_emcy_;
  fb.stamp_us = tpdo_us_;
  fb.fresh = !lost_ && !frozen_ && tpdo_us_ != 0 && now_us >= tpdo_us_ && now_us - tpdo_us_ <= cfg_.feedback_timeout_us;
  return fb;
}

void Cia402Drive::set_target_velocity(double rad_s) noexcept {
  bool ok = true;
  target_ = map::to_i32(rad_s, map::kVelocityUnitRadS, ok);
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
    case hal::DriveRequest::kFaultReset: fault_reset_pending_ = true; break;
  }
}

std::uint16_t Cia402Drive::next_controlword() noexcept {
  const hal::DriveState s = cia402::decode_state(statusword_);
  if (s == hal::DriveState::kFault || s == hal::DriveState::kFaultReactionActive) {
    if (fault_reset_pending_ && s == hal::DriveState::kFault) {
      // Fault reset is the rising edge of bit 7: alternate until the drive leaves Fault.
      return (controlword_ & cia402::cw::kFaultReset) != 0 ? cia402::cw::kDisableVoltage
                                                            : cia402::cw::kFaultReset;
    }
    return cia402::cw::kDisableVoltage;
  }
  fault_reset_pending_ = false;
  switch (goal_) {
    case Goal::kEnabled: return cia402::next_enable_command(s);
    case Goal::kQuickStop: return cia402::cw::kQuickStop;
    case Goal::kDisabled: break;
  }
  return cia402::cw::kDisableVoltage;
}

void Cia402Drive::process(std::uint64_t now_us, FrameSink& out) noexcept {
  // Monitoring first: heartbeat consumer and feedback freshness.
  if (heartbeat_seen_ && !lost_ && now_us > heartbeat_us_ && now_us - heartbeat_us_ > cfg_.heartbeat_timeout_us) {
    lost_ = true;
    ++counters_.heartbeat_timeouts;
  }
  const bool fresh = !frozen_ && tpdo_us_ != 0 && now_us >= tpdo_us_ && now_us - tpdo_us_ <= cfg_.feedback_timeout_us;
  if (was_fresh_ && !fresh) {
    ++counters_.feedback_timeouts;
  }
  was_fresh_ = fresh;

  switch (phase_) {
    case DrivePhase::kIdle:
    case DrivePhase::kFailed:
      return;
    case DrivePhase::kResetting:
    case DrivePhase::kStarting: {
      const std::uint32_t timeout =
          phase_ == DrivePhase::kResetting ? cfg_.boot_timeout_us : cfg_.heartbeat_timeout_us;
      if (!send_pending_ && now_us - phase_since_us_ > timeout) {
        if (++tries_ > cfg_.boot_retries) {
          phase_ = DrivePhase::kFailed;
          return;
        }
        send_pending_ = true;
      }
      if (send_pending_) {
        const co::NmtCommand cmd = phase_ == DrivePhase::kResetting ? co::NmtCommand::kResetCommunication
                                                                     : co::NmtCommand::kStart;
        if (send(out, co::encode_nmt(cmd, cfg_.node))) {
          send_pending_ = false;
          phase_since_us_ = now_us;
        }
      }
      return;
    }
    case DrivePhase::kConfiguring: {
      if (sdo_outstanding_ && now_us - sdo_sent_us_ > cfg_.sdo_timeout_us) {
        ++counters_.sdo_timeouts;
        sdo_outstanding_ = false;
        if (++tries_ > cfg_.sdo_retries) {
          const SdoStep st = step(sdo_index_);
          send(out, co::encode_sdo_request(cfg_.node, {co::SdoKind::kAbort, st.index, st.subindex,
                                                       co::abort_code::kTimeout, 0}));
          last_abort_ = co::abort_code::kTimeout;
          phase_ = DrivePhase::kFailed;
          return;
        }
      }
      if (!sdo_outstanding_) {
        const SdoStep st = step(sdo_index_);
        const co::Sdo req{st.kind, st.index, st.subindex, st.kind == co::SdoKind::kUploadRequest ? 0 : st.value,
                          st.kind == co::SdoKind::kUploadRequest ? std::uint8_t{0} : st.size};
        if (send(out, co::encode_sdo_request(cfg_.node, req))) {
          sdo_outstanding_ = true;
          sdo_sent_us_ = now_us;
        }
      }
      return;
    }
    case DrivePhase::kRunning: {
      controlword_ = next_controlword();
      const bool drive_it = goal_ == Goal::kEnabled && state() == hal::DriveState::kOperationEnabled && fresh;
      sent_target_ = drive_it ? target_ : 0;
      send(out, map::encode_rpdo1(cfg_.node, {controlword_, sent_target_}));
      return;
    }
  }
}

void Cia402Drive::on_sdo(const co::Sdo& s, std::uint64_t now_us) noexcept {
  if (phase_ != DrivePhase::kConfiguring || !sdo_outstanding_) {
    ++counters_.unexpected_sdo;
    return;
  }
  const SdoStep st = step(sdo_index_);
  if (s.index != st.index || s.subindex != st.subindex) {
    ++counters_.unexpected_sdo;
    return;
  }
  sdo_outstanding_ = false;
  if (s.kind == co::SdoKind::kAbort) {
    last_abort_ = s.value;
    phase_ = DrivePhase::kFailed;
    return;
  }
  const bool want_upload = st.kind == co::SdoKind::kUploadRequest;
  if ((want_upload && s.kind != co::SdoKind::kUploadResponse) ||
      (!want_upload && s.kind != co::SdoKind::kDownloadResponse)) {
    ++counters_.bad_frames;
    last_abort_ = co::abort_code::kBadCommand;
    phase_ = DrivePhase::kFailed;
    return;
  }
  if (want_upload && (s.value & 0xFFU) != st.value) {
    last_abort_ = co::abort_code::kValueRange;  // the drive did not take mode 9
    phase_ = DrivePhase::kFailed;
    return;
  }
  tries_ = 0;
  if (++sdo_index_ >= kSteps) {
    phase_ = DrivePhase::kStarting;
    phase_since_us_ = now_us;
    send_pending_ = true;
  }
}

bool Cia402Drive::on_frame(const Frame& f, std::uint64_t now_us) noexcept {
  const std::uint32_t n = cfg_.node;
  if (f.is_error() || f.is_extended()) {
    return false;
  }
  if (f.id == co::kHeartbeatBase + n) {
    co::Heartbeat hb{};
    if (co::decode_heartbeat(f, hb) != co::Status::kOk) {
      ++counters_.bad_frames;
      return true;
    }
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
      heartbeat_seen_ = false;
      return true;
    }
    heartbeat_us_ = now_us;
    heartbeat_seen_ = true;
    lost_ = false;
    nmt_state_ = hb.state;
    if (phase_ == DrivePhase::kStarting && hb.state == co::NmtState::kOperational) {
      phase_ = DrivePhase::kRunning;
    }
    return true;
  }
  if (f.id == co::kSdoTxBase + n) {
    std::uint8_t node = 0;
    co::Sdo s{};
    if (co::decode_sdo_response(f, node, s) != co::Status::kOk) {
      ++counters_.bad_frames;
      if (phase_ == DrivePhase::kConfiguring && sdo_outstanding_) {
        last_abort_ = co::abort_code::kBadCommand;
        sdo_outstanding_ = false;
        phase_ = DrivePhase::kFailed;
      }
      return true;
    }
    on_sdo(s, now_us);
    return true;
  }
  if (f.id == co::kTpdo1Base + n) {
    std::uint8_t node = 0;
    map::Tpdo1 p{};
    if (map::decode_tpdo1(f, node, p) != co::Status::kOk) {
      ++counters_.bad_frames;
      return true;
    }
    const bool moving_cmd = sent_target_ >= cfg_.frozen_min_target || sent_target_ <= -cfg_.frozen_min_target;
    if (tpdo_us_ != 0 && moving_cmd && p.position == position_ &&
        cia402::decode_state(p.statusword) == hal::DriveState::kOperationEnabled) {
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
    return true;
  }
  if (f.id == co::kEmcyBase + n) {
    co::Emcy e{};
    if (co::decode_emcy(f, e) != co::Status::kOk) {
      ++counters_.bad_frames;
      return true;
    }
    ++counters_.emcy;
    last_emcy_ = e.code;
    return true;
  }
  return false;
}

// ---- BusMaster ---------------------------------------------------------------------------------

BusConfig default_bus_config() noexcept {
  BusConfig c;
  for (int j = 0; j < hal::kJoints; ++j) {
    c.drives[static_cast<std::size_t>(j)].node = static_cast<std::uint8_t>(j + 1);
    c.drives[static_cast<std::size_t>(j)].master_node = c.master_node;
    c.drives[static_cast<std::size_t>(j)].cycle_us = c.cycle_us;
  }
  return c;
}

BusMaster::BusMaster(const BusConfig& cfg) noexcept : cfg_{cfg} {
  for (std::size_t j = 0; j < drives_.size(); ++j) {
    drives_[j] = Cia402Drive{cfg.drives[j]};
  }
}

void BusMaster::start(std::uint64_t now_us) noexcept {
  now_us_ = now_us;
  for (auto& d : drives_) {
    d.start(now_us);
  }
}

void BusMaster::on_frame(const Frame& f, std::uint64_t now_us) noexcept {
  now_us_ = now_us;
  if (obstacles_.on_frame(f, now_us)) {
    return;
  }
  for (auto& d : drives_) {
    if (d.on_frame(f, now_us)) {
      return;
    }
  }
  ++unknown_frames_;
}

void BusMaster::cycle(std::uint64_t now_us, FrameSink& out) noexcept {
  now_us_ = now_us;
  bool running = false;
  for (auto& d : drives_) {
    d.process(now_us, out);
    running = running || d.phase() == DrivePhase::kRunning;
  }
  if (running) {
    if (out.send(co::encode_sync())) {
      for (auto& d : drives_) {
        d.note_sync(now_us);
      }
    } else {
      ++send_failures_;
    }
  }
  if (!heartbeat_sent_ || now_us - last_heartbeat_us_ >= cfg_.master_heartbeat_ms * 1000ULL) {
    if (out.send(co::encode_heartbeat(cfg_.master_node, co::NmtState::kOperational))) {
      heartbeat_sent_ = true;
      last_heartbeat_us_ = now_us;
    } else {
      ++send_failures_;
    }
  }
}

bool BusMaster::read(hal::JointBusFeedback& out) noexcept {
  bool any = false;
  for (int j = 0; j < hal::kJoints; ++j) {
    out.joints[static_cast<std::size_t>(j)] = drive(j).feedback(now_us_);
    any = any || out.joints[static_cast<std::size_t>(j)].fresh;
  }
  out.stamp_us = now_us_;
  out.error_count = error_count();
  return any;
}

void BusMaster::write(const hal::JointCommand& cmd) noexcept {
  for (int j = 0; j < hal::kJoints; ++j) {
    drive(j).set_target_velocity(cmd.velocity_rad_s[static_cast<std::size_t>(j)]);
  }
}

void BusMaster::request(hal::DriveRequest r, int joint) noexcept {
  if (joint == -1) {
    for (auto& d : drives_) {
      d.request(r);
    }
  } else if (joint >= 0 && joint < hal::kJoints) {
    drive(joint).request(r);
  } else {
    ++rejected_commands_;
  }
}

bool BusMaster::read(hal::ObstacleList& out) noexcept {
  out = obstacles_.latest();
  return out.stamp_us != 0;
}

bool BusMaster::all_in(hal::DriveState s) const noexcept {
  for (const auto& d : drives_) {
    if (d.state() != s) {
      return false;
    }
  }
  return true;
}

bool BusMaster::awaiting_reply() const noexcept {
  for (const auto& d : drives_) {
    if (d.awaiting_reply()) {
      return true;
    }
  }
  return false;
}

std::uint32_t BusMaster::error_count() const noexcept {
  std::uint32_t n = unknown_frames_ + rejected_commands_ + send_failures_ + obstacles_.errors();
  for (const auto& d : drives_) {
    const auto& c = d.counters();
    n += c.bad_frames + c.emcy + c.heartbeat_timeouts + c.feedback_timeouts + c.sdo_timeouts +
         c.unexpected_bootups + c.send_failures + c.rejected_commands + c.unexpected_sdo + c.frozen_feedback;
  }
  return n;
}

}  // namespace can
