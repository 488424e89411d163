#pragma once
// What canopen.cpp, sdo_frame.cpp and mapping.cpp share (private to can/protocol/src): an empty
// classic frame, whether a received one is plain (11-bit data frame, no RTR, no error, not FD),
// and the node of a per-node frame.
#include "can/protocol/canopen.hpp"
#include "can/protocol/frame.hpp"

namespace can::co::detail {

inline Frame make(std::uint32_t id, std::uint8_t len) noexcept {
  Frame f;
  f.id = id;
  f.len = len;
  return f;
}

inline bool plain(const Frame& f) noexcept {
  return (f.flags & (Frame::kExtended | Frame::kRtr | Frame::kError | Frame::kFd)) == 0;
}

// A plain frame of `len` bytes on base + node (node 1..127): its node, else why not (the id, then
// the length). `node` is left alone unless the frame is one.
inline Status node_of(const Frame& f, std::uint32_t base, std::uint8_t len, std::uint8_t& node) noexcept {
  if (!plain(f) || f.id <= base || f.id > base + 127) {
    return Status::kWrongId;
  }
  if (f.len != len) {
    return Status::kWrongLength;
  }
  node = static_cast<std::uint8_t>(f.id - base);
  return Status::kOk;
}

}  // namespace can::co::detail
