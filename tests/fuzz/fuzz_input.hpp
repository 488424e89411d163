#pragma once
// Reads typed values from a libFuzzer input. Past the end every read returns zero, so a target
// never has to check sizes and short inputs still exercise the code.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace ivpf::fuzz {

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) noexcept : data_{data}, size_{size} {}

  [[nodiscard]] bool empty() const noexcept { return pos_ >= size_; }
  [[nodiscard]] std::size_t remaining() const noexcept { return empty() ? 0 : size_ - pos_; }

  std::uint8_t u8() noexcept { return empty() ? 0 : data_[pos_++]; }
  std::uint16_t u16() noexcept {
    const auto lo = u8();
    return static_cast<std::uint16_t>(lo | (u8() << 8));
  }
  std::uint32_t u32() noexcept {
    const std::uint32_t lo = u16();
    return lo | (static_cast<std::uint32_t>(u16()) << 16);
  }
  // Any bit pattern: NaN, infinities, subnormals included.
  double raw_double() noexcept {
    std::uint64_t bits = u32();
    bits |= static_cast<std::uint64_t>(u32()) << 32;
    double d = 0.0;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  }
  // A value in [-range, range] on a 16-bit grid: where valid inputs live.
  double bounded(double range) noexcept {
    return range * static_cast<double>(static_cast<std::int16_t>(u16())) / 32768.0;
  }
  // Mostly bounded values; one byte in eight asks for a raw double instead.
  double number(double range) noexcept { return (u8() & 7U) == 7U ? raw_double() : bounded(range); }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// An invariant the code under test promised and broke: report it and abort, so libFuzzer saves
// the input as a crash and the replay test fails.
[[noreturn]] inline void fail(const char* what) noexcept {
  std::fprintf(stderr, "fuzz invariant violated: %s\n", what);
  std::abort();
}
inline void check(bool ok, const char* what) noexcept {
  if (!ok) {
    fail(what);
  }
}

}  // namespace ivpf::fuzz
