// The drive's configuration at start-up (docs/can.md): the units check, the bring-up errors, the SDO plan make_config_plan writes, and Cia402Drive's bring-up steps
// (reset, the SDO configuration and its answers). master.cpp holds the master, cia402_drive.cpp
// the drive's cyclic part.
#include "can/master/master.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "hal/base/enum_names.hpp"

namespace can::master {

const char* to_string(DrivePhase p) noexcept {
  static constexpr hal::EnumNames<DrivePhase::kFailed> kNames{"idle",     "resetting", "configuring",
                                                              "starting", "running",   "failed"};
  return kNames.name(p);
}

const char* to_string(UnitsPolicy p) noexcept {
  return p == UnitsPolicy::kRead ? "read" : "configure";
}

bool check_units(const co::FactorGroup& f, co::DriveUnits& out, std::uint16_t& index, const char*& why) noexcept {
  return check_units(f, VelocityFeedback::kVelocity16, out, index, why);
}

bool check_units(const co::FactorGroup& f, VelocityFeedback v, co::DriveUnits& out, std::uint16_t& index,
                 const char*& why) noexcept {
  namespace obj = co::obj;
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
  co::DriveUnits u;
  if (!co::units_of(f, u)) {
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
  if (v == VelocityFeedback::kVelocityActual) {
    if (u.velocity_rad_s > 1e-3) {
      index = obj::kSiUnitVelocity;
      why = "0x606C coarser than 1e-3 rad/s per increment";
      return false;
    }
    if (u.velocity_rad_s * kMaxIncrement < 1.0) {
      index = obj::kSiUnitVelocity;
      why = "0x606C range below +-1 rad/s";
      return false;
    }
    out = u;
    return true;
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
  static constexpr hal::EnumNames<BringUpError::Kind::kFaultPersists> kNames{
      "none",                                        // kNone
      "no boot-up after reset communication",        // kNoBootUp
      "SDO timeout",                                 // kSdoTimeout
      "SDO abort",                                   // kSdoAbort
      "bad SDO response",                            // kBadResponse
      "unexpected value",                            // kCheckFailed
      "no heartbeat 'operational' after NMT start",  // kNoOperational
      "configuration not expressible",               // kBadConfig
      "factor group mismatch",                       // kUnitsMismatch
      "following error",                             // kFollowingError
      "in Fault at start-up, not reset",             // kFaultNotReset
      "still in Fault after the start-up fault reset"};  // kFaultPersists
  return kNames.name(k);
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
    case K::kFaultNotReset:
      return std::snprintf(buf, n, "node %u: %s: 0x%04X (%s), startup_fault_reset: %s", e.node, to_string(e.kind),
                           e.got, e.got != 0 ? co::emcy_text(static_cast<std::uint16_t>(e.got)) : "no error code given",
                           to_string(static_cast<StartupFaultReset>(e.want)));
    case K::kFaultPersists:
      return std::snprintf(buf, n, "node %u: %s: 0x%04X (%s)", e.node, to_string(e.kind), e.got,
                           e.got != 0 ? co::emcy_text(static_cast<std::uint16_t>(e.got)) : "no error code given");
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
  namespace obj = co::obj;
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
  // An optional object: written, or read back and compared (read-only), or left alone.
  auto optional = [&](Optional o, std::uint16_t i, std::uint8_t sub, std::uint32_t v, std::uint8_t size) {
    switch (cfg.optional[static_cast<std::size_t>(o)]) {
      case ObjectUse::kWrite: write(i, sub, v, size); break;
      case ObjectUse::kCheck: read(i, sub, v, StepCheck::kEqual); break;
      case ObjectUse::kSkip: break;
    }
  };
  // Identity first: a wrong device is not configured at all.
  read(obj::kDeviceType, 0, co::kProfile, StepCheck::kLow16);
  read(obj::kIdentity, 1, cfg.vendor_id, cfg.vendor_id != 0 ? StepCheck::kEqual : StepCheck::kNone);
  if (cfg.optional[static_cast<std::size_t>(Optional::kProductCode)] != ObjectUse::kSkip) {
    read(obj::kIdentity, 2, cfg.product_code, cfg.product_code != 0 ? StepCheck::kEqual : StepCheck::kNone);
  }
  read(obj::kSupportedModes, 0, supported_mode_bit(cfg.mode), StepCheck::kAllBits);
  optional(Optional::kEmcyCobId, 0x1014, 0, co::kEmcyBase + n, 4);
  // A DCF's configured values of the objects the master does not set itself.
  for (int i = 0; i < cfg.parameter_count && i < kMaxParameterWrites; ++i) {
    const ParameterWrite& w = cfg.parameters[static_cast<std::size_t>(i)];
    write(w.index, w.subindex, w.value, w.size);
  }
  // PDOs (CiA 301): disable (COB-ID bit 31), count 0, entries, count, transmission type, enable.
  auto pdo = [&](std::uint16_t comm, std::uint16_t mapping, std::uint32_t cob, const std::uint32_t* entries,
                 int count) {
    write(comm, 1, co::kPdoDisabled | cob, 4);
    write(mapping, 0, 0, 1);
    for (int i = 0; i < count; ++i) {
      write(mapping, static_cast<std::uint8_t>(i + 1), entries[i], 4);
    }
    write(mapping, 0, static_cast<std::uint32_t>(count), 1);
    write(comm, 2, 1, 1);  // RPDO: applied at the next SYNC; TPDO: sent on every SYNC
    write(comm, 1, cob, 4);
  };
  const std::uint16_t target = mode_target(cfg.mode);
  const std::uint32_t rpdo1[] = {co::map_entry(obj::kControlword, 0, 16),
                                 co::map_entry(target, target == 0x60C1 ? 1 : 0, 32)};
  pdo(obj::kRpdoComm, obj::kRpdoMap, co::kRpdo1Base + n, rpdo1, 2);
  int tpdos_used = 1;
  if (cfg.velocity_feedback == VelocityFeedback::kVelocity16) {
    const std::uint32_t tpdo1[] = {co::map_entry(obj::kStatusword, 0, 16),
                                   co::map_entry(obj::kPositionActual, 0, 32),
                                   co::map_entry(obj::kVelocityActual16, 0, 16)};
    pdo(obj::kTpdoComm, obj::kTpdoMap, co::kTpdo1Base + n, tpdo1, 3);
  } else {
    const std::uint32_t tpdo1[] = {co::map_entry(obj::kStatusword, 0, 16), co::map_entry(obj::kPositionActual, 0, 32)};
    const std::uint32_t tpdo2[] = {co::map_entry(obj::kVelocityActual, 0, 32), co::map_entry(obj::kErrorCode, 0, 16)};
    pdo(obj::kTpdoComm, obj::kTpdoMap, co::kTpdo1Base + n, tpdo1, 2);
    pdo(static_cast<std::uint16_t>(obj::kTpdoComm + 1), static_cast<std::uint16_t>(obj::kTpdoMap + 1),
        co::kTpdo2Base + n, tpdo2, cfg.error_code_feedback ? 2 : 1);
    tpdos_used = 2;
    if (cfg.tpdos < 2) {
      p.ok = false;
    }
  }
  for (std::uint16_t k = 1; k < 4; ++k) {  // the drive's other PDOs: disabled
    if (k < cfg.rpdos) {
      write(static_cast<std::uint16_t>(obj::kRpdoComm + k), 1, co::kPdoDisabled | (co::kRpdo1Base + 0x100U * k + n), 4);
    }
    if (k >= tpdos_used && k < cfg.tpdos) {
      write(static_cast<std::uint16_t>(obj::kTpdoComm + k), 1, co::kPdoDisabled | (co::kTpdo1Base + 0x100U * k + n), 4);
    }
  }
  // The mode (0x6502 said the drive has it), its interpolation period, the SYNC period.
  write(obj::kModesOfOperation, 0, static_cast<std::uint8_t>(cfg.mode), 1);
  std::uint8_t ip_value = 0;
  std::int8_t ip_index = 0;
  const bool ip_used = cfg.optional[static_cast<std::size_t>(Optional::kInterpolationPeriod)] != ObjectUse::kSkip ||
                       cfg.optional[static_cast<std::size_t>(Optional::kInterpolationIndex)] != ObjectUse::kSkip;
  if (!interpolation_period(cfg.cycle_us, ip_value, ip_index) && ip_used) {
    p.ok = false;
  }
  optional(Optional::kInterpolationPeriod, obj::kInterpolationPeriod, 1, ip_value, 1);
  optional(Optional::kInterpolationIndex, obj::kInterpolationPeriod, 2, static_cast<std::uint8_t>(ip_index), 1);
  optional(Optional::kCyclePeriod, obj::kCyclePeriod, 0, cfg.cycle_us, 4);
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
    const ObjectUse use = cfg.factor_use[static_cast<std::size_t>(i)];
    if (use == ObjectUse::kSkip) continue;
    if (cfg.units == UnitsPolicy::kConfigure && use == ObjectUse::kWrite) {
      write(f.index, f.sub, f.value, 4);
    } else {
      const bool expected = (cfg.factor_expected & (1U << i)) != 0;
      read(f.index, f.sub, f.value, expected ? StepCheck::kEqual : StepCheck::kNone, static_cast<std::uint8_t>(i + 1));
    }
  }
  // 0x60A8 (a drive that has it): 0x6064 must count increments, the unit the factor group scales.
  optional(Optional::kSiUnitPosition, 0x60A8, 0, kSiUnitPositionIncrements, 4);
  if (cfg.units == UnitsPolicy::kConfigure) {
    co::DriveUnits u;
    std::uint16_t bad = 0;
    const char* why = nullptr;
    if (!check_units(cfg.factor, cfg.velocity_feedback, u, bad, why)) {
      p.ok = false;  // units the master cannot use: nothing is sent
    }
  }
  if (cfg.mode == OperatingMode::kCyclicSyncPosition) {
    co::DriveUnits u;
    std::uint32_t window = cfg.following_window;
    if (window == 0 && co::units_of(cfg.factor, u) && u.position_rad > 0.0) {
      window = static_cast<std::uint32_t>(std::lround(cfg.following_error_rad / u.position_rad));
    }
    optional(Optional::kFollowingWindow, 0x6065, 0, window, 4);
  }
  // Reactions: quick stop, lost connection, communication error.
  optional(Optional::kQuickStopOption, obj::kQuickStopOption, 0, static_cast<std::uint16_t>(cfg.quick_stop_option), 2);
  optional(Optional::kAbortConnection, obj::kAbortConnection, 0, static_cast<std::uint16_t>(cfg.abort_connection_option), 2);
  optional(Optional::kErrorBehaviour, obj::kErrorBehaviour, 1, cfg.error_behaviour, 1);
  // Heartbeats: the drive produces, and consumes the master's.
  write(obj::kProducerHeartbeat, 0, cfg.producer_heartbeat_ms, 2);
  optional(Optional::kConsumerHeartbeat, obj::kConsumerHeartbeat, 1,
           (static_cast<std::uint32_t>(cfg.master_node) << 16) | cfg.consumer_heartbeat_ms, 4);
  read(obj::kModesDisplay, 0, static_cast<std::uint8_t>(cfg.mode), StepCheck::kEqual);
  return p;
}

// ---- Cia402Drive: bring-up ---------------------------------------------------------------------

bool Cia402Drive::finish_units() noexcept {
  // Read objects replace the configured values; written and absent ones are the configuration's.
  bool any_read = false;
  std::array<std::uint32_t, kFactorObjects> v{cfg_.factor.encoder_increments, cfg_.factor.encoder_revolutions,
                                              cfg_.factor.gear_motor_revolutions, cfg_.factor.gear_shaft_revolutions,
                                              cfg_.factor.si_unit_velocity};
  for (int i = 0; i < kFactorObjects; ++i) {
    const ObjectUse use = cfg_.factor_use[static_cast<std::size_t>(i)];
    if (use == ObjectUse::kCheck || (use == ObjectUse::kWrite && cfg_.units == UnitsPolicy::kRead)) {
      v[static_cast<std::size_t>(i)] = factor_read_[static_cast<std::size_t>(i)];
      any_read = true;
    }
  }
  if (!any_read) {
    return true;
  }
  const co::FactorGroup f{v[0], v[1], v[2], v[3], v[4]};
  std::uint16_t index = 0;
  const char* why = nullptr;
  co::DriveUnits u;
  if (!check_units(f, cfg_.velocity_feedback, u, index, why)) {
    fail(BringUpError::Kind::kUnitsMismatch, 0);
    error_.index = index;
    error_.subindex = index == co::obj::kSiUnitVelocity ? 0 : 1;
    error_.got = index == co::obj::kSiUnitVelocity ? f.si_unit_velocity
                 : index == co::obj::kGearRatio    ? f.gear_motor_revolutions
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
  following_fault_ = false;
  rollback_pending_ = false;
  tpdo2_due_ = false;
  check_ = StartCheck::kPending;
  check_tries_ = 0;
  fault_tpdos_ = 0;
  startup_fault_ = {};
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
  // A configuration that failed part-way is put back: reset communication restores the drive's
  // communication objects (CiA 301), so no drive is left half-configured.
  if (phase_ == DrivePhase::kConfiguring) {
    for (int i = 0; i <= sdo_index_ && i < plan_.count; ++i) {
      rollback_pending_ = rollback_pending_ || plan_.steps[static_cast<std::size_t>(i)].kind == co::SdoKind::kDownloadRequest;
    }
  }
  phase_ = DrivePhase::kFailed;
}

void Cia402Drive::on_sdo(const co::Sdo& s, std::uint64_t now_us) noexcept {
  if (phase_ == DrivePhase::kRunning && (check_ == StartCheck::kErrorCode || check_ == StartCheck::kHistory)) {
    start_check_sdo(s);
    return;
  }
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

}  // namespace can::master
