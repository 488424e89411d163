#include "sim/drive_emulator.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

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
    case DriveFault::kPreOperational: return "pre-operational";
    case DriveFault::kStopped: return "stopped";
    case DriveFault::kLocal: return "local";
  }
  return "?";
}

bool parse_fault(const char* s, DriveFault& out) noexcept {
  const DriveFault all[] = {DriveFault::kNone,           DriveFault::kSilent,         DriveFault::kFault,
                            DriveFault::kCorruptPdo,     DriveFault::kFreezePosition, DriveFault::kPreOperational,
                            DriveFault::kStopped,        DriveFault::kLocal};
  for (DriveFault f : all) {
    if (s != nullptr && std::strcmp(s, to_string(f)) == 0) {
      out = f;
      return true;
    }
  }
  return false;
}

const can::eds::Dictionary& shipped_eds() noexcept {
  static const can::eds::Dictionary d = [] {
    can::eds::Dictionary out;
    std::string error;
    if (!can::eds::load_text("ivpf_cia402_drive.eds (compiled in)", shipped_eds_text(), out, error)) {
      std::fprintf(stderr, "%s\n", error.c_str());  // a build defect: test_can_bus_file checks the file
    }
    return out;
  }();
  return d;
}

namespace {
// Parsed at program start, not inside the first emulator's user (a test's leak count sees only that).
[[maybe_unused]] const can::eds::Dictionary& kShippedAtStart = shipped_eds();
}  // namespace

DriveEmulator::DriveEmulator() noexcept : DriveEmulator(1, JointPlantLimits{}, 0.0) {}

