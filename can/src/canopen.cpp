#include "can/canopen.hpp"

namespace can::co {

const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kWrongId: return "wrong identifier";
    case Status::kWrongLength: return "wrong length";
    case Status::kBadValue: return "bad value";
    case Status::kUnsupported: return "unsupported";
  }
  return "?";
}

namespace {
Frame make(std::uint32_t id, std::uint8_t len) noexcept {
  Frame f;
  f.id = id;
  f.len = len;
  return f;
}
bool plain(const Frame& f) noexcept {
  return (f.flags & (Frame::kExtended | Frame::kRtr | Frame::kError | Frame::kFd)) == 0;
}
}  // namespace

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
  if (!plain(f) || f.id <= kHeartbeatBase || f.id > kHeartbeatBase + 127) {
    return Status::kWrongId;
  }
  if (f.len != 1) {
    return Status::kWrongLength;
  }
  const std::uint8_t s = f.data[0] & 0x7FU;  // bit 7: node-guarding toggle
  switch (s) {
    case 0x00: case 0x04: case 0x05: case 0x7F: break;
    default: return Status::kBadValue;
  }
  out = {static_cast<std::uint8_t>(f.id - kHeartbeatBase), static_cast<NmtState>(s)};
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
  if (!plain(f) || f.id <= kEmcyBase || f.id > kEmcyBase + 127) {
    return Status::kWrongId;
  }
  if (f.len != 8) {
    return Status::kWrongLength;
  }
  out.node = static_cast<std::uint8_t>(f.id - kEmcyBase);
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

namespace {
void put_mux(Frame& f, const Sdo& s) noexcept {
  put_u16(f, 1, s.index);
  f.data[3] = s.subindex;
}
std::uint32_t masked(std::uint32_t v, std::uint8_t size) noexcept {
  return size >= 1 && size < 4 ? v & ((1U << (8U * size)) - 1U) : v;
}
// Expedited data frame with command specifier ccs (1 download request / 2 upload response).
Frame expedited(std::uint32_t id, std::uint8_t ccs, const Sdo& s) noexcept {
  Frame f = make(id, 8);
  const std::uint8_t size = s.size > 4 ? 4 : s.size;
  std::uint8_t cmd = static_cast<std::uint8_t>((static_cast<unsigned>(ccs) << 5U) | 0x02U);  // e = 1
  if (size != 0) {
    cmd = static_cast<std::uint8_t>(cmd | 0x01U | ((4U - size) << 2));  // s = 1, n
  }
  f.data[0] = cmd;
  put_mux(f, s);
  put_u32(f, 4, masked(s.value, size));
  return f;
}
Frame plain_cmd(std::uint32_t id, std::uint8_t cmd, const Sdo& s) noexcept {
  Frame f = make(id, 8);
  f.data[0] = cmd;
  put_mux(f, s);
  if (s.kind == SdoKind::kAbort) {
    put_u32(f, 4, s.value);
  }
  return f;
}
Status decode_common(const Frame& f, std::uint32_t base, std::uint8_t& node) noexcept {
  if (!plain(f) || f.id <= base || f.id > base + 127) {
    return Status::kWrongId;
  }
  if (f.len != 8) {
    return Status::kWrongLength;
  }
  node = static_cast<std::uint8_t>(f.id - base);
  return Status::kOk;
}
void read_expedited(const Frame& f, Sdo& out) noexcept {
  const std::uint8_t cmd = f.data[0];
  out.size = (cmd & 0x01U) != 0 ? static_cast<std::uint8_t>(4U - ((cmd >> 2) & 0x03U)) : 0;
  out.value = masked(get_u32(f, 4), out.size);
}
}  // namespace

Frame encode_sdo_request(std::uint8_t node, const Sdo& s) noexcept {
  const std::uint32_t id = kSdoRxBase + node;
  switch (s.kind) {
    case SdoKind::kDownloadRequest: return expedited(id, 1, s);
    case SdoKind::kUploadRequest: return plain_cmd(id, 0x40, s);
    case SdoKind::kAbort: return plain_cmd(id, 0x80, s);
    default: return plain_cmd(id, 0x80, Sdo{SdoKind::kAbort, s.index, s.subindex, abort_code::kGeneral, 0});
  }
}

