#include "can/master.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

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

const char* to_string(UnitsPolicy p) noexcept {
  return p == UnitsPolicy::kRead ? "read" : "configure";
}

bool si_velocity_unit(std::uint32_t code, double& rad_s) noexcept {
  const auto prefix = static_cast<std::int8_t>(static_cast<std::uint8_t>(code >> 24));
  const auto num = static_cast<std::uint8_t>(code >> 16);
  const auto den = static_cast<std::uint8_t>(code >> 8);
  if ((code & 0xFFU) != 0 || prefix < -9 || prefix > 3) return false;
  double n = 0.0;
  switch (num) {
    case si::kRadian: n = 1.0; break;
    case si::kDegree: n = std::numbers::pi / 180.0; break;
    case si::kRevolution: n = 2.0 * std::numbers::pi; break;
    default: return false;
  }
  double d = 0.0;
  switch (den) {
    case si::kSecond: d = 1.0; break;
    case si::kMinute: d = 60.0; break;
    default: return false;
  }
  rad_s = n / d * std::pow(10.0, prefix);
  return true;
}

bool units_of(const FactorGroup& f, DriveUnits& out) noexcept {
  double v = 0.0;
  if (f.encoder_increments == 0 || f.encoder_revolutions == 0 || f.gear_motor_revolutions == 0 ||
      f.gear_shaft_revolutions == 0 || !si_velocity_unit(f.si_unit_velocity, v)) {
    return false;
  }
  // One increment is 1/increments of encoder_revolutions motor turns; the joint turns
  // shaft/motor as far.
  out.position_rad = 2.0 * std::numbers::pi * static_cast<double>(f.encoder_revolutions) / static_cast<double>(f.encoder_increments) *
                     static_cast<double>(f.gear_shaft_revolutions) / static_cast<double>(f.gear_motor_revolutions);
  out.velocity_rad_s = v;
  out.velocity16_rad_s = 100.0 * v;
  return true;
}

bool check_units(const FactorGroup& f, DriveUnits& out, std::uint16_t& index, const char*& why) noexcept {
  namespace obj = cia402::obj;
  if (f.encoder_increments == 0 || f.encoder_revolutions == 0) {
    index = obj::kEncoderResolution;
    why = "a zero in the encoder resolution";
    return false;
  }
  if (f.gear_motor_revolutions == 0 || f.gear_shaft_revolutions == 0) {
    index = obj::kGearRatio;
    why = "a zero in the gear ratio";
    return false;
  }
  DriveUnits u;
  if (!units_of(f, u)) {
    index = obj::kSiUnitVelocity;
    why = "not a velocity unit this master knows (rad, degree or revolution per s or min, 10^-9..10^3)";
    return false;
  }
  constexpr double kMaxIncrement = 2147483647.0;
  if (u.position_rad > 1e-4) {
    index = obj::kEncoderResolution;
    why = "position coarser than 1e-4 rad per increment";
    return false;
  }
  if (u.position_rad * kMaxIncrement < 64.0) {
    index = obj::kEncoderResolution;
    why = "position range of 0x6064 below +-64 rad";
    return false;
  }
  if (u.velocity16_rad_s > 1e-3) {
    index = obj::kSiUnitVelocity;
    why = "0x2100 coarser than 1e-3 rad/s per increment";
    return false;
  }
  if (u.velocity16_rad_s * 32767.0 < 1.0) {
    index = obj::kSiUnitVelocity;
    why = "0x2100 range below +-1 rad/s";
    return false;
  }
  out = u;
  return true;
}

const char* to_string(BringUpError::Kind k) noexcept {
  using K = BringUpError::Kind;
  switch (k) {
    case K::kNone: return "none";
    case K::kNoBootUp: return "no boot-up after reset communication";
    case K::kSdoTimeout: return "SDO timeout";
    case K::kSdoAbort: return "SDO abort";
    case K::kBadResponse: return "bad SDO response";
    case K::kCheckFailed: return "unexpected value";
    case K::kNoOperational: return "no heartbeat 'operational' after NMT start";
    case K::kBadConfig: return "configuration not expressible";
    case K::kUnitsMismatch: return "factor group mismatch";
  }
  return "?";
}

