// can::device::Cia402Slave's SDO server (see can/device/cia402_slave.hpp): expedited and segmented transfers,
// and the reads and writes of its object dictionary's objects.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "can/device/cia402_slave.hpp"

#include "can/protocol/cia402.hpp"
#include "can/protocol/mapping.hpp"

namespace can::device {

namespace obj = co::obj;

bool Cia402Slave::sdo_segmented(const co::Frame& f, co::FrameSink& out) noexcept {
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
  // VISIBLE_STRING, OCTET_STRING, DOMAIN and the 64-bit numbers (their 8 bytes): segmented.
  const bool string_object = obj_entry != nullptr && (obj_entry->data_type == 0x0009 || obj_entry->data_type == 0x000A ||
                                                      obj_entry->data_type == 0x000F || co::type_size(obj_entry->data_type) > 4);
  const bool writable = obj_entry != nullptr && obj_entry->access != co::Access::kRo &&
                        obj_entry->access != co::Access::kConst;
  switch (in.kind) {
    case SdoFrameKind::kInitUpload: {
      if (!string_object) return false;  // the expedited path answers the others
      if (obj_entry->access == co::Access::kWo) return abort(co::abort_code::kWriteOnly);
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

void Cia402Slave::on_sdo(const co::Sdo& s, co::FrameSink& out) noexcept {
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
  if (write && (entry->access == co::Access::kRo || entry->access == co::Access::kConst)) {
    return abort(co::abort_code::kReadOnly);
  }
  if (!write && entry->access == co::Access::kWo) return abort(co::abort_code::kWriteOnly);
  const int type_size = co::type_size(entry->data_type);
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
      co::FactorGroup f = factor_;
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
      if (!co::si_velocity_unit(s.value, unit)) return abort(co::abort_code::kValueRange);
      co::FactorGroup f = factor_;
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
      if (!mode_supported(static_cast<std::int8_t>(s.value & 0xFF))) return abort(co::abort_code::kValueRange);
      mode_ = static_cast<std::int8_t>(s.value & 0xFF);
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
      return upload(static_cast<std::uint32_t>(co::to_i32(axis_->position(), units_.position_rad, ok)), 4);
    case obj::kVelocityActual:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(static_cast<std::uint32_t>(co::to_i32(axis_->velocity(), units_.velocity_rad_s, ok)), 4);
    case obj::kVelocityActual16:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(static_cast<std::uint16_t>(co::to_i16(axis_->velocity(), units_.velocity16_rad_s, ok)), 2);
    case obj::kErrorCode:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(error_code_, 2);
    case obj::kErrorRegister:
      if (write) return abort(co::abort_code::kReadOnly);
      return upload(co::error_register_of(error_code_), 1);
    default:
      return plain();
  }
}

std::uint32_t Cia402Slave::read_object(std::uint32_t entry, std::uint32_t& value) const noexcept {
  const auto index = static_cast<std::uint16_t>(entry >> 16);
  const auto sub = static_cast<std::uint8_t>((entry >> 8) & 0xFFU);
  const auto bits = static_cast<std::uint8_t>(entry & 0xFFU);
  // The EDS says what may be mapped (PDOMapping=1) and its length.
  const OdEntry* o = od_find(index, sub);
  if (o == nullptr) return co::abort_code::kNoObject;
  if (!o->pdo_mapping || co::type_size(o->data_type) * 8 != bits) return co::abort_code::kNotMappable;
  bool ok = true;
  switch (index) {
    case obj::kControlword: value = controlword_; break;
    case obj::kStatusword: value = statusword(); break;
    case obj::kModesOfOperation: value = static_cast<std::uint8_t>(mode_); break;
    case obj::kModesDisplay: value = static_cast<std::uint8_t>(mode_); break;
    case obj::kErrorCode: value = error_code_; break;
    case obj::kErrorRegister: value = co::error_register_of(error_code_); break;
    case obj::kTargetVelocity: value = static_cast<std::uint32_t>(target_); break;
    case obj::kPositionActual:
      value = static_cast<std::uint32_t>(fault_ == DriveFault::kFreezePosition
                                             ? frozen_position_
                                             : co::to_i32(axis_->position(), units_.position_rad, ok));
      break;
    case obj::kVelocityActual:
      value = fault_ == DriveFault::kFreezePosition
                  ? 0U
                  : static_cast<std::uint32_t>(co::to_i32(axis_->velocity(), units_.velocity_rad_s, ok));
      break;
    case obj::kVelocityActual16:
      value = fault_ == DriveFault::kFreezePosition
                  ? 0U
                  : static_cast<std::uint16_t>(co::to_i16(axis_->velocity(), units_.velocity16_rad_s, ok));
      break;
    default: value = o->value; break;  // no behaviour: the object's value
  }
  return 0;
}

bool Cia402Slave::write_object(std::uint32_t entry, std::uint32_t value) noexcept {
  switch (entry >> 16) {
    case obj::kControlword: controlword_ = static_cast<std::uint16_t>(value); return true;
    case obj::kTargetVelocity: target_ = static_cast<std::int32_t>(value); return true;
    case obj::kModesOfOperation:
      if (mode_supported(static_cast<std::int8_t>(value & 0xFFU))) {
        mode_ = static_cast<std::int8_t>(value & 0xFFU);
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

}  // namespace can::device