Frame encode_sdo_response(std::uint8_t node, const Sdo& s) noexcept {
  const std::uint32_t id = kSdoTxBase + node;
  switch (s.kind) {
    case SdoKind::kDownloadResponse: return plain_cmd(id, 0x60, s);
    case SdoKind::kUploadResponse: return expedited(id, 2, s);
    case SdoKind::kAbort: return plain_cmd(id, 0x80, s);
    default: return plain_cmd(id, 0x80, Sdo{SdoKind::kAbort, s.index, s.subindex, abort_code::kGeneral, 0});
  }
}

Status decode_sdo_request(const Frame& f, std::uint8_t& node, Sdo& out) noexcept {
  if (const Status st = decode_common(f, kSdoRxBase, node); st != Status::kOk) {
    return st;
  }
  out.index = get_u16(f, 1);
  out.subindex = f.data[3];
  out.value = 0;
  out.size = 0;
  const std::uint8_t cmd = f.data[0];
  switch (cmd >> 5) {
    case 1:  // initiate download
      if ((cmd & 0x02U) == 0) {
        return Status::kUnsupported;  // segmented
      }
      out.kind = SdoKind::kDownloadRequest;
      read_expedited(f, out);
      return Status::kOk;
    case 2:
      out.kind = SdoKind::kUploadRequest;
      return Status::kOk;
    case 4:
      out.kind = SdoKind::kAbort;
      out.value = get_u32(f, 4);
      return Status::kOk;
    case 0: case 3: case 5: case 6:
      return Status::kUnsupported;  // segment / block transfers
    default:
      return Status::kBadValue;
  }
}

Status decode_sdo_response(const Frame& f, std::uint8_t& node, Sdo& out) noexcept {
  if (const Status st = decode_common(f, kSdoTxBase, node); st != Status::kOk) {
    return st;
  }
  out.index = get_u16(f, 1);
  out.subindex = f.data[3];
  out.value = 0;
  out.size = 0;
  const std::uint8_t cmd = f.data[0];
  switch (cmd >> 5) {
    case 3:
      out.kind = SdoKind::kDownloadResponse;
      return Status::kOk;
    case 2:  // initiate upload response
      if ((cmd & 0x02U) == 0) {
        return Status::kUnsupported;  // segmented
      }
      out.kind = SdoKind::kUploadResponse;
      read_expedited(f, out);
      return Status::kOk;
    case 4:
      out.kind = SdoKind::kAbort;
      out.value = get_u32(f, 4);
      return Status::kOk;
    case 0: case 1: case 5: case 6:
      return Status::kUnsupported;
    default:
      return Status::kBadValue;
  }
}

}  // namespace can::co