int format(const BringUpError& e, char* buf, std::size_t n) noexcept {
  using K = BringUpError::Kind;
  switch (e.kind) {
    case K::kSdoTimeout:
    case K::kSdoAbort:
    case K::kBadResponse:
      return std::snprintf(buf, n, "node %u: %s on 0x%04X:%02X: abort 0x%08X (%s)", e.node, to_string(e.kind),
                           e.index, e.subindex, e.abort_code, co::abort_text(e.abort_code));
    case K::kCheckFailed:
      return std::snprintf(buf, n, "node %u: %s in 0x%04X:%02X: read 0x%08X, want 0x%08X", e.node,
                           to_string(e.kind), e.index, e.subindex, e.got, e.want);
    case K::kUnitsMismatch:
      if (e.detail != nullptr) {
        return std::snprintf(buf, n, "node %u: %s in 0x%04X:%02X: %s", e.node, to_string(e.kind), e.index,
                             e.subindex, e.detail);
      }
      return std::snprintf(buf, n, "node %u: %s in 0x%04X:%02X: read 0x%08X, want 0x%08X", e.node,
                           to_string(e.kind), e.index, e.subindex, e.got, e.want);
    default:
      return std::snprintf(buf, n, "node %u: %s", e.node, to_string(e.kind));
  }
}

bool interpolation_period(std::uint32_t us, std::uint8_t& value, std::int8_t& index) noexcept {
  if (us == 0) {
    return false;
  }
  std::uint32_t v = us;
  int e = -6;
  while (v % 10 == 0 && e < 0) {  // smallest mantissa: 4000 us = 4 x 10^-3 s
    v /= 10;
    ++e;
  }
  if (v > 255) {
    return false;
  }
  value = static_cast<std::uint8_t>(v);
  index = static_cast<std::int8_t>(e);
  return true;
}

