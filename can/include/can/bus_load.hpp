#pragma once
// Classic CAN bus load from frame bit counts (docs/can.md). A standard-id frame with n data bytes is
// 47 + 8n bits on the wire including the 3-bit inter-frame space; bit stuffing adds at most one bit
// per four of the 34 + 8n stuffable bits (SOF to CRC) after the first: floor((34 + 8n - 1) / 4).
#include <cstdint>

namespace can::load {

constexpr int frame_bits(int n_bytes) noexcept { return 47 + 8 * n_bytes; }
constexpr int frame_bits_worst(int n_bytes) noexcept { return frame_bits(n_bytes) + (34 + 8 * n_bytes - 1) / 4; }

static_assert(frame_bits(8) == 111 && frame_bits_worst(8) == 135);
static_assert(frame_bits(0) == 47 && frame_bits_worst(0) == 55);

// Load in percent of `bitrate` for `bits_per_second`.
constexpr double percent(double bits_per_second, double bitrate = 1e6) noexcept { return 100.0 * bits_per_second / bitrate; }

}  // namespace can::load
