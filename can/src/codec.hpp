#pragma once
// What canopen.cpp and sdo_frame.cpp share (private to can/src): an empty classic frame, and
// whether a received one is plain (11-bit data frame, no RTR, no error, not FD).
#include "can/frame.hpp"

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

}  // namespace can::co::detail