ConfigPlan make_config_plan(const DriveConfig& cfg) noexcept {
  using co::SdoKind;
  namespace obj = cia402::obj;
  ConfigPlan p;
  const std::uint32_t n = cfg.node;
  auto add = [&p](const ConfigStep& st) {
    if (p.count < kMaxConfigSteps) {
      p.steps[static_cast<std::size_t>(p.count++)] = st;
    } else {
      p.ok = false;
    }
  };
  auto write = [&add](std::uint16_t i, std::uint8_t sub, std::uint32_t v, std::uint8_t size) {
    add({SdoKind::kDownloadRequest, i, sub, v, size, StepCheck::kNone, 0});
  };
  auto read = [&add](std::uint16_t i, std::uint8_t sub, std::uint32_t want, StepCheck c, std::uint8_t capture = 0) {
    add({SdoKind::kUploadRequest, i, sub, want, 0, c, capture});
  };
  // Identity first: a wrong device is not configured at all.
  read(obj::kDeviceType, 0, cia402::kProfile, StepCheck::kLow16);
  read(obj::kIdentity, 1, cfg.vendor_id, cfg.vendor_id != 0 ? StepCheck::kEqual : StepCheck::kNone);
  read(obj::kIdentity, 2, cfg.product_code, cfg.product_code != 0 ? StepCheck::kEqual : StepCheck::kNone);
  read(obj::kSupportedModes, 0, cia402::kSupportsCsv, StepCheck::kAllBits);
  // PDOs (CiA 301): disable (COB-ID bit 31), count 0, entries, count, transmission type, enable.
  auto pdo = [&](std::uint16_t comm, std::uint16_t mapping, std::uint32_t cob, const std::uint32_t* entries,
                 int count) {
    write(comm, 1, cia402::kPdoDisabled | cob, 4);
    write(mapping, 0, 0, 1);
    for (int i = 0; i < count; ++i) {
      write(mapping, static_cast<std::uint8_t>(i + 1), entries[i], 4);
    }
    write(mapping, 0, static_cast<std::uint32_t>(count), 1);
    write(comm, 2, 1, 1);  // RPDO: applied at the next SYNC; TPDO: sent on every SYNC
    write(comm, 1, cob, 4);
  };
  const std::uint32_t rpdo1[] = {cia402::map_entry(obj::kControlword, 0, 16),
                                 cia402::map_entry(obj::kTargetVelocity, 0, 32)};
  const std::uint32_t tpdo1[] = {cia402::map_entry(obj::kStatusword, 0, 16),
                                 cia402::map_entry(obj::kPositionActual, 0, 32),
                                 cia402::map_entry(obj::kVelocityActual16, 0, 16)};
  pdo(obj::kRpdoComm, obj::kRpdoMap, co::kRpdo1Base + n, rpdo1, 2);
  pdo(obj::kTpdoComm, obj::kTpdoMap, co::kTpdo1Base + n, tpdo1, 3);
  for (std::uint16_t k = 1; k < 4; ++k) {  // RPDO2-4 and TPDO2-4 unused: disabled
    write(static_cast<std::uint16_t>(obj::kRpdoComm + k), 1,
          cia402::kPdoDisabled | (co::kRpdo1Base + 0x100U * k + n), 4);
    write(static_cast<std::uint16_t>(obj::kTpdoComm + k), 1,
          cia402::kPdoDisabled | (co::kTpdo1Base + 0x100U * k + n), 4);
  }
  // Mode 9 (0x6502 said the drive has it), its interpolation period, the SYNC period.
  write(obj::kModesOfOperation, 0, static_cast<std::uint8_t>(cia402::kModeCyclicSyncVelocity), 1);
  std::uint8_t ip_value = 0;
  std::int8_t ip_index = 0;
  if (!interpolation_period(cfg.cycle_us, ip_value, ip_index)) {
    p.ok = false;
  }
  write(obj::kInterpolationPeriod, 1, ip_value, 1);
  write(obj::kInterpolationPeriod, 2, static_cast<std::uint8_t>(ip_index), 1);
  write(obj::kCyclePeriod, 0, cfg.cycle_us, 4);
  // Units: the factor group written, or read (and compared where the configuration expects values).
  const struct {
    std::uint16_t index;
    std::uint8_t sub;
    std::uint32_t value;
  } factor[kFactorObjects] = {{obj::kEncoderResolution, 1, cfg.factor.encoder_increments},
                              {obj::kEncoderResolution, 2, cfg.factor.encoder_revolutions},
                              {obj::kGearRatio, 1, cfg.factor.gear_motor_revolutions},
                              {obj::kGearRatio, 2, cfg.factor.gear_shaft_revolutions},
                              {obj::kSiUnitVelocity, 0, cfg.factor.si_unit_velocity}};
  for (int i = 0; i < kFactorObjects; ++i) {
    const auto& f = factor[i];
    if (cfg.units == UnitsPolicy::kConfigure) {
      write(f.index, f.sub, f.value, 4);
    } else {
      const bool expected = (cfg.factor_expected & (1U << i)) != 0;
      read(f.index, f.sub, f.value, expected ? StepCheck::kEqual : StepCheck::kNone, static_cast<std::uint8_t>(i + 1));
    }
  }
  if (cfg.units == UnitsPolicy::kConfigure) {
    DriveUnits u;
    std::uint16_t bad = 0;
    const char* why = nullptr;
    if (!check_units(cfg.factor, u, bad, why)) {
      p.ok = false;  // units the master cannot use: nothing is sent
    }
  }
  // Reactions: quick stop, lost connection, communication error.
  write(obj::kQuickStopOption, 0, static_cast<std::uint16_t>(cfg.quick_stop_option), 2);
  write(obj::kAbortConnection, 0, static_cast<std::uint16_t>(cfg.abort_connection_option), 2);
  write(obj::kErrorBehaviour, 1, cfg.error_behaviour, 1);
  // Heartbeats: the drive produces, and consumes the master's.
  write(obj::kProducerHeartbeat, 0, cfg.producer_heartbeat_ms, 2);
  write(obj::kConsumerHeartbeat, 1,
        (static_cast<std::uint32_t>(cfg.master_node) << 16) | cfg.consumer_heartbeat_ms, 4);
  read(obj::kModesDisplay, 0, static_cast<std::uint8_t>(cia402::kModeCyclicSyncVelocity), StepCheck::kEqual);
  return p;
}

