// can::device::Cia402Slave (see can/device/cia402_slave.hpp): NMT, the CiA 402 power state machine,
// faults, SYNC and the frames' dispatch. The dictionary and the PDOs: objects.cpp; the SDO server:
// sdo_server.cpp.
#include "can/device/cia402_slave.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "can/protocol/cia402.hpp"
#include "can/protocol/mapping.hpp"
#include "hal/base/enum_names.hpp"

namespace can::device {

namespace obj = co::obj;
using hal::DriveState;

namespace {
constexpr hal::EnumNames<DriveFault::kLocal> kFaultNames{
    "none", "silent", "fault", "corrupt-pdo", "freeze-position", "pre-operational", "stopped", "local"};
}  // namespace

const char* to_string(DriveFault f) noexcept { return kFaultNames.name(f); }

bool parse_fault(const char* s, DriveFault& out) noexcept { return s != nullptr && kFaultNames.parse(s, out); }

Cia402Slave::Cia402Slave(std::uint8_t node, Axis& axis) noexcept : node_{node}, axis_{&axis} {}

void Cia402Slave::reset_communication() noexcept {
  // CiA 301: reset communication restores the communication area (0x1000-0x1FFF) to its defaults,
  // the PDOs among it: the vendor-style default mapping of the EDS until the master writes its own.
  for (OdEntry& o : od_) {
    if (o.index >= 0x1000 && o.index < 0x2000) {
      o.value = o.default_value;
      o.text = o.default_text;
    }
  }
  producer_ms_ = static_cast<std::uint16_t>(od_default(obj::kProducerHeartbeat, 0, 0));
  consumer_ = od_default(obj::kConsumerHeartbeat, 1, 0);
  cycle_us_ = od_default(obj::kCyclePeriod, 0, 4000);
  error_behaviour_ = static_cast<std::uint8_t>(od_default(obj::kErrorBehaviour, 1, 0));
  master_seen_ = false;
  master_lost_ = false;
  length_emcy_sent_ = false;
  for (std::uint16_t k = 0; k < 4; ++k) {
    load_pdo(rpdo_[k], static_cast<std::uint16_t>(obj::kRpdoComm + k), static_cast<std::uint16_t>(obj::kRpdoMap + k));
    load_pdo(tpdo_[k], static_cast<std::uint16_t>(obj::kTpdoComm + k), static_cast<std::uint16_t>(obj::kTpdoMap + k));
  }
}

void Cia402Slave::power_on(std::uint64_t now_us, co::FrameSink& out) noexcept {
  for (OdEntry& o : od_) {
    o.value = o.default_value;
    o.text = o.default_text;
  }
  reset_communication();
  set_factor(factor_defaults());
  quick_stop_option_ = static_cast<std::int16_t>(od_default(obj::kQuickStopOption, 0, 2));
  abort_connection_ = static_cast<std::int16_t>(od_default(obj::kAbortConnection, 0, 1));
  ip_value_ = static_cast<std::uint8_t>(od_default(obj::kInterpolationPeriod, 1, 1));
  ip_index_ = static_cast<std::int8_t>(static_cast<std::uint8_t>(od_default(obj::kInterpolationPeriod, 2, 0xFD)));
  mode_ = static_cast<std::int8_t>(static_cast<std::uint8_t>(od_default(obj::kModesOfOperation, 0, 0)));
  // Looked up once: the cycle reads them every SYNC.
  supported_modes_ = od_default(co::obj::kSupportedModes, 0, 0);
  const auto index_of = [this](std::uint16_t index, std::uint8_t sub) {
    const OdEntry* o = od_find(index, sub);
    return o != nullptr ? static_cast<int>(o - od_.data()) : -1;
  };
  target_position_ = index_of(0x607A, 0);
  ip_setpoint_ = index_of(0x60C1, 1);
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

std::uint16_t Cia402Slave::statusword() const noexcept {
  std::uint16_t s = co::encode_state(state_);
  if (state_ != DriveState::kSwitchOnDisabled && state_ != DriveState::kNotReadyToSwitchOn &&
      state_ != DriveState::kQuickStopActive && state_ != DriveState::kFault &&
      state_ != DriveState::kFaultReactionActive) {
    s = static_cast<std::uint16_t>(s | co::sw::kQuickStop);
  }
  if (remote_) {
    s = static_cast<std::uint16_t>(s | co::sw::kRemote);
  }
  if (state_ == DriveState::kOperationEnabled || state_ == DriveState::kSwitchedOn) {
    s = static_cast<std::uint16_t>(s | co::sw::kVoltageEnabled);
  }
  if (speed_limited_) {
    s = static_cast<std::uint16_t>(s | co::sw::kInternalLimit);
  }
  if (std::abs(axis_->velocity() - static_cast<double>(target_) * units_.velocity_rad_s) < 1e-3) {
    s = static_cast<std::uint16_t>(s | co::sw::kTargetReached);
  }
  return s;
}

bool Cia402Slave::mode_supported(std::int8_t m) const noexcept {
  std::uint32_t bit = 0;
  switch (m) {  // CiA 402 0x6502: bit 2 pv, 6 ip, 7 csp, 8 csv
    case kModePv: bit = 1U << 2; break;
    case kModeIp: bit = 1U << 6; break;
    case kModeCsp: bit = 1U << 7; break;
    case kModeCsv: bit = 1U << 8; break;
    default: return false;
  }
  return (supported_modes_ & bit) != 0;
}

void Cia402Slave::emcy(std::uint16_t code, co::FrameSink& out) noexcept {
  out.send(co::encode_emcy({node_, code, co::error_register_of(code), {}}));
}

void Cia402Slave::heartbeat(co::FrameSink& out) noexcept { out.send(co::encode_heartbeat(node_, nmt_)); }

void Cia402Slave::enter_fault(std::uint16_t code, std::uint64_t /*now_us*/, co::FrameSink& out) noexcept {
  if (state_ == DriveState::kFault || state_ == DriveState::kFaultReactionActive) {
    return;
  }
  error_code_ = code;
  state_ = DriveState::kFaultReactionActive;
  emcy(code, out);
}

void Cia402Slave::inject(DriveFault f, std::uint64_t now_us, co::FrameSink& out) noexcept {
  if (f == DriveFault::kFault) {
    enter_fault(co::emcy::kTemperature, now_us, out);
    fault_ = DriveFault::kNone;  // one-shot: the cause is gone, a fault reset recovers
    return;
  }
  if (f == DriveFault::kFreezePosition) {
    bool ok = true;
    frozen_position_ = co::to_i32(axis_->position(), units_.position_rad, ok);
  }
  if (f == DriveFault::kPreOperational || f == DriveFault::kStopped) {
    // One-shot, as an operator's local NMT command would be: the drive stays there until the
    // master starts it again.
    enter_nmt(f == DriveFault::kStopped ? co::NmtState::kStopped : co::NmtState::kPreOperational, now_us, out);
    return;
  }
  if (f == DriveFault::kLocal || (f == DriveFault::kNone && fault_ == DriveFault::kLocal)) {
    remote_ = f != DriveFault::kLocal;
  }
  if (f == DriveFault::kNone && fault_ == DriveFault::kSilent) {
    master_hb_us_ = now_us;  // do not blame the master for our own silence
  }
  fault_ = f;
}

void Cia402Slave::enter_nmt(co::NmtState st, std::uint64_t now_us, co::FrameSink& out) noexcept {
  if (nmt_ == st) {
    return;
  }
  nmt_ = st;
  if (producer_ms_ != 0) {
    heartbeat(out);  // state changes are announced at once
    last_hb_sent_us_ = now_us;
  }
}

void Cia402Slave::on_nmt(co::NmtCommand c, std::uint64_t now_us, co::FrameSink& out) noexcept {
  switch (c) {
    case co::NmtCommand::kStart:
      if (nmt_ != co::NmtState::kOperational) {
        for (auto& p : tpdo_) p.sent = false;  // event-driven TPDOs go out once on entering
      }
      nmt_ = co::NmtState::kOperational;
      break;
    case co::NmtCommand::kStop: nmt_ = co::NmtState::kStopped; break;
    case co::NmtCommand::kEnterPreOperational: nmt_ = co::NmtState::kPreOperational; break;
    case co::NmtCommand::kResetNode:
      error_code_ = 0;
      axis_->stop();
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

void Cia402Slave::apply_controlword() noexcept {
  if (!remote_) {
    return;  // local control: the controlword from the bus is not acted on
  }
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
      if (disable_voltage || std::abs(axis_->velocity()) < 1e-9) state_ = DriveState::kSwitchOnDisabled;
      break;
    case DriveState::kFaultReactionActive:
      if (std::abs(axis_->velocity()) < 1e-9) state_ = DriveState::kFault;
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

void Cia402Slave::on_sync(std::uint64_t now_us, co::FrameSink& out) noexcept {
  ++syncs_;
  // Cyclic synchronous mode: each SYNC is one communication cycle period (0x1006), whatever the
  // jitter of its arrival, so the motion (and the golden traces) do not depend on scheduling.
  const double dt = static_cast<double>(cycle_us_) * 1e-6;
  last_sync_us_ = now_us;
  const bool was_fault = state_ == DriveState::kFault;
  apply_controlword();
  if (was_fault && state_ != DriveState::kFault) {
    emcy(co::emcy::kNoError, out);  // error reset (CiA 301): the error is gone
  }
  const bool drive_it = state_ == DriveState::kOperationEnabled && mode_supported(mode_);
  double v_cmd = 0.0;
  if (drive_it) {
    switch (mode_) {
      case kModeCsp:
      case kModeIp: {
        // The position set-point (0x607A, or 0x60C1:01 with controlword bit 4, "enable ip mode"),
        // reached within this SYNC period as far as the axis's limits allow.
        const int k = mode_ == kModeCsp ? target_position_ : ip_setpoint_;
        const OdEntry* t = k >= 0 && k < static_cast<int>(od_.size()) ? &od_[static_cast<std::size_t>(k)] : nullptr;
        if (t != nullptr && (mode_ == kModeCsp || (controlword_ & 0x0010U) != 0)) {
          const double target = static_cast<double>(static_cast<std::int32_t>(t->value)) * units_.position_rad;
          v_cmd = (target - axis_->position()) / dt;
        }
        break;
      }
      default: v_cmd = static_cast<double>(target_) * units_.velocity_rad_s; break;  // CSV, PV
    }
  }
  // Quick stop and fault reaction ramp down at the plant's acceleration limit.
  const AxisStep st = axis_->step(v_cmd, dt);
  if (st.speed_limited != speed_limited_) {
    speed_limited_ = st.speed_limited;
  }
  if (st.position_limited && drive_it) {
    enter_fault(co::emcy::kPositionLimit, now_us, out);
  }
  send_tpdos(true, out);
}

void Cia402Slave::on_frame(const co::Frame& f, std::uint64_t now_us, co::FrameSink& out) noexcept {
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
    if (sdo_segmented(f, out)) {
      return;
    }
    std::uint8_t node = 0;
    co::Sdo s{};
    const co::Status st = co::decode_sdo_request(f, node, s);
    if (st != co::Status::kOk) {
      ++bad_frames_;
      if (st != co::Status::kWrongLength) {
        out.send(co::encode_sdo_response(node_, {co::SdoKind::kAbort, co::get_u16(f, 1), f.data[3], co::abort_code::kBadCommand, 0}));
      }
      return;
    }
    on_sdo(s, out);
    return;
  }
  for (Pdo& p : rpdo_) {
    if ((p.cob_id & co::kPdoDisabled) == 0 && f.id == (p.cob_id & 0x7FFU)) {
      if (nmt_ == co::NmtState::kOperational) on_rpdo(p, f, out);
      return;
    }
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

void Cia402Slave::process(std::uint64_t now_us, co::FrameSink& out) noexcept {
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
    // 0x6007 (abort connection option): 1 = fault; 0x1029:1 then decides the NMT state.
    if ((state_ == DriveState::kOperationEnabled || state_ == DriveState::kQuickStopActive) && abort_connection_ != 0) {
      error_code_ = co::emcy::kHeartbeat;
      state_ = DriveState::kFaultReactionActive;
    }
    if (nmt_ == co::NmtState::kOperational && error_behaviour_ != 1) {
      enter_nmt(error_behaviour_ == 2 ? co::NmtState::kStopped : co::NmtState::kPreOperational, now_us, out);
    }
  }
  // Without SYNC (the master is gone) a fault reaction still has to bring the joint to rest.
  if ((state_ == DriveState::kFaultReactionActive || master_lost_) && last_sync_us_ == 0) {
    last_sync_us_ = now_us;  // no SYNC yet: the reaction runs on the drive's own time from here
  }
  if ((state_ == DriveState::kFaultReactionActive || master_lost_) && last_sync_us_ != 0 &&
      now_us > last_sync_us_ + 20000) {
    axis_->step(0.0, static_cast<double>(now_us - last_sync_us_) * 1e-6);
    last_sync_us_ = now_us;
    if (state_ == DriveState::kFaultReactionActive && std::abs(axis_->velocity()) < 1e-9) {
      state_ = DriveState::kFault;
    }
  }
}

}  // namespace can::device