DriveEmulator::DriveEmulator(std::uint8_t node, const JointPlantLimits& limits, double q0) noexcept
    : node_{node}, plant_{limits, q0} {
  std::string error;
  if (!load_dictionary(shipped_eds(), error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
  }
}

bool DriveEmulator::load_dictionary(const can::eds::Dictionary& eds, std::string& error) {
  std::vector<OdEntry> od;
  od.reserve(eds.entries.size());
  for (const can::eds::Entry& e : eds.entries) {
    OdEntry o;
    o.index = e.index;
    o.subindex = e.subindex;
    o.data_type = e.data_type;
    o.access = e.access;
    o.pdo_mapping = e.pdo_mapping;
    if (can::eds::type_size(e.data_type) == 0) {
      o.default_text = e.default_value;  // VISIBLE_STRING and the like
    } else if (!can::eds::default_number(eds, e, node_, o.default_value, error)) {
      return false;
    }
    o.value = o.default_value;
    o.text = o.default_text;
    od.push_back(std::move(o));
  }
  od_ = std::move(od);
  set_factor(factor_defaults());
  return true;
}

OdEntry* DriveEmulator::od_find(std::uint16_t index, std::uint8_t sub) noexcept {
  for (OdEntry& o : od_) {
    if (o.index == index && o.subindex == sub) return &o;
  }
  return nullptr;
}

const OdEntry* DriveEmulator::od_find(std::uint16_t index, std::uint8_t sub) const noexcept {
  for (const OdEntry& o : od_) {
    if (o.index == index && o.subindex == sub) return &o;
  }
  return nullptr;
}

std::uint32_t DriveEmulator::od_default(std::uint16_t index, std::uint8_t sub, std::uint32_t fallback) const noexcept {
  const OdEntry* o = od_find(index, sub);
  return o != nullptr ? o->default_value : fallback;
}

can::FactorGroup DriveEmulator::factor_defaults() const noexcept {
  const can::FactorGroup& v = kVendorFactor;  // an EDS without the factor group: fixed units
  return {od_default(obj::kEncoderResolution, 1, v.encoder_increments),
          od_default(obj::kEncoderResolution, 2, v.encoder_revolutions),
          od_default(obj::kGearRatio, 1, v.gear_motor_revolutions),
          od_default(obj::kGearRatio, 2, v.gear_shaft_revolutions),
          od_default(obj::kSiUnitVelocity, 0, v.si_unit_velocity)};
}

const char* DriveEmulator::label() const noexcept {
  const OdEntry* o = od_find(0x2000, 0);
  return o != nullptr ? o->text.c_str() : "";
}

void DriveEmulator::set_factor(const can::FactorGroup& f) noexcept {
  can::DriveUnits u;
  if (can::units_of(f, u)) {
    factor_ = f;
    units_ = u;
  }
}

void DriveEmulator::set_factor_defaults(const can::FactorGroup& f) noexcept {
  const std::pair<std::uint16_t, std::uint8_t> objs[] = {{obj::kEncoderResolution, 1}, {obj::kEncoderResolution, 2},
                                                         {obj::kGearRatio, 1}, {obj::kGearRatio, 2},
                                                         {obj::kSiUnitVelocity, 0}};
  const std::uint32_t values[] = {f.encoder_increments, f.encoder_revolutions, f.gear_motor_revolutions,
                                  f.gear_shaft_revolutions, f.si_unit_velocity};
  for (int i = 0; i < 5; ++i) {
    if (OdEntry* o = od_find(objs[i].first, objs[i].second)) o->default_value = o->value = values[i];
  }
  set_factor(f);
}

bool DriveEmulator::sdo_segmented(const Frame& f, can::FrameSink& out) noexcept {
  using co::SdoFrame;
  using co::SdoFrameKind;
  SdoFrame in;
  if (co::decode_sdo_frame(f, false, in) != co::Status::kOk) return false;
  SdoFrame r;
  r.node = node_;
  r.index = in.index;
  r.subindex = in.subindex;
  auto abort = [&](std::uint32_t code) {
    SdoFrame a;
    a.kind = SdoFrameKind::kAbort;
    a.node = node_;
    a.index = seg_.active ? seg_.index : in.index;
    a.subindex = seg_.active ? seg_.subindex : in.subindex;
    a.value = code;
    seg_.active = false;
    out.send(co::encode_sdo_frame(a, true));
    return true;
  };
  OdEntry* const obj_entry = od_find(in.index, in.subindex);
  const bool string_object = obj_entry != nullptr && obj_entry->data_type == 0x0009;  // VISIBLE_STRING
  const bool writable = obj_entry != nullptr && obj_entry->access != can::eds::Access::kRo &&
                        obj_entry->access != can::eds::Access::kConst;
  switch (in.kind) {
    case SdoFrameKind::kInitUpload: {
      if (!string_object) return false;  // the expedited path answers the others
      if (obj_entry->access == can::eds::Access::kWo) return abort(co::abort_code::kWriteOnly);
      const std::string& text = obj_entry->text;
      const std::size_t n = text.size() < seg_.buf.size() ? text.size() : seg_.buf.size();
      if (n <= 4) {
        r.kind = SdoFrameKind::kInitUploadResponse;
        r.expedited = r.size_indicated = true;
        r.len = static_cast<std::uint8_t>(n);
        for (std::size_t i = 0; i < n; ++i) r.value |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(text[i])) << (8U * i);
        out.send(co::encode_sdo_frame(r, true));
        return true;
      }
      seg_ = {};
      seg_.active = seg_.upload = true;
      seg_.index = in.index;
      seg_.subindex = in.subindex;
      seg_.size = static_cast<std::uint8_t>(n);
      std::memcpy(seg_.buf.data(), text.data(), n);
      r.kind = SdoFrameKind::kInitUploadResponse;
      r.size_indicated = true;
      r.value = static_cast<std::uint32_t>(n);
      out.send(co::encode_sdo_frame(r, true));
      return true;
    }
    case SdoFrameKind::kUploadSegmentRequest: {
      if (!seg_.active || !seg_.upload) return abort(co::abort_code::kBadCommand);
      if (in.toggle != seg_.toggle) return abort(co::abort_code::kToggleBit);
      const std::uint8_t n = static_cast<std::uint8_t>(seg_.size - seg_.pos < 7 ? seg_.size - seg_.pos : 7);
      r.kind = SdoFrameKind::kUploadSegment;
      r.toggle = seg_.toggle;
      r.len = n;
      std::memcpy(r.data.data(), seg_.buf.data() + seg_.pos, n);
      seg_.pos = static_cast<std::uint8_t>(seg_.pos + n);
      r.last = seg_.pos >= seg_.size;
      seg_.toggle = !seg_.toggle;
      if (r.last) seg_.active = false;
      out.send(co::encode_sdo_frame(r, true));
      return true;
    }
    case SdoFrameKind::kInitDownload: {
      if (in.expedited && !string_object) return false;
      if (obj_entry == nullptr) return abort(co::abort_code::kNoObject);
      if (!string_object) return abort(co::abort_code::kLengthMismatch);  // only strings take segments
      if (!writable) return abort(co::abort_code::kReadOnly);
      if (in.expedited) {
        const std::size_t n = in.len != 0 ? in.len : 4;
        obj_entry->text.clear();
        for (std::size_t i = 0; i < n; ++i) obj_entry->text += static_cast<char>((in.value >> (8U * i)) & 0xFFU);
        r.kind = SdoFrameKind::kInitDownloadResponse;
        out.send(co::encode_sdo_frame(r, true));
        return true;
      }
      if (in.size_indicated && in.value > seg_.buf.size()) return abort(co::abort_code::kTooLong);
      seg_ = {};
      seg_.active = true;
      seg_.index = in.index;
      seg_.subindex = in.subindex;
      seg_.expect = static_cast<std::uint8_t>(in.size_indicated ? in.value : 0);
      r.kind = SdoFrameKind::kInitDownloadResponse;
      out.send(co::encode_sdo_frame(r, true));
      return true;
    }
    case SdoFrameKind::kDownloadSegment: {
      if (!seg_.active || seg_.upload) return abort(co::abort_code::kBadCommand);
      if (in.toggle != seg_.toggle) return abort(co::abort_code::kToggleBit);
      if (seg_.size + in.len > seg_.buf.size()) return abort(co::abort_code::kTooLong);
      std::memcpy(seg_.buf.data() + seg_.size, in.data.data(), in.len);
      seg_.size = static_cast<std::uint8_t>(seg_.size + in.len);
      if (in.last) {
        if (seg_.expect != 0 && seg_.size != seg_.expect) return abort(co::abort_code::kLengthMismatch);
        if (OdEntry* target = od_find(seg_.index, seg_.subindex)) {
          target->text.assign(reinterpret_cast<const char*>(seg_.buf.data()), seg_.size);
        }
        seg_.active = false;
      }
      r = {};
      r.node = node_;
      r.kind = SdoFrameKind::kDownloadSegmentResponse;
      r.toggle = seg_.toggle;
      seg_.toggle = !seg_.toggle;
      out.send(co::encode_sdo_frame(r, true));
      return true;
    }
    case SdoFrameKind::kAbort:
      seg_.active = false;
      return false;  // the expedited path ignores aborts too
    default:
      return false;
  }
}

