// can::device::Cia402Slave's object dictionary (see can/device/cia402_slave.hpp): its objects, the factor
// group, and the PDOs: their configuration (defaults, SDO writes to 0x1400-0x1A03, mapping checks),
// the RPDOs taken and the TPDOs sent.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "can/device/cia402_slave.hpp"

#include "can/protocol/cia402.hpp"
#include "can/protocol/mapping.hpp"

namespace can::device {

namespace obj = co::obj;

void Cia402Slave::set_dictionary(std::vector<OdEntry> od) noexcept {
  od_ = std::move(od);
  set_factor(factor_defaults());
}

OdEntry* Cia402Slave::od_find(std::uint16_t index, std::uint8_t sub) noexcept {
  for (OdEntry& o : od_) {
    if (o.index == index && o.subindex == sub) return &o;
  }
  return nullptr;
}

const OdEntry* Cia402Slave::od_find(std::uint16_t index, std::uint8_t sub) const noexcept {
  for (const OdEntry& o : od_) {
    if (o.index == index && o.subindex == sub) return &o;
  }
  return nullptr;
}

std::uint32_t Cia402Slave::od_default(std::uint16_t index, std::uint8_t sub, std::uint32_t fallback) const noexcept {
  const OdEntry* o = od_find(index, sub);
  return o != nullptr ? o->default_value : fallback;
}

co::FactorGroup Cia402Slave::factor_defaults() const noexcept {
  const co::FactorGroup& v = fixed_factor_;  // an EDS without the factor group: the drive's fixed units
  return {od_default(obj::kEncoderResolution, 1, v.encoder_increments),
          od_default(obj::kEncoderResolution, 2, v.encoder_revolutions),
          od_default(obj::kGearRatio, 1, v.gear_motor_revolutions),
          od_default(obj::kGearRatio, 2, v.gear_shaft_revolutions),
          od_default(obj::kSiUnitVelocity, 0, v.si_unit_velocity)};
}

const char* Cia402Slave::label() const noexcept {
  const OdEntry* o = od_find(0x2000, 0);
  return o != nullptr ? o->text.c_str() : "";
}

void Cia402Slave::set_factor(const co::FactorGroup& f) noexcept {
  co::DriveUnits u;
  if (co::units_of(f, u)) {
    factor_ = f;
    units_ = u;
  }
}

void Cia402Slave::set_factor_defaults(const co::FactorGroup& f) noexcept {
  const std::pair<std::uint16_t, std::uint8_t> objs[] = {{obj::kEncoderResolution, 1}, {obj::kEncoderResolution, 2},
                                                         {obj::kGearRatio, 1}, {obj::kGearRatio, 2},
                                                         {obj::kSiUnitVelocity, 0}};
  const std::uint32_t values[] = {f.encoder_increments, f.encoder_revolutions, f.gear_motor_revolutions,
                                  f.gear_shaft_revolutions, f.si_unit_velocity};
  for (int i = 0; i < 5; ++i) {
    if (OdEntry* o = od_find(objs[i].first, objs[i].second)) o->default_value = o->value = values[i];
  }
  fixed_factor_ = f;  // and the units of a drive whose EDS lacks some of these objects
  set_factor(f);
}

void Cia402Slave::load_pdo(Pdo& p, std::uint16_t comm, std::uint16_t mapping) const noexcept {
  // A PDO the EDS does not have is not valid (and cannot be configured: its objects are not served).
  p = {};
  p.cob_id = od_default(comm, 1, co::kPdoDisabled);
  p.type = static_cast<std::uint8_t>(od_default(comm, 2, 255));
  const std::uint32_t n = od_default(mapping, 0, 0);
  p.count = static_cast<std::uint8_t>(n <= p.map.size() ? n : 0);
  for (std::size_t i = 0; i < p.map.size(); ++i) {
    p.map[i] = od_default(mapping, static_cast<std::uint8_t>(i + 1), 0);
  }
}

// 0 when `entry` may be mapped into a receive (or transmit) PDO, else the abort code.
std::uint32_t Cia402Slave::check_mapping(bool receive, std::uint32_t entry) const noexcept {
  std::uint32_t v = 0;
  const std::uint32_t r = read_object(entry, v);
  if (r != 0) return r;
  const OdEntry* o = od_find(static_cast<std::uint16_t>(entry >> 16), static_cast<std::uint8_t>((entry >> 8) & 0xFFU));
  using co::Access;
  if (receive && o->access != Access::kRw && o->access != Access::kWo && o->access != Access::kRww) {
    return co::abort_code::kNotMappable;  // read-only objects cannot be received
  }
  if (!receive && o->access == Access::kWo) return co::abort_code::kNotMappable;
  return 0;
}

void Cia402Slave::sdo_pdo(const co::Sdo& s, bool write, co::FrameSink& out) noexcept {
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
  const bool valid = (p.cob_id & co::kPdoDisabled) == 0;
  auto size_ok = [&](std::uint8_t want) { return s.size == 0 || s.size == want; };
  if (comm) {
    switch (s.subindex) {
      case 0: return write ? abort(co::abort_code::kReadOnly) : reply(SdoKind::kUploadResponse, 2, 1);
      case 1: {
        if (!write) return reply(SdoKind::kUploadResponse, p.cob_id, 4);
        if (!size_ok(4)) return abort(co::abort_code::kLengthMismatch);
        const bool new_valid = (s.value & co::kPdoDisabled) == 0;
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

void Cia402Slave::on_rpdo(Pdo& p, const co::Frame& f, co::FrameSink& out) noexcept {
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

void Cia402Slave::send_tpdos(bool sync, co::FrameSink& out) noexcept {
  for (Pdo& p : tpdo_) {
    if ((p.cob_id & co::kPdoDisabled) != 0) continue;
    co::Frame f;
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

}  // namespace can::device