// ---- Cia402Drive -------------------------------------------------------------------------------

Cia402Drive::Cia402Drive(const DriveConfig& cfg) noexcept : cfg_{cfg}, plan_{make_config_plan(cfg)} {
  // Configured units hold from the start; read ones replace them when the configuration ends.
  if (!units_of(cfg_.factor, units_)) {
    units_ = {};
  }
}

bool Cia402Drive::finish_units() noexcept {
  if (cfg_.units != UnitsPolicy::kRead) {
    return true;
  }
  const FactorGroup f{factor_read_[0], factor_read_[1], factor_read_[2], factor_read_[3], factor_read_[4]};
  std::uint16_t index = 0;
  const char* why = nullptr;
  DriveUnits u;
  if (!check_units(f, u, index, why)) {
    fail(BringUpError::Kind::kUnitsMismatch, 0);
    error_.index = index;
    error_.subindex = index == cia402::obj::kSiUnitVelocity ? 0 : 1;
    error_.got = index == cia402::obj::kSiUnitVelocity ? f.si_unit_velocity
                 : index == cia402::obj::kGearRatio    ? f.gear_motor_revolutions
                                                       : f.encoder_increments;
    error_.detail = why;
    return false;
  }
  units_ = u;
  return true;
}

void Cia402Drive::start(std::uint64_t now_us) noexcept {
  phase_ = DrivePhase::kResetting;
  phase_since_us_ = now_us;
  tries_ = 0;
  send_pending_ = true;
  sdo_outstanding_ = false;
  sdo_index_ = 0;
  last_abort_ = 0;
  error_ = {};
  error_.node = cfg_.node;
  statusword_ = 0;
  tpdo_us_ = 0;
  tpdo_due_ = false;
  was_fresh_ = false;
  frozen_ = false;
  frozen_count_ = 0;
  heartbeat_seen_ = false;
  lost_ = false;
  link_ = LinkFault::kNone;
  rebring_up_ = false;
  fault_reset_pending_ = false;
  ++counters_.bring_ups;
  if (!plan_.ok) {
    fail(BringUpError::Kind::kBadConfig, 0);
  }
}

void Cia402Drive::fail(BringUpError::Kind k, std::uint32_t abort_code, std::uint32_t got, std::uint32_t want) noexcept {
  error_.kind = k;
  error_.node = cfg_.node;
  if (phase_ == DrivePhase::kConfiguring && sdo_index_ < plan_.count) {
    const ConfigStep& st = plan_.steps[static_cast<std::size_t>(sdo_index_)];
    error_.index = st.index;
    error_.subindex = st.subindex;
  }
  error_.abort_code = abort_code;
  error_.got = got;
  error_.want = want;
  last_abort_ = abort_code;
  phase_ = DrivePhase::kFailed;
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
    case DrivePhase::kRunning: return tpdo_due_ && !lost();
    default: return false;
  }
}

hal::DriveState Cia402Drive::state() const noexcept {
  if (lost()) {
    return hal::DriveState::kLost;
  }
  if (phase_ != DrivePhase::kRunning || tpdo_us_ == 0) {
    return hal::DriveState::kUnknown;
  }
  return cia402::decode_state(statusword_);
}

hal::JointFeedback Cia402Drive::feedback(std::uint64_t now_us) const noexcept {
  hal::JointFeedback fb;
  fb.position_rad = static_cast<double>(position_) * units_.position_rad;
  fb.velocity_rad_s = static_cast<double>(velocity_) * units_.velocity16_rad_s;
  fb.state = state();
  fb.statusword = statusword_;
  fb.last_emcy = last_emcy_;
  fb.link = link_fault();
  fb.stamp_us = tpdo_us_;
  fb.fresh = !lost() && !frozen_ && tpdo_us_ != 0 && now_us >= tpdo_us_ &&
             now_us - tpdo_us_ <= cfg_.feedback_timeout_us;
  return fb;
}

