#include "sim/drive_emulator.hpp"

#include <cmath>
#include <cstring>

#include "can/cia402.hpp"
#include "can/mapping.hpp"

namespace sim {

using can::Frame;
namespace co = can::co;
namespace obj = can::cia402::obj;
using hal::DriveState;

const char* to_string(DriveFault f) noexcept {
  switch (f) {
    case DriveFault::kNone: return "none";
    case DriveFault::kSilent: return "silent";
    case DriveFault::kFault: return "fault";
    case DriveFault::kCorruptPdo: return "corrupt-pdo";
    case DriveFault::kFreezePosition: return "freeze-position";
  }
  return "?";
}

bool parse_fault(const char* s, DriveFault& out) noexcept {
  const DriveFault all[] = {DriveFault::kNone, DriveFault::kSilent, DriveFault::kFault, DriveFault::kCorruptPdo,
                            DriveFault::kFreezePosition};
  for (DriveFault f : all) {
    if (s != nullptr && std::strcmp(s, to_string(f)) == 0) {
      out = f;
      return true;
    }
  }
  return false;
}

DriveEmulator::DriveEmulator(std::uint8_t node, const JointPlantLimits& limits, double q0) noexcept
    : node_{node}, plant_{limits, q0} {}

void DriveEmulator::reset_communication() noexcept {
  producer_ms_ = 0;
  consumer_ = 0;
  cycle_us_ = 4000;
  master_seen_ = false;
  master_lost_ = false;
}

void DriveEmulator::power_on(std::uint64_t now_us, can::FrameSink& out) noexcept {
  reset_communication();
  mode_ = 0;
  state_ = DriveState::kSwitchOnDisabled;  // not ready to switch on passes at once
  controlword_ = prev_controlword_ = 0;
  target_ = 0;
  nmt_ = co::NmtState::kBootUp;
  if (fault_ != DriveFault::kSilent) {
    out.send(co::encode_heartbeat(node_, co::NmtState::kBootUp));
  }
  nmt_ = co::NmtState::kPreOperational;
  last_hb_sent_us_ = now_us;
  last_sync_us_ = 0;
}

std::uint16_t DriveEmulator::statusword() const noexcept {
  std::uint16_t s = can::cia402::encode_state(state_);
  if (state_ != DriveState::kSwitchOnDisabled && state_ != DriveState::kNotReadyToSwitchOn &&
      state_ != DriveState::kQuickStopActive && state_ != DriveState::kFault &&
      state_ != DriveState::kFaultReactionActive) {
    s = static_cast<std::uint16_t>(s | can::cia402::sw::kQuickStop);
  }
  s = static_cast<std::uint16_t>(s | can::cia402::sw::kRemote);
  if (state_ == DriveState::kOperationEnabled || state_ == DriveState::kSwitchedOn) {
    s = static_cast<std::uint16_t>(s | can::cia402::sw::kVoltageEnabled);
  }
  if (speed_limited_) {
    s = static_cast<std::uint16_t>(s | can::cia402::sw::kInternalLimit);
  }
  if (std::abs(plant_.velocity() - static_cast<double>(target_) * can::map::kVelocityUnitRadS) < 1e-3) {
    s = static_cast<std::uint16_t>(s | can::cia402::sw::kTargetReached);
  }
  return s;
}

void DriveEmulator::emcy(std::uint16_t code, can::FrameSink& out) noexcept {
  out.send(co::encode_emcy({node_, code, static_cast<std::uint8_t>(code == 0 ? 0x00 : 0x81), {}}));
}

void DriveEmulator::heartbeat(can::FrameSink& out) noexcept { out.send(co::encode_heartbeat(node_, nmt_)); }

void DriveEmulator::enter_fault(std::uint16_t code, std::uint64_t /*now_us*/, can::FrameSink& out) noexcept {
  if (state_ == DriveState::kFault || state_ == DriveState::kFaultReactionActive) {
    return;
  }
  error_code_ = code;
  state_ = DriveState::kFaultReactionActive;
  emcy(code, out);
}

void DriveEmulator::inject(DriveFault f, std::uint64_t now_us, can::FrameSink& out) noexcept {
  if (f == DriveFault::kFault) {
    enter_fault(co::emcy::kTemperature, now_us, out);
    fault_ = DriveFault::kNone;  // one-shot: the cause is gone, a fault reset recovers
    return;
  }
  if (f == DriveFault::kFreezePosition) {
    bool ok = true;
    frozen_position_ = can::map::to_i32(plant_.position(), can::map::kPositionUnitRad, ok);
  }
  if (f == DriveFault::kNone && fault_ == DriveFault::kSilent) {
    master_hb_us_ = now_us;  // do not blame the master for our own silence
  }
  fault_ = f;
}

void DriveEmulator::on_nmt(co::NmtCommand c, std::uint64_t now_us, can::FrameSink& out) noexcept {
  switch (c) {
    case co::NmtCommand::kStart: nmt_ = co::NmtState::kOperational; break;
    case co::NmtCommand::kStop: nmt_ = co::NmtState::kStopped; break;
    case co::NmtCommand::kEnterPreOperational: nmt_ = co::NmtState::kPreOperational; break;
    case co::NmtCommand::kResetNode:
      error_code_ = 0;
      plant_.reset(plant_.position());
      power_on(now_us, out);
      return;
    case co::NmtCommand::kResetCommunication:
      reset_communication();
      out.send(co::encode_heartbeat(node_, co::NmtState::kBootUp));
      nmt_ = co::NmtState::kPreOperational;
      last_hb_sent_us_ = now_us;
      return;
  }
  if (producer_ms_ != 0) {
    heartbeat(out);  // state changes are announced at once
    last_hb_sent_us_ = now_us;
  }
}

void DriveEmulator::on_sdo(const co::Sdo& s, can::FrameSink& out) noexcept {
  using co::SdoKind;
  auto abort = [&](std::uint32_t code) { out.send(co::encode_sdo_response(node_, {SdoKind::kAbort, s.index, s.subindex, code, 0})); };
  auto upload = [&](std::uint32_t v, std::uint8_t size) {
    out.send(co::encode_sdo_response(node_, {SdoKind::kUploadResponse, s.index, s.subindex, v, size}));
  };
  auto done = [&]() { out.send(co::encode_sdo_response(node_, {SdoKind::kDownloadResponse, s.index, s.subindex, 0, 0})); };
  if (s.kind == SdoKind::kAbort) {
    return;
  }
  const bool write = s.kind == SdoKind::kDownloadRequest;
  if (s.kind != SdoKind::kDownloadRequest && s.kind != SdoKind::kUploadRequest) {
    abort(co::abort_code::kBadCommand);
    return;
  }
  auto size_ok = [&](std::uint8_t want) { return s.size == 0 || s.size == want; };
  bool ok = true;
  switch (s.index) {
    case obj::kModesOfOperation:
      if (s.subindex != 0) return abort(co::abort_code::kNoSubindex);
      if (!write) return upload(static_cast<std::uint8_t>(mode_), 1);
      if (!size_ok(1)) return abort(co::abort_code::kLengthMismatch);
      if (static_cast<std::int8_t>(s.value & 0xFF) != can::cia402::kModeCyclicSyncVelocity)
        return abort(co::abort_code::kValueRange);
      mode_ = can::cia402::kModeCyclicSyncVelocity;
      return done();
    case obj::kCyclePeriod:
      if (s.subindex != 0) return abort(co::abort_code::kNoSubindex);
      if (!write) return upload(cycle_us_, 4);
      if (!size_ok(4)) return abort(co::abort_code::kLengthMismatch);
      if (s.value < 250 || s.value > 100000) return abort(co::abort_code::kValueRange);
      cycle_us_ = s.value;
      return done();
    case obj::kModesDisplay:
      if (s.subindex != 0) return abort(co::abort_code::kNoSubindex);
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(static_cast<std::uint8_t>(mode_), 1);
    case obj::kProducerHeartbeat:
      if (s.subindex != 0) return abort(co::abort_code::kNoSubindex);
      if (!write) return upload(producer_ms_, 2);
      if (!size_ok(2)) return abort(co::abort_code::kLengthMismatch);
      producer_ms_ = static_cast<std::uint16_t>(s.value);
      return done();
    case obj::kConsumerHeartbeat:
      if (s.subindex == 0) {
        if (write) return abort(co::abort_code::kReadOnly);
        return upload(1, 1);
      }
      if (s.subindex != 1) return abort(co::abort_code::kNoSubindex);
      if (!write) return upload(consumer_, 4);
      if (!size_ok(4)) return abort(co::abort_code::kLengthMismatch);
      consumer_ = s.value;
      master_seen_ = false;
      master_lost_ = false;
      return done();
    case obj::kStatusword:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(statusword(), 2);
    case obj::kControlword:
      if (!write) return upload(controlword_, 2);
      if (!size_ok(2)) return abort(co::abort_code::kLengthMismatch);
      controlword_ = static_cast<std::uint16_t>(s.value);
      return done();
    case obj::kPositionActual:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(static_cast<std::uint32_t>(can::map::to_i32(plant_.position(), can::map::kPositionUnitRad, ok)), 4);
    case obj::kVelocityActual:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(static_cast<std::uint32_t>(can::map::to_i32(plant_.velocity(), can::map::kVelocityUnitRadS, ok)), 4);
    case obj::kErrorCode:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(error_code_, 2);
    case obj::kErrorRegister:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(error_code_ != 0 ? 0x81U : 0U, 1);
    default:
      return abort(co::abort_code::kNoObject);
  }
}

void DriveEmulator::apply_controlword() noexcept {
  const std::uint16_t c = controlword_;
  const bool reset_edge = (c & 0x80U) != 0 && (prev_controlword_ & 0x80U) == 0;
  prev_controlword_ = c;
  const bool disable_voltage = (c & 0x02U) == 0;
  const bool quick_stop = !disable_voltage && (c & 0x04U) == 0;
  const bool shutdown = (c & 0x87U) == 0x06U;
  const bool switch_on = (c & 0x8FU) == 0x07U;
  const bool enable = (c & 0x8FU) == 0x0FU;
  switch (state_) {
    case DriveState::kNotReadyToSwitchOn: state_ = DriveState::kSwitchOnDisabled; break;
    case DriveState::kSwitchOnDisabled:
      if (shutdown) state_ = DriveState::kReadyToSwitchOn;
      break;
    case DriveState::kReadyToSwitchOn:
      if (disable_voltage || quick_stop) state_ = DriveState::kSwitchOnDisabled;
      else if (switch_on) state_ = DriveState::kSwitchedOn;
      break;
    case DriveState::kSwitchedOn:
      if (disable_voltage || quick_stop) state_ = DriveState::kSwitchOnDisabled;
      else if (shutdown) state_ = DriveState::kReadyToSwitchOn;
      else if (enable) state_ = DriveState::kOperationEnabled;
      break;
    case DriveState::kOperationEnabled:
      if (disable_voltage) state_ = DriveState::kSwitchOnDisabled;
      else if (quick_stop) state_ = DriveState::kQuickStopActive;
      else if (shutdown) state_ = DriveState::kReadyToSwitchOn;
      else if (switch_on) state_ = DriveState::kSwitchedOn;
      break;
    case DriveState::kQuickStopActive:
      if (disable_voltage || std::abs(plant_.velocity()) < 1e-9) state_ = DriveState::kSwitchOnDisabled;
      break;
    case DriveState::kFaultReactionActive:
      if (std::abs(plant_.velocity()) < 1e-9) state_ = DriveState::kFault;
      break;
    case DriveState::kFault:
      if (reset_edge && !master_lost_) {
        state_ = DriveState::kSwitchOnDisabled;
        error_code_ = 0;
      }
      break;
    default: break;
  }
}

void DriveEmulator::on_sync(std::uint64_t now_us, can::FrameSink& out) noexcept {
  ++syncs_;
  // Cyclic synchronous mode: each SYNC is one communication cycle period (0x1006), whatever the
  // jitter of its arrival, so the motion (and the golden traces) do not depend on scheduling.
  const double dt = static_cast<double>(cycle_us_) * 1e-6;
  last_sync_us_ = now_us;
  apply_controlword();
  const bool drive_it = state_ == DriveState::kOperationEnabled && mode_ == can::cia402::kModeCyclicSyncVelocity;
  const double v_cmd = drive_it ? static_cast<double>(target_) * can::map::kVelocityUnitRadS : 0.0;
  // Quick stop and fault reaction ramp down at the plant's acceleration limit.
  const PlantStep st = plant_.step(v_cmd, dt);
  if (st.speed_limited != speed_limited_) {
    speed_limited_ = st.speed_limited;
  }
  if (st.position_limited && drive_it) {
    enter_fault(co::emcy::kPositionLimit, now_us, out);
  }
  if (fault_ == DriveFault::kCorruptPdo) {
    Frame f = can::map::encode_tpdo1(node_, {statusword(), 0, 0});
    f.len = 5;
    out.send(f);
    return;
  }
  bool ok = true;
  std::int32_t pos = can::map::to_i32(plant_.position(), can::map::kPositionUnitRad, ok);
  std::int16_t vel = can::map::to_i16(plant_.velocity(), can::map::kVelocity16UnitRadS, ok);
  if (fault_ == DriveFault::kFreezePosition) {
    pos = frozen_position_;
    vel = 0;
  }
  out.send(can::map::encode_tpdo1(node_, {statusword(), pos, vel}));
}

void DriveEmulator::on_frame(const Frame& f, std::uint64_t now_us, can::FrameSink& out) noexcept {
  if (fault_ == DriveFault::kSilent || f.is_error() || f.is_extended() || f.is_fd()) {
    return;
  }
  if (f.id == co::kNmtId) {
    co::Nmt n{};
    if (co::decode_nmt(f, n) != co::Status::kOk) {
      ++bad_frames_;
      return;
    }
    if (n.node == 0 || n.node == node_) {
      on_nmt(n.command, now_us, out);
    }
    return;
  }
  if (f.id == co::kSyncId) {
    int counter = 0;
    if (co::decode_sync(f, counter) != co::Status::kOk) {
      ++bad_frames_;
      return;
    }
    if (nmt_ == co::NmtState::kOperational) {
      on_sync(now_us, out);
    }
    return;
  }
  if (f.id == co::kSdoRxBase + node_) {
    if (nmt_ == co::NmtState::kStopped) {
      return;
    }
    std::uint8_t node = 0;
    co::Sdo s{};
    const co::Status st = co::decode_sdo_request(f, node, s);
    if (st != co::Status::kOk) {
      ++bad_frames_;
      if (st != co::Status::kWrongLength) {
        out.send(co::encode_sdo_response(node_, {co::SdoKind::kAbort, get_u16(f, 1), f.data[3], co::abort_code::kBadCommand, 0}));
      }
      return;
    }
    on_sdo(s, out);
    return;
  }
  if (f.id == co::kRpdo1Base + node_) {
    if (nmt_ != co::NmtState::kOperational) {
      return;
    }
    std::uint8_t node = 0;
    can::map::Rpdo1 p{};
    if (can::map::decode_rpdo1(f, node, p) != co::Status::kOk) {
      ++bad_frames_;
      emcy(co::emcy::kPdoLength, out);
      return;
    }
    controlword_ = p.controlword;
    target_ = p.target_velocity;
    return;
  }
  const std::uint32_t master = (consumer_ >> 16) & 0x7FU;
  if (consumer_ != 0 && f.id == co::kHeartbeatBase + master) {
    co::Heartbeat hb{};
    if (co::decode_heartbeat(f, hb) == co::Status::kOk && hb.state != co::NmtState::kBootUp) {
      master_hb_us_ = now_us;
      master_seen_ = true;
      master_lost_ = false;
    }
  }
}

void DriveEmulator::process(std::uint64_t now_us, can::FrameSink& out) noexcept {
  if (fault_ == DriveFault::kSilent) {
    return;
  }
  if (producer_ms_ != 0 && now_us - last_hb_sent_us_ >= producer_ms_ * 1000ULL) {
    heartbeat(out);
    last_hb_sent_us_ = now_us;
  }
  const std::uint32_t ms = consumer_ & 0xFFFFU;
  if (ms != 0 && master_seen_ && !master_lost_ && now_us > master_hb_us_ && now_us - master_hb_us_ > ms * 1000ULL) {
    master_lost_ = true;
    emcy(co::emcy::kHeartbeat, out);
    if (state_ == DriveState::kOperationEnabled || state_ == DriveState::kQuickStopActive) {
      error_code_ = co::emcy::kHeartbeat;
      state_ = DriveState::kFaultReactionActive;
    }
  }
  // Without SYNC (the master is gone) a fault reaction still has to bring the joint to rest.
  if ((state_ == DriveState::kFaultReactionActive || master_lost_) && last_sync_us_ != 0 &&
      now_us > last_sync_us_ + 20000) {
    plant_.step(0.0, static_cast<double>(now_us - last_sync_us_) * 1e-6);
    last_sync_us_ = now_us;
    if (state_ == DriveState::kFaultReactionActive && std::abs(plant_.velocity()) < 1e-9) {
      state_ = DriveState::kFault;
    }
  }
}

DriveBank::DriveBank(std::uint8_t first_node) noexcept {
  const auto lim = j2n6s200_plant_limits();
  const auto q0 = default_start_pose();
  for (std::size_t j = 0; j < drives_.size(); ++j) {
    drives_[j] = DriveEmulator{static_cast<std::uint8_t>(first_node + j), lim[j], q0[j]};
  }
}

void DriveBank::power_on(std::uint64_t now_us, can::FrameSink& out) noexcept {
  for (auto& d : drives_) d.power_on(now_us, out);
}

void DriveBank::on_frame(const Frame& f, std::uint64_t now_us, can::FrameSink& out) noexcept {
  for (auto& d : drives_) d.on_frame(f, now_us, out);
}

void DriveBank::process(std::uint64_t now_us, can::FrameSink& out) noexcept {
  for (auto& d : drives_) d.process(now_us, out);
}

bool DriveBank::inject(int node, DriveFault f, std::uint64_t now_us, can::FrameSink& out) noexcept {
  if (node < 0 || node > kDrives) {
    return false;
  }
  for (int j = 0; j < kDrives; ++j) {
    if (node == 0 || node == j + 1) drive(j).inject(f, now_us, out);
  }
  return true;
}

}  // namespace sim
