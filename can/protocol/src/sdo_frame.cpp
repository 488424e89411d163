// The SDO's frames (CiA 301 7.2.4.3): the expedited requests and responses of the configuration's
// fast path and every other kind, segmented transfer included (can/protocol/canopen.hpp). Apart from
// canopen.cpp's NMT, SYNC, heartbeat and EMCY for size.
#include "can/protocol/canopen.hpp"

#include "codec.hpp"

namespace can::co {

using detail::make;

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
// One direction of the expedited protocol: its COB-ID base, the command specifier whose frame
// carries data (download request / upload response) and the one that carries none (upload
// request / download response). Abort (4) either way; the segment and block specifiers are not
// this protocol's.
struct ExpeditedSide {
  std::uint32_t base;
  std::uint8_t data_ccs;
  SdoKind data_kind;
  std::uint8_t plain_ccs;
  SdoKind plain_kind;
};
constexpr ExpeditedSide kRequest{kSdoRxBase, 1, SdoKind::kDownloadRequest, 2, SdoKind::kUploadRequest};
constexpr ExpeditedSide kResponse{kSdoTxBase, 2, SdoKind::kUploadResponse, 3, SdoKind::kDownloadResponse};
void read_expedited(const Frame& f, Sdo& out) noexcept {
  const std::uint8_t cmd = f.data[0];
  out.size = (cmd & 0x01U) != 0 ? static_cast<std::uint8_t>(4U - ((cmd >> 2) & 0x03U)) : 0;
  out.value = masked(get_u32(f, 4), out.size);
}
Frame encode_expedited(std::uint8_t node, const ExpeditedSide& side, const Sdo& s) noexcept {
  const std::uint32_t id = side.base + node;
  if (s.kind == side.data_kind) return expedited(id, side.data_ccs, s);
  if (s.kind == side.plain_kind) return plain_cmd(id, static_cast<std::uint8_t>(side.plain_ccs << 5U), s);
  if (s.kind == SdoKind::kAbort) return plain_cmd(id, 0x80, s);
  return plain_cmd(id, 0x80, Sdo{SdoKind::kAbort, s.index, s.subindex, abort_code::kGeneral, 0});
}
}  // namespace

Frame encode_sdo_request(std::uint8_t node, const Sdo& s) noexcept { return encode_expedited(node, kRequest, s); }

Frame encode_sdo_response(std::uint8_t node, const Sdo& s) noexcept { return encode_expedited(node, kResponse, s); }

namespace {
Status decode_expedited(const Frame& f, const ExpeditedSide& side, std::uint8_t& node, Sdo& out) noexcept {
  if (const Status st = detail::node_of(f, side.base, 8, node); st != Status::kOk) {
    return st;
  }
  out.index = get_u16(f, 1);
  out.subindex = f.data[3];
  out.value = 0;
  out.size = 0;
  const std::uint8_t cmd = f.data[0];
  const auto ccs = static_cast<std::uint8_t>(cmd >> 5U);
  if (ccs == side.data_ccs) {
    if ((cmd & 0x02U) == 0) {
      return Status::kUnsupported;  // segmented
    }
    out.kind = side.data_kind;
    read_expedited(f, out);
    return Status::kOk;
  }
  if (ccs == side.plain_ccs) {
    out.kind = side.plain_kind;
    return Status::kOk;
  }
  if (ccs == 4) {
    out.kind = SdoKind::kAbort;
    out.value = get_u32(f, 4);
    return Status::kOk;
  }
  return ccs == 7 ? Status::kBadValue : Status::kUnsupported;  // 0, 5, 6 and the other side's: segment / block
}
}  // namespace

Status decode_sdo_request(const Frame& f, std::uint8_t& node, Sdo& out) noexcept {
  return decode_expedited(f, kRequest, node, out);
}

Status decode_sdo_response(const Frame& f, std::uint8_t& node, Sdo& out) noexcept {
  return decode_expedited(f, kResponse, node, out);
}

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
  if (const Status st = detail::node_of(f, from_server ? kSdoTxBase : kSdoRxBase, 8, out.node); st != Status::kOk) {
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