void Cia402Drive::set_target_velocity(double rad_s) noexcept {
  bool ok = true;
  target_ = units_.velocity_rad_s > 0.0 ? map::to_i32(rad_s, units_.velocity_rad_s, ok) : 0;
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
      // The explicit recovery of a drive that left the master's control (NMT state, bit 9) or
      // whose bring-up failed is a new bring-up, from reset communication.
      if (link_ != LinkFault::kNone || phase_ == DrivePhase::kFailed) {
        rebring_up_ = true;
      }
      break;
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
  if (tpdo_us_ != 0) {
    fault_reset_pending_ = false;  // a reported state that is no Fault: the reset is done (or moot)
  }
  switch (goal_) {
    case Goal::kEnabled: return cia402::next_enable_command(s);
    case Goal::kQuickStop: return cia402::cw::kQuickStop;
    case Goal::kDisabled: break;
  }
  return cia402::cw::kDisableVoltage;
}

void Cia402Drive::process(std::uint64_t now_us, FrameSink& out) noexcept {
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
    case DrivePhase::kIdle:
    case DrivePhase::kFailed:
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
  const ConfigStep& st = plan_.steps[static_cast<std::size_t>(sdo_index_)];
  if (s.index != st.index || s.subindex != st.subindex) {
    ++counters_.unexpected_sdo;
    return;
  }
  sdo_outstanding_ = false;
  if (s.kind == co::SdoKind::kAbort) {
    fail(BringUpError::Kind::kSdoAbort, s.value);
    return;
  }
  const bool want_upload = st.kind == co::SdoKind::kUploadRequest;
  if ((want_upload && s.kind != co::SdoKind::kUploadResponse) ||
      (!want_upload && s.kind != co::SdoKind::kDownloadResponse)) {
    ++counters_.bad_frames;
    fail(BringUpError::Kind::kBadResponse, co::abort_code::kBadCommand);
    return;
  }
  if (want_upload) {
    bool ok = true;
    switch (st.check) {
      case StepCheck::kNone: break;
      case StepCheck::kEqual: ok = s.value == st.value; break;
      case StepCheck::kLow16: ok = (s.value & 0xFFFFU) == st.value; break;
      case StepCheck::kAllBits: ok = (s.value & st.value) == st.value; break;
    }
    if (!ok) {
      fail(st.capture != 0 ? BringUpError::Kind::kUnitsMismatch : BringUpError::Kind::kCheckFailed, 0, s.value,
           st.value);
      return;
    }
    if (st.capture != 0 && st.capture <= kFactorObjects) {
      factor_read_[static_cast<std::size_t>(st.capture - 1)] = s.value;
    }
  }
  tries_ = 0;
  if (++sdo_index_ >= plan_.count) {
    if (!finish_units()) {
      return;
    }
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
    if (co::decode_sdo_response(f, node, s) != co::Status::kOk) {
      ++counters_.bad_frames;
      if (phase_ == DrivePhase::kConfiguring && sdo_outstanding_) {
        sdo_outstanding_ = false;
        fail(BringUpError::Kind::kBadResponse, co::abort_code::kBadCommand);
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
    const bool moving_cmd =
        std::fabs(static_cast<double>(sent_target_) * units_.velocity_rad_s) >= cfg_.frozen_min_speed_rad_s;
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
    // Statusword bit 9 (remote): 0 means the drive takes no commands from the bus.
    if (phase_ == DrivePhase::kRunning) {
      if ((p.statusword & cia402::sw::kRemote) == 0) {
        set_link(LinkFault::kNotRemote);
      } else if (link_ == LinkFault::kNotRemote) {
        set_link(LinkFault::kNone);  // back under bus control: nothing else was lost
      }
    }
    return true;
  }
  if (f.id == co::kEmcyBase + n) {
    co::Emcy e{};
    if (co::decode_emcy(f, e) != co::Status::kOk) {
      ++counters_.bad_frames;
      return true;
    }
    on_emcy(e, now_us);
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

void BusMaster::on_bus_event(BusEvent e, std::uint64_t now_us) noexcept {
  now_us_ = now_us;
  switch (e) {
    case BusEvent::kErrorPassive:
      if (!status_.error_passive) {
        ++status_.passive_episodes;
      }
      status_.error_passive = true;
      break;
    case BusEvent::kErrorActive:
      status_.error_passive = false;
      break;
    case BusEvent::kBusOff:
      status_.bus_off = true;
      break;
    case BusEvent::kRestarted:
      // After bus-off every drive may have reset or taken its communication-error reaction
      // (0x1029): configure them all again from reset communication.
      status_.bus_off = false;
      status_.error_passive = false;
      ++status_.restarts;
      start(now_us);
      break;
  }
}

void BusMaster::on_frame(const Frame& f, std::uint64_t now_us) noexcept {
  now_us_ = now_us;
  if (!f.is_error() && !f.is_extended()) {
    // Frames only a master sends, which this master never receives from itself: another master.
    const bool sync = f.id == co::kSyncId;
    const bool nmt = f.id == co::kNmtId;
    const bool master_hb = f.id == co::kHeartbeatBase + cfg_.master_node;
    bool rpdo = false;  // a second producer of one of our drives' RPDO1
    for (const auto& d : drives_) {
      rpdo = rpdo || f.id == co::kRpdo1Base + d.config().node;
    }
    if (sync || nmt || master_hb || rpdo) {
      if (!status_.second_master) {
        status_.second_master = true;
        status_.second_master_id = f.id;
      }
      return;
    }
  }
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

bool BusMaster::send_sync(std::uint64_t now_us, FrameSink& out) noexcept {
  now_us_ = now_us;
  if (!any_running()) {
    return false;
  }
  if (!out.send(co::encode_sync())) {
    ++send_failures_;
    return false;
  }
  for (auto& d : drives_) {
    d.note_sync(now_us);
  }
  return true;
}

void BusMaster::send_commands(std::uint64_t now_us, FrameSink& out) noexcept {
  now_us_ = now_us;
  for (auto& d : drives_) {
    d.process(now_us, out);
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

void BusMaster::cycle(std::uint64_t now_us, FrameSink& out) noexcept {
  // RPDOs first, then SYNC (the drives apply the RPDO at SYNC), then the heartbeat: the order of the
  // golden traces.
  now_us_ = now_us;
  for (auto& d : drives_) {
    d.process(now_us, out);
  }
  send_sync(now_us, out);
  if (!heartbeat_sent_ || now_us - last_heartbeat_us_ >= cfg_.master_heartbeat_ms * 1000ULL) {
    if (out.send(co::encode_heartbeat(cfg_.master_node, co::NmtState::kOperational))) {
      heartbeat_sent_ = true;
      last_heartbeat_us_ = now_us;
    } else {
      ++send_failures_;
    }
  }
}

bool BusMaster::any_running() const noexcept {
  for (const auto& d : drives_) {
    if (d.phase() == DrivePhase::kRunning) return true;
  }
  return false;
}

bool BusMaster::any_failed() const noexcept {
  for (const auto& d : drives_) {
    if (d.phase() == DrivePhase::kFailed) return true;
  }
  return false;
}

bool BusMaster::awaiting_feedback() const noexcept {
  for (const auto& d : drives_) {
    if (d.phase() == DrivePhase::kRunning && d.awaiting_reply()) return true;
  }
  return false;
}

bool BusMaster::read(hal::JointBusFeedback& out) noexcept {
  bool any = false;
  for (int j = 0; j < hal::kJoints; ++j) {
    hal::JointFeedback& fb = out.joints[static_cast<std::size_t>(j)];
    fb = drive(j).feedback(now_us_);
    if (status_.second_master) {
      fb.state = hal::DriveState::kLost;  // nobody knows whose commands the drives follow
      fb.link = hal::LinkLoss::kSecondMaster;
      fb.fresh = false;
    }
    any = any || fb.fresh;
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
  n += status_.restarts + status_.passive_episodes + (status_.second_master ? 1U : 0U);
  for (const auto& d : drives_) {
    const auto& c = d.counters();
    n += c.bad_frames + c.emcy + c.heartbeat_timeouts + c.feedback_timeouts + c.sdo_timeouts +
         c.unexpected_bootups + c.send_failures + c.rejected_commands + c.unexpected_sdo + c.frozen_feedback +
         c.link_faults;
  }
  return n;
}

}  // namespace can
