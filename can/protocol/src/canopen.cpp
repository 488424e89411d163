#include "can/protocol/canopen.hpp"

#include "codec.hpp"
#include "hal/base/enum_names.hpp"

namespace can::co {

const char* to_string(Status s) noexcept {
  static constexpr hal::EnumNames<Status::kUnsupported> kNames{"ok", "wrong identifier", "wrong length", "bad value",
                                                               "unsupported"};
  return kNames.name(s);
}

using detail::make;
using detail::plain;

Frame encode_nmt(NmtCommand cmd, std::uint8_t node) noexcept {
  Frame f = make(kNmtId, 2);
  f.data[0] = static_cast<std::uint8_t>(cmd);
  f.data[1] = node;
  return f;
}

Status decode_nmt(const Frame& f, Nmt& out) noexcept {
  if (!plain(f) || f.id != kNmtId) {
    return Status::kWrongId;
  }
  if (f.len != 2) {
    return Status::kWrongLength;
  }
  switch (f.data[0]) {
    case 0x01: case 0x02: case 0x80: case 0x81: case 0x82: break;
    default: return Status::kBadValue;
  }
  if (f.data[1] > 127) {
    return Status::kBadValue;
  }
  out = {static_cast<NmtCommand>(f.data[0]), f.data[1]};
  return Status::kOk;
}

Frame encode_sync() noexcept { return make(kSyncId, 0); }

Frame encode_sync(std::uint8_t counter) noexcept {
  Frame f = make(kSyncId, 1);
  f.data[0] = counter;
  return f;
}

Status decode_sync(const Frame& f, int& counter) noexcept {
  if (!plain(f) || f.id != kSyncId) {
    return Status::kWrongId;
  }
  if (f.len == 0) {
    counter = -1;
    return Status::kOk;
  }
  if (f.len != 1) {
    return Status::kWrongLength;
  }
  if (f.data[0] == 0 || f.data[0] > 240) {
    return Status::kBadValue;
  }
  counter = f.data[0];
  return Status::kOk;
}

Frame encode_heartbeat(std::uint8_t node, NmtState state) noexcept {
  Frame f = make(kHeartbeatBase + node, 1);
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

Status decode_heartbeat(const Frame& f, Heartbeat& out) noexcept {
  std::uint8_t node = 0;
  if (const Status st = detail::node_of(f, kHeartbeatBase, 1, node); st != Status::kOk) {
    return st;
  }
  const std::uint8_t s = f.data[0] & 0x7FU;  // bit 7: node-guarding toggle
  switch (s) {
    case 0x00: case 0x04: case 0x05: case 0x7F: break;
    default: return Status::kBadValue;
  }
  out = {node, static_cast<NmtState>(s)};
  return Status::kOk;
}

Frame encode_emcy(const Emcy& e) noexcept {
  Frame f = make(kEmcyBase + e.node, 8);
  put_u16(f, 0, e.code);
  f.data[2] = e.error_register;
  for (std::size_t i = 0; i < 5; ++i) {
    f.data[3 + i] = e.manufacturer[i];
  }
  return f;
}

Status decode_emcy(const Frame& f, Emcy& out) noexcept {
  if (const Status st = detail::node_of(f, kEmcyBase, 8, out.node); st != Status::kOk) {
    return st;
  }
  out.code = get_u16(f, 0);
  out.error_register = f.data[2];
  for (std::size_t i = 0; i < 5; ++i) {
    out.manufacturer[i] = f.data[3 + i];
  }
  return Status::kOk;
}

const char* abort_text(std::uint32_t code) noexcept {
  switch (code) {
    case abort_code::kToggleBit: return "toggle bit not alternated";
    case abort_code::kTimeout: return "SDO protocol timed out";
    case abort_code::kBadCommand: return "command specifier not valid or unknown";
    case abort_code::kBlockSize: return "invalid block size";
    case abort_code::kSequence: return "invalid sequence number";
    case abort_code::kCrc: return "CRC error";
    case abort_code::kOutOfMemory: return "out of memory";
    case abort_code::kUnsupportedAccess: return "unsupported access to an object";
    case abort_code::kWriteOnly: return "attempt to read a write-only object";
    case abort_code::kReadOnly: return "attempt to write a read-only object";
    case abort_code::kNoObject: return "object does not exist in the object dictionary";
    case abort_code::kNotMappable: return "object cannot be mapped to the PDO";
    case abort_code::kPdoTooLong: return "number and length of mapped objects exceed the PDO length";
    case abort_code::kParameterIncompatible: return "general parameter incompatibility";
    case abort_code::kInternalIncompatible: return "general internal incompatibility in the device";
    case abort_code::kHardware: return "access failed due to a hardware error";
    case abort_code::kLengthMismatch: return "data type does not match, length of service parameter does not match";
    case abort_code::kTooLong: return "data type does not match, length of service parameter too high";
    case abort_code::kTooShort: return "data type does not match, length of service parameter too low";
    case abort_code::kNoSubindex: return "sub-index does not exist";
    case abort_code::kValueRange: return "invalid value for parameter (download only)";
    case abort_code::kValueTooHigh: return "value of parameter written too high";
    case abort_code::kValueTooLow: return "value of parameter written too low";
    case abort_code::kMaxBelowMin: return "maximum value is less than minimum value";
    case abort_code::kResource: return "resource not available: SDO connection";
    case abort_code::kGeneral: return "general error";
    case abort_code::kCannotStore: return "data cannot be transferred or stored to the application";
    case abort_code::kLocalControl: return "data cannot be transferred or stored because of local control";
    case abort_code::kDeviceState: return "data cannot be transferred or stored in the present device state";
    case abort_code::kNoDictionary: return "object dictionary dynamic generation failed or no dictionary";
    case abort_code::kNoData: return "no data available";
    default: return "unknown abort code";
  }
}

const char* emcy_text(std::uint16_t code) noexcept {
  switch (code) {  // CiA 301 table 21, CiA 402 (IEC 61800-7-201) annex
    case 0x0000: return "no error";
    case 0x2310: return "continuous over-current";
    case 0x2320: return "short circuit / earth leakage";
    case 0x3210: return "DC link over-voltage";
    case 0x3220: return "DC link under-voltage";
    case 0x4210: return "excess temperature device";
    case 0x4310: return "excess temperature drive";
    case 0x5530: return "EEPROM / data storage";
    case 0x7121: return "motor blocked";
    case 0x7300: return "sensor";
    case 0x7305: return "incremental sensor 1 fault";
    case 0x8100: return "communication";
    case 0x8110: return "CAN overrun (objects lost)";
    case 0x8120: return "CAN in error passive mode";
    case 0x8130: return "heartbeat or life guard error";
    case 0x8140: return "recovered from bus-off";
    case 0x8150: return "CAN-ID collision";
    case 0x8210: return "PDO not processed due to length error";
    case 0x8220: return "PDO length exceeded";
    case 0x8240: return "unexpected SYNC data length";
    case 0x8250: return "RPDO timeout";
    case 0x8611: return "following error";
    case 0x8612: return "reference limit";
    case 0x8700: return "sync controller";
    case 0x8A00: return "control";
    default: break;
  }
  switch (code >> 12U) {
    case 0x1: return "generic error";
    case 0x2: return "current";
    case 0x3: return "voltage";
    case 0x4: return "temperature";
    case 0x5: return "device hardware";
    case 0x6: return "device software";
    case 0x7: return "additional modules";
    case 0x8: return (code >> 8U) == 0x81U ? "communication" : (code >> 8U) == 0x82U ? "protocol error" : "monitoring";
    case 0x9: return "external error";
    case 0xF: return (code >> 8U) == 0xFFU ? "manufacturer-specific" : "additional functions";
    default: return "unknown error code";
  }
}

const char* to_string(Access a) noexcept {
  static constexpr hal::EnumNames<Access::kConst> kNames{"ro", "wo", "rw", "rwr", "rww", "const"};
  return kNames.name(a);
}

std::uint8_t error_register_of(std::uint16_t code) noexcept {
  if (code == emcy::kNoError) return 0;
  unsigned r = 0x01;  // generic error: set with every error
  switch (code >> 12) {
    case 0x2: r |= 0x02U; break;  // current
    case 0x3: r |= 0x04U; break;  // voltage
    case 0x4: r |= 0x08U; break;  // temperature
    case 0x8: r |= (code >> 8) == 0x81 || (code >> 8) == 0x82 ? 0x10U : 0x20U; break;  // communication / profile
    case 0xF: r |= (code >> 8) == 0xFF ? 0x80U : 0x00U; break;  // device specific
    default: break;
  }
  return static_cast<std::uint8_t>(r);
}

int type_size(std::uint16_t data_type) noexcept {
  const std::uint16_t t = data_type;
  switch (t) {
    case 0x0001: case 0x0002: case 0x0005: return 1;  // BOOLEAN, INTEGER8, UNSIGNED8
    case 0x0003: case 0x0006: return 2;               // INTEGER16, UNSIGNED16
    case 0x0010: case 0x0016: return 3;               // INTEGER24, UNSIGNED24
    case 0x0004: case 0x0007: case 0x0008: return 4;  // INTEGER32, UNSIGNED32, REAL32
    case 0x0015: case 0x001B: case 0x0011: return 8;  // INTEGER64, UNSIGNED64, REAL64
    default: return 0;
  }
}

}  // namespace can::co
