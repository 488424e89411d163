#pragma once
// SplitMix64 (Steele, Lea and Flood 2014): a small generator that gives the same numbers on every
// platform and standard library, unlike <random>'s distributions. The route planner's samples,
// the sweep's scenes and the tests' random inputs all draw from it. Header-only, no allocation.
#include <cstdint>

namespace hal {

// The next 64 bits of the sequence; advances `state`.
constexpr std::uint64_t splitmix64(std::uint64_t& state) noexcept {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

// A double in [0, 1) from the top 53 bits of `bits`.
constexpr double unit_interval(std::uint64_t bits) noexcept {
  return static_cast<double>(bits >> 11U) * 0x1.0p-53;
}

// The generator with its state: raw bits and uniform doubles.
class SplitMix64 {
 public:
  constexpr explicit SplitMix64(std::uint64_t seed) noexcept : state_(seed) {}
  constexpr std::uint64_t next() noexcept { return splitmix64(state_); }
  // Uniform in [lo, hi).
  constexpr double uniform(double lo, double hi) noexcept {
    return lo + (hi - lo) * unit_interval(next());
  }

 private:
  std::uint64_t state_;
};

}  // namespace hal
