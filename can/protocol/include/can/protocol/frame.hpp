#pragma once
// can::co::Frame: one classic CAN or CAN FD frame, independent of SocketCAN's structs so the codecs and
// the protocol logic are testable without a kernel.
#include <array>
#include <cstdint>
#include <cstring>

namespace can::co {

struct Frame {
  static constexpr std::uint8_t kExtended = 0x01;  // 29-bit identifier
  static constexpr std::uint8_t kRtr = 0x02;       // remote request
  static constexpr std::uint8_t kFd = 0x04;        // CAN FD frame
  static constexpr std::uint8_t kBrs = 0x08;       // CAN FD bit-rate switch
  static constexpr std::uint8_t kError = 0x10;     // SocketCAN error frame (id = CAN_ERR_* class)

  std::uint32_t id = 0;
  std::uint8_t len = 0;  // 0..8 classic, 0..64 FD
  std::uint8_t flags = 0;
  std::array<std::uint8_t, 64> data{};

  [[nodiscard]] bool is_fd() const noexcept { return (flags & kFd) != 0; }
  [[nodiscard]] bool is_error() const noexcept { return (flags & kError) != 0; }
  [[nodiscard]] bool is_rtr() const noexcept { return (flags & kRtr) != 0; }
  [[nodiscard]] bool is_extended() const noexcept { return (flags & kExtended) != 0; }
};

inline bool operator==(const Frame& a, const Frame& b) noexcept {
  return a.id == b.id && a.len == b.len && a.flags == b.flags &&
         std::memcmp(a.data.data(), b.data.data(), a.len) == 0;
}

// Where protocol logic sends frames: the socket in production, a recorder in tests.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Returns false when the frame could not be queued (the caller counts it and retries later).
  virtual bool send(const Frame& f) noexcept = 0;
};

// Little-endian field access (CANopen is little-endian throughout).
inline void put_u16(Frame& f, int at, std::uint16_t v) noexcept {
  f.data[static_cast<std::size_t>(at)] = static_cast<std::uint8_t>(v & 0xFFU);
  f.data[static_cast<std::size_t>(at + 1)] = static_cast<std::uint8_t>(v >> 8);
}
inline void put_u32(Frame& f, int at, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) {
    f.data[static_cast<std::size_t>(at + i)] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFU);
  }
}
inline std::uint16_t get_u16(const Frame& f, int at) noexcept {
  return static_cast<std::uint16_t>(f.data[static_cast<std::size_t>(at)] |
                                    (f.data[static_cast<std::size_t>(at + 1)] << 8));
}
inline std::uint32_t get_u32(const Frame& f, int at) noexcept {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) {
    v = (v << 8) | f.data[static_cast<std::size_t>(at + i)];
  }
  return v;
}
inline void put_i16(Frame& f, int at, std::int16_t v) noexcept { put_u16(f, at, static_cast<std::uint16_t>(v)); }
inline void put_i32(Frame& f, int at, std::int32_t v) noexcept { put_u32(f, at, static_cast<std::uint32_t>(v)); }
inline std::int16_t get_i16(const Frame& f, int at) noexcept { return static_cast<std::int16_t>(get_u16(f, at)); }
inline std::int32_t get_i32(const Frame& f, int at) noexcept { return static_cast<std::int32_t>(get_u32(f, at)); }

}  // namespace can::co