void DriveEmulator::load_pdo(Pdo& p, std::uint16_t comm, std::uint16_t mapping) const noexcept {
  // A PDO the EDS does not have is not valid (and cannot be configured: its objects are not served).
  p = {};
  p.cob_id = od_default(comm, 1, can::cia402::kPdoDisabled);
  p.type = static_cast<std::uint8_t>(od_default(comm, 2, 255));
  const std::uint32_t n = od_default(mapping, 0, 0);
  p.count = static_cast<std::uint8_t>(n <= p.map.size() ? n : 0);
  for (std::size_t i = 0; i < p.map.size(); ++i) {
    p.map[i] = od_default(mapping, static_cast<std::uint8_t>(i + 1), 0);
  }
}

void DriveEmulator::reset_communication() noexcept {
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

void DriveEmulator::power_on(std::uint64_t now_us, can::FrameSink& out) noexcept {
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
  if (remote_) {
    s = static_cast<std::uint16_t>(s | can::cia402::sw::kRemote);
  }
  if (state_ == DriveState::kOperationEnabled || state_ == DriveState::kSwitchedOn) {
    s = static_cast<std::uint16_t>(s | can::cia402::sw::kVoltageEnabled);
  }
  if (speed_limited_) {
    s = static_cast<std::uint16_t>(s | can::cia402::sw::kInternalLimit);
  }
  if (std::abs(plant_.velocity() - static_cast<double>(target_) * units_.velocity_rad_s) < 1e-3) {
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
    frozen_position_ = can::map::to_i32(plant_.position(), units_.position_rad, ok);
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

void DriveEmulator::enter_nmt(co::NmtState st, std::uint64_t now_us, can::FrameSink& out) noexcept {
  if (nmt_ == st) {
    return;
  }
  nmt_ = st;
  if (producer_ms_ != 0) {
    heartbeat(out);  // state changes are announced at once
    last_hb_sent_us_ = now_us;
  }
}

void DriveEmulator::on_nmt(co::NmtCommand c, std::uint64_t now_us, can::FrameSink& out) noexcept {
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
  // The EDS decides what exists, its access and its size; behaviours below act on what it has.
  OdEntry* const entry = od_find(s.index, s.subindex);
  if (entry == nullptr) {
    bool index_known = false;
    for (const OdEntry& o : od_) index_known = index_known || o.index == s.index;
    return abort(index_known ? co::abort_code::kNoSubindex : co::abort_code::kNoObject);
  }
  if (write && (entry->access == can::eds::Access::kRo || entry->access == can::eds::Access::kConst)) {
    return abort(co::abort_code::kReadOnly);
  }
  if (!write && entry->access == can::eds::Access::kWo) return abort(co::abort_code::kWriteOnly);
  const int type_size = can::eds::type_size(entry->data_type);
  if (type_size == 0 || type_size > 4) return abort(co::abort_code::kUnsupportedAccess);  // strings: segmented path
  if (write && !size_ok(static_cast<std::uint8_t>(type_size))) return abort(co::abort_code::kLengthMismatch);
  // An object without a behaviour: its value, as the EDS gave it or as last written.
  auto plain = [&]() {
    if (!write) return upload(entry->value, static_cast<std::uint8_t>(type_size));
    entry->value = type_size == 4 ? s.value : s.value & ((1U << (8 * type_size)) - 1U);
    return done();
  };
  if ((s.index >= obj::kRpdoComm && s.index < obj::kRpdoComm + 4) || (s.index >= obj::kRpdoMap && s.index < obj::kRpdoMap + 4) ||
      (s.index >= obj::kTpdoComm && s.index < obj::kTpdoComm + 4) || (s.index >= obj::kTpdoMap && s.index < obj::kTpdoMap + 4)) {
    return sdo_pdo(s, write, out);
  }
  switch (s.index) {
    case obj::kErrorBehaviour:
      if (s.subindex == 0) return plain();
      if (s.subindex != 1) return abort(co::abort_code::kNoSubindex);
      if (!write) return upload(error_behaviour_, 1);
      if (!size_ok(1)) return abort(co::abort_code::kLengthMismatch);
      if (s.value > 2) return abort(co::abort_code::kValueRange);
      error_behaviour_ = static_cast<std::uint8_t>(s.value);
      return done();
    case obj::kQuickStopOption:
    case obj::kAbortConnection: {
      if (s.subindex != 0) return abort(co::abort_code::kNoSubindex);
      std::int16_t& v = s.index == obj::kQuickStopOption ? quick_stop_option_ : abort_connection_;
      if (!write) return upload(static_cast<std::uint16_t>(v), 2);
      if (!size_ok(2)) return abort(co::abort_code::kLengthMismatch);
      const auto w = static_cast<std::int16_t>(s.value & 0xFFFFU);
      const std::int16_t hi = s.index == obj::kQuickStopOption ? 8 : 3;
      if (w < 0 || w > hi) return abort(co::abort_code::kValueRange);
      v = w;
      return done();
    }
    case obj::kInterpolationPeriod:
      if (s.subindex == 0) return plain();
      if (s.subindex == 1) {
        if (!write) return upload(ip_value_, 1);
        if (!size_ok(1)) return abort(co::abort_code::kLengthMismatch);
        ip_value_ = static_cast<std::uint8_t>(s.value);
        return done();
      }
      if (s.subindex == 2) {
        if (!write) return upload(static_cast<std::uint8_t>(ip_index_), 1);
        if (!size_ok(1)) return abort(co::abort_code::kLengthMismatch);
        {
          const auto e = static_cast<std::int8_t>(s.value & 0xFFU);
          if (e < -6 || e > 0) return abort(co::abort_code::kValueRange);
          ip_index_ = e;
        }
        return done();
      }
      return abort(co::abort_code::kNoSubindex);
    case obj::kEncoderResolution:
    case obj::kGearRatio: {
      if (s.subindex == 0) return plain();
      if (s.subindex > 2) return abort(co::abort_code::kNoSubindex);
      const bool enc = s.index == obj::kEncoderResolution;
      std::uint32_t& v = enc ? (s.subindex == 1 ? factor_.encoder_increments : factor_.encoder_revolutions)
                             : (s.subindex == 1 ? factor_.gear_motor_revolutions : factor_.gear_shaft_revolutions);
      if (!write) return upload(v, 4);
      if (!size_ok(4)) return abort(co::abort_code::kLengthMismatch);
      if (s.value == 0) return abort(co::abort_code::kValueRange);
      can::FactorGroup f = factor_;
      (enc ? (s.subindex == 1 ? f.encoder_increments : f.encoder_revolutions)
           : (s.subindex == 1 ? f.gear_motor_revolutions : f.gear_shaft_revolutions)) = s.value;
      set_factor(f);
      return done();
    }
    case obj::kSiUnitVelocity: {
      if (s.subindex != 0) return abort(co::abort_code::kNoSubindex);
      if (!write) return upload(factor_.si_unit_velocity, 4);
      if (!size_ok(4)) return abort(co::abort_code::kLengthMismatch);
      double unit = 0.0;
      if (!can::si_velocity_unit(s.value, unit)) return abort(co::abort_code::kValueRange);
      can::FactorGroup f = factor_;
      f.si_unit_velocity = s.value;
      set_factor(f);
      return done();
    }
    case obj::kTargetVelocity:
      if (s.subindex != 0) return abort(co::abort_code::kNoSubindex);
      if (!write) return upload(static_cast<std::uint32_t>(target_), 4);
      if (!size_ok(4)) return abort(co::abort_code::kLengthMismatch);
      target_ = static_cast<std::int32_t>(s.value);
      return done();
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
      if (s.subindex == 0) return plain();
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
      return upload(static_cast<std::uint32_t>(can::map::to_i32(plant_.position(), units_.position_rad, ok)), 4);
    case obj::kVelocityActual:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(static_cast<std::uint32_t>(can::map::to_i32(plant_.velocity(), units_.velocity_rad_s, ok)), 4);
    case obj::kVelocityActual16:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(static_cast<std::uint16_t>(can::map::to_i16(plant_.velocity(), units_.velocity16_rad_s, ok)), 2);
    case obj::kErrorCode:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(error_code_, 2);
    case obj::kErrorRegister:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(error_code_ != 0 ? 0x81U : 0U, 1);
    default:
      return plain();
  }
}

std::uint32_t DriveEmulator::read_object(std::uint32_t entry, std::uint32_t& value) const noexcept {
  const auto index = static_cast<std::uint16_t>(entry >> 16);
  const auto sub = static_cast<std::uint8_t>((entry >> 8) & 0xFFU);
  const auto bits = static_cast<std::uint8_t>(entry & 0xFFU);
  // The EDS says what may be mapped (PDOMapping=1) and its length.
  const OdEntry* o = od_find(index, sub);
  if (o == nullptr) return co::abort_code::kNoObject;
  if (!o->pdo_mapping || can::eds::type_size(o->data_type) * 8 != bits) return co::abort_code::kNotMappable;
  bool ok = true;
  switch (index) {
    case obj::kControlword: value = controlword_; break;
    case obj::kStatusword: value = statusword(); break;
    case obj::kModesOfOperation: value = static_cast<std::uint8_t>(mode_); break;
    case obj::kModesDisplay: value = static_cast<std::uint8_t>(mode_); break;
    case obj::kErrorCode: value = error_code_; break;
    case obj::kErrorRegister: value = error_code_ != 0 ? 0x81U : 0U; break;
    case obj::kTargetVelocity: value = static_cast<std::uint32_t>(target_); break;
    case obj::kPositionActual:
      value = static_cast<std::uint32_t>(fault_ == DriveFault::kFreezePosition
                                             ? frozen_position_
                                             : can::map::to_i32(plant_.position(), units_.position_rad, ok));
      break;
    case obj::kVelocityActual:
      value = fault_ == DriveFault::kFreezePosition
                  ? 0U
                  : static_cast<std::uint32_t>(can::map::to_i32(plant_.velocity(), units_.velocity_rad_s, ok));
      break;
    case obj::kVelocityActual16:
      value = fault_ == DriveFault::kFreezePosition
                  ? 0U
                  : static_cast<std::uint16_t>(can::map::to_i16(plant_.velocity(), units_.velocity16_rad_s, ok));
      break;
    default: value = o->value; break;  // no behaviour: the object's value
  }
  return 0;
}

bool DriveEmulator::write_object(std::uint32_t entry, std::uint32_t value) noexcept {
  switch (entry >> 16) {
    case obj::kControlword: controlword_ = static_cast<std::uint16_t>(value); return true;
    case obj::kTargetVelocity: target_ = static_cast<std::int32_t>(value); return true;
    case obj::kModesOfOperation:
      if (static_cast<std::int8_t>(value & 0xFFU) == can::cia402::kModeCyclicSyncVelocity) {
        mode_ = can::cia402::kModeCyclicSyncVelocity;
      }
      return true;
    default:
      if (OdEntry* o = od_find(static_cast<std::uint16_t>(entry >> 16), static_cast<std::uint8_t>((entry >> 8) & 0xFFU))) {
        o->value = value;
        return true;
      }
      return false;
  }
}

// 0 when `entry` may be mapped into a receive (or transmit) PDO, else the abort code.
std::uint32_t DriveEmulator::check_mapping(bool receive, std::uint32_t entry) const noexcept {
  std::uint32_t v = 0;
  const std::uint32_t r = read_object(entry, v);
  if (r != 0) return r;
  const OdEntry* o = od_find(static_cast<std::uint16_t>(entry >> 16), static_cast<std::uint8_t>((entry >> 8) & 0xFFU));
  using can::eds::Access;
  if (receive && o->access != Access::kRw && o->access != Access::kWo && o->access != Access::kRww) {
    return co::abort_code::kNotMappable;  // read-only objects cannot be received
  }
  if (!receive && o->access == Access::kWo) return co::abort_code::kNotMappable;
  return 0;
}

void DriveEmulator::sdo_pdo(const co::Sdo& s, bool write, can::FrameSink& out) noexcept {
  using co::SdoKind;
  auto reply = [&](SdoKind k, std::uint32_t v, std::uint8_t size) {
    out.send(co::encode_sdo_response(node_, {k, s.index, s.subindex, v, size}));
  };
  auto abort = [&](std::uint32_t code) { reply(SdoKind::kAbort, code, 0); };
  auto done = [&]() { reply(SdoKind::kDownloadResponse, 0, 0); };
  const std::uint16_t base = s.index & 0xFF00U;
  const bool receive = base == obj::kRpdoComm || base == obj::kRpdoMap;
  const bool comm = base == obj::kRpdoComm || base == obj::kTpdoComm;
  Pdo& p = (receive ? rpdo_ : tpdo_)[static_cast<std::size_t>(s.index & 0x3U)];
  const bool valid = (p.cob_id & can::cia402::kPdoDisabled) == 0;
  auto size_ok = [&](std::uint8_t want) { return s.size == 0 || s.size == want; };
  if (comm) {
    switch (s.subindex) {
      case 0: return write ? abort(co::abort_code::kReadOnly) : reply(SdoKind::kUploadResponse, 2, 1);
      case 1: {
        if (!write) return reply(SdoKind::kUploadResponse, p.cob_id, 4);
        if (!size_ok(4)) return abort(co::abort_code::kLengthMismatch);
        const bool new_valid = (s.value & can::cia402::kPdoDisabled) == 0;
        const std::uint32_t id = s.value & 0x1FFFFFFFU;
        // No extended frames; a valid PDO's identifier changes only through disabling it (CiA 301).
        if ((s.value & 0x20000000U) != 0 || id > 0x7FF) return abort(co::abort_code::kValueRange);
        if (valid && new_valid && id != (p.cob_id & 0x7FFU)) return abort(co::abort_code::kValueRange);
        if (new_valid && (id < 0x081 || (id >= 0x581 && id <= 0x67F) || id >= 0x701))
          return abort(co::abort_code::kValueRange);  // restricted COB-IDs (CiA 301 7.3.5)
        p.cob_id = s.value & 0x800007FFU;
        p.syncs = 0;
        p.sent = false;
        return done();
      }
      case 2: {
        if (!write) return reply(SdoKind::kUploadResponse, p.type, 1);
        if (!size_ok(1)) return abort(co::abort_code::kLengthMismatch);
        const std::uint32_t t = s.value & 0xFFU;
        const bool ok = t <= 240 || t >= (receive ? 254U : 252U);
        if (!ok) return abort(co::abort_code::kValueRange);
        p.type = static_cast<std::uint8_t>(t);
        return done();
      }
      default: return abort(co::abort_code::kNoSubindex);
    }
  }
  // Mapping parameter.
  if (s.subindex > 8) return abort(co::abort_code::kNoSubindex);
  if (!write) {
    if (s.subindex == 0) return reply(SdoKind::kUploadResponse, p.count, 1);
    return reply(SdoKind::kUploadResponse, p.map[static_cast<std::size_t>(s.subindex - 1)], 4);
  }
  if (valid) return abort(co::abort_code::kUnsupportedAccess);  // disable the PDO first
  if (s.subindex == 0) {
    if (!size_ok(1)) return abort(co::abort_code::kLengthMismatch);
    const std::uint32_t n = s.value & 0xFFU;
    if (n > 8) return abort(co::abort_code::kValueRange);
    std::uint32_t bits = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint32_t e = p.map[i];
      if (check_mapping(receive, e) != 0) return abort(co::abort_code::kNotMappable);
      bits += e & 0xFFU;
    }
    if (bits > 64) return abort(co::abort_code::kPdoTooLong);
    p.count = static_cast<std::uint8_t>(n);
    return done();
  }
  if (p.count != 0) return abort(co::abort_code::kUnsupportedAccess);  // count must be 0 first
  if (!size_ok(4)) return abort(co::abort_code::kLengthMismatch);
  if (const std::uint32_t r = check_mapping(receive, s.value); r != 0) return abort(r);
  p.map[static_cast<std::size_t>(s.subindex - 1)] = s.value;
  return done();
}

void DriveEmulator::on_rpdo(Pdo& p, const Frame& f, can::FrameSink& out) noexcept {
  std::uint32_t bytes = 0;
  for (std::uint8_t i = 0; i < p.count; ++i) bytes += (p.map[i] & 0xFFU) / 8U;
  if (f.len < bytes) {
    ++bad_frames_;
    emcy(co::emcy::kPdoLength, out);  // 0x8210: not processed
    return;
  }
  if (f.len > bytes && !length_emcy_sent_) {
    length_emcy_sent_ = true;
    emcy(0x8220, out);  // PDO length exceeded: processed, reported once
  }
  std::uint32_t at = 0;
  for (std::uint8_t i = 0; i < p.count; ++i) {
    const std::uint32_t nb = (p.map[i] & 0xFFU) / 8U;
    std::uint32_t v = 0;
    for (std::uint32_t b = 0; b < nb; ++b) v |= static_cast<std::uint32_t>(f.data[at + b]) << (8U * b);
    if (nb == 1 && (p.map[i] >> 16) == obj::kModesOfOperation) v &= 0xFFU;
    if (remote_) write_object(p.map[i], v);  // local control: the bus has no say
    at += nb;
  }
}

void DriveEmulator::send_tpdos(bool sync, can::FrameSink& out) noexcept {
  for (Pdo& p : tpdo_) {
    if ((p.cob_id & can::cia402::kPdoDisabled) != 0) continue;
    Frame f;
    f.id = p.cob_id & 0x7FFU;
    std::uint32_t at = 0;
    for (std::uint8_t i = 0; i < p.count; ++i) {
      std::uint32_t v = 0;
      read_object(p.map[i], v);
      const std::uint32_t nb = (p.map[i] & 0xFFU) / 8U;
      for (std::uint32_t b = 0; b < nb && at + b < 8; ++b) f.data[at + b] = static_cast<std::uint8_t>(v >> (8U * b));
      at += nb;
    }
    f.len = static_cast<std::uint8_t>(at > 8 ? 8 : at);
    bool due = false;
    if (p.type >= 1 && p.type <= 240) {
      due = sync && ++p.syncs >= p.type;
    } else {
      // Acyclic (0: at SYNC) and event-driven (254/255): when the data changed.
      const bool changed = !p.sent || p.last_len != f.len || std::memcmp(p.last.data(), f.data.data(), f.len) != 0;
      due = changed && (p.type != 0 || sync);
    }
    if (!due) continue;
    p.syncs = 0;
    p.sent = true;
    p.last_len = f.len;
    std::memcpy(p.last.data(), f.data.data(), f.len);
    if (fault_ == DriveFault::kCorruptPdo && &p == &tpdo_[0]) f.len = 5;
    out.send(f);
  }
}

void DriveEmulator::apply_controlword() noexcept {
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
  const bool was_fault = state_ == DriveState::kFault;
  apply_controlword();
  if (was_fault && state_ != DriveState::kFault) {
    emcy(co::emcy::kNoError, out);  // error reset (CiA 301): the error is gone
  }
  const bool drive_it = state_ == DriveState::kOperationEnabled && mode_ == can::cia402::kModeCyclicSyncVelocity;
  const double v_cmd = drive_it ? static_cast<double>(target_) * units_.velocity_rad_s : 0.0;
  // Quick stop and fault reaction ramp down at the plant's acceleration limit.
  const PlantStep st = plant_.step(v_cmd, dt);
  if (st.speed_limited != speed_limited_) {
    speed_limited_ = st.speed_limited;
  }
  if (st.position_limited && drive_it) {
    enter_fault(co::emcy::kPositionLimit, now_us, out);
  }
  send_tpdos(true, out);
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
    if (sdo_segmented(f, out)) {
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
  for (Pdo& p : rpdo_) {
    if ((p.cob_id & can::cia402::kPdoDisabled) == 0 && f.id == (p.cob_id & 0x7FFU)) {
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
  if ((state_ == DriveState::kFaultReactionActive || master_lost_) && last_sync_us_ != 0 &&
      now_us > last_sync_us_ + 20000) {
    plant_.step(0.0, static_cast<double>(now_us - last_sync_us_) * 1e-6);
    last_sync_us_ = now_us;
    if (state_ == DriveState::kFaultReactionActive && std::abs(plant_.velocity()) < 1e-9) {
      state_ = DriveState::kFault;
    }
  }
}

DriveBank::DriveBank(std::uint8_t first_node) noexcept
    : DriveBank(first_node, j2n6s200_plant_limits(), default_start_pose()) {}

DriveBank::DriveBank(std::uint8_t first_node, const std::array<JointPlantLimits, kDrives>& lim,
                     const std::array<double, kDrives>& q0) noexcept {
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