namespace can::co {

namespace {
std::uint8_t seg_cmd(std::uint8_t cs, const SdoFrame& s) noexcept {
  const unsigned n = s.len <= 7 ? 7U - s.len : 0U;
  return static_cast<std::uint8_t>((static_cast<unsigned>(cs) << 5) | (s.toggle ? 0x10U : 0U) | (n << 1) |
                                   (s.last ? 0x01U : 0U));
}
std::uint8_t init_cmd(std::uint8_t cs, const SdoFrame& s) noexcept {
  unsigned c = static_cast<unsigned>(cs) << 5;
  if (s.expedited) {
    c |= 0x02U;
    if (s.len >= 1 && s.len <= 4) c |= 0x01U | ((4U - s.len) << 2);
  } else if (s.size_indicated) {
    c |= 0x01U;
  }
  return static_cast<std::uint8_t>(c);
}
}  // namespace

Frame encode_sdo_frame(const SdoFrame& s, bool from_server) noexcept {
  Frame f;
  f.id = (from_server ? kSdoTxBase : kSdoRxBase) + s.node;
  f.len = 8;
  auto mux = [&] {
    put_u16(f, 1, s.index);
    f.data[3] = s.subindex;
  };
  auto segment = [&](std::uint8_t cs) {
    f.data[0] = seg_cmd(cs, s);
    for (std::size_t i = 0; i < 7; ++i) f.data[1 + i] = i < s.len ? s.data[i] : 0;
  };
  switch (s.kind) {
    case SdoFrameKind::kInitDownload:
      f.data[0] = init_cmd(1, s);
      mux();
      put_u32(f, 4, s.value);
      break;
    case SdoFrameKind::kInitUploadResponse:
      f.data[0] = init_cmd(2, s);
      mux();
      put_u32(f, 4, s.value);
      break;
    case SdoFrameKind::kInitDownloadResponse:
      f.data[0] = 0x60;
      mux();
      break;
    case SdoFrameKind::kInitUpload:
      f.data[0] = 0x40;
      mux();
      break;
    case SdoFrameKind::kDownloadSegment: segment(0); break;
    case SdoFrameKind::kUploadSegment: segment(0); break;
    case SdoFrameKind::kDownloadSegmentResponse: f.data[0] = static_cast<std::uint8_t>(0x20U | (s.toggle ? 0x10U : 0U)); break;
    case SdoFrameKind::kUploadSegmentRequest: f.data[0] = static_cast<std::uint8_t>(0x60U | (s.toggle ? 0x10U : 0U)); break;
    case SdoFrameKind::kAbort:
      f.data[0] = 0x80;
      mux();
      put_u32(f, 4, s.value);
      break;
  }
  return f;
}

Status decode_sdo_frame(const Frame& f, bool from_server, SdoFrame& out) noexcept {
  if (const Status st = decode_common(f, from_server ? kSdoTxBase : kSdoRxBase, out.node); st != Status::kOk) {
    return st;
  }
  const std::uint8_t c = f.data[0];
  const unsigned cs = c >> 5;
  out.index = get_u16(f, 1);
  out.subindex = f.data[3];
  out.value = 0;
  out.len = 0;
  out.expedited = false;
  out.size_indicated = false;
  out.toggle = (c & 0x10U) != 0;
  out.last = (c & 0x01U) != 0;
  out.data = {};
  auto init = [&](SdoFrameKind k) {
    out.kind = k;
    out.expedited = (c & 0x02U) != 0;
    out.size_indicated = (c & 0x01U) != 0;
    out.value = get_u32(f, 4);
    if (out.expedited && out.size_indicated) {
      out.len = static_cast<std::uint8_t>(4U - ((c >> 2) & 0x03U));
      out.value = masked(out.value, out.len);
    }
    return Status::kOk;
  };
  auto segment = [&](SdoFrameKind k) {
    out.kind = k;
    out.len = static_cast<std::uint8_t>(7U - ((c >> 1) & 0x07U));
    for (std::size_t i = 0; i < 7; ++i) out.data[i] = f.data[1 + i];
    return Status::kOk;
  };
  if (cs == 4) {
    out.kind = SdoFrameKind::kAbort;
    out.value = get_u32(f, 4);
    return Status::kOk;
  }
  if (from_server) {
    switch (cs) {
      case 0: return segment(SdoFrameKind::kUploadSegment);
      case 1: out.kind = SdoFrameKind::kDownloadSegmentResponse; return Status::kOk;
      case 2: return init(SdoFrameKind::kInitUploadResponse);
      case 3: out.kind = SdoFrameKind::kInitDownloadResponse; return Status::kOk;
      case 5: case 6: return Status::kUnsupported;  // block transfer
      default: return Status::kBadValue;
    }
  }
  switch (cs) {
    case 0: return segment(SdoFrameKind::kDownloadSegment);
    case 1: return init(SdoFrameKind::kInitDownload);
    case 2: out.kind = SdoFrameKind::kInitUpload; return Status::kOk;
    case 3: out.kind = SdoFrameKind::kUploadSegmentRequest; return Status::kOk;
    case 5: case 6: return Status::kUnsupported;
    default: return Status::kBadValue;
  }
}

}  // namespace can::co
