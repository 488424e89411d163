#pragma once
// Classic CAN bus load from frame bit counts (docs/can.md). A standard-id frame with n data bytes is
// 47 + 8n bits on the wire including the 3-bit inter-frame space; bit stuffing adds at most one bit
// per four of the 34 + 8n stuffable bits (SOF to CRC) after the first: floor((34 + 8n - 1) / 4).
//
// worst_cycle() is the start-up check of ivpf-fw: the bits of the busiest single cycle
// of the configured bus at its bit rate, against the cycle period.
#include <cstdint>

#include "can/master/master.hpp"

namespace can::master {

constexpr int frame_bits(int n_bytes) noexcept { return 47 + 8 * n_bytes; }
constexpr int frame_bits_worst(int n_bytes) noexcept { return frame_bits(n_bytes) + (34 + 8 * n_bytes - 1) / 4; }

static_assert(frame_bits(8) == 111 && frame_bits_worst(8) == 135);
static_assert(frame_bits(0) == 47 && frame_bits_worst(0) == 55);

// Load in percent of `bitrate` for `bits_per_second`.
constexpr double percent(double bits_per_second, double bitrate = 1e6) noexcept { return 100.0 * bits_per_second / bitrate; }

// The bit rates of CiA 301 (bit timing table): 10k, 20k, 50k, 125k, 250k, 500k, 800k, 1M.
constexpr std::uint32_t kStandardBitrates[] = {10000, 20000, 50000, 125000, 250000, 500000, 800000, 1000000};
constexpr std::uint32_t kDefaultBitrate = 1000000;
constexpr bool is_standard_bitrate(std::uint32_t bit_s) noexcept {
  for (const std::uint32_t r : kStandardBitrates) {
    if (r == bit_s) return true;
  }
  return false;
}

// The obstacle sensor's traffic on the drives' bus: `rate_hz` lists per second (0: the sensor is on
// another interface or absent), up to `obstacles` per list, each counted as a box (4 frames of
// 8 bytes, the largest) plus the list end. The sensor spreads a list over its period (docs/can.md),
// so one cycle carries ceil(frames of a list x cycle / list period) of them; `burst` is the whole
// list in one cycle, reported for information.
struct SensorTraffic {
  double rate_hz = 30.0;
  int obstacles = 16;
};

struct Bits {
  std::uint32_t nominal = 0;
  std::uint32_t worst = 0;
};

struct CycleLoad {
  std::uint32_t bitrate = kDefaultBitrate;
  std::uint32_t cycle_us = 0;
  Bits control;         // 6 RPDO1 + SYNC + 6 TPDO1
  Bits heartbeats;      // every producer's heartbeat in this cycle (master + drives with 0x1017 > 0)
  int heartbeat_frames = 0;
  Bits sensor;          // the sensor's share of one cycle
  int sensor_frames = 0;
  Bits sensor_burst;    // a whole list at once (not in the total)
  Bits total;           // control + heartbeats + sensor
  double nominal_us = 0.0;
  double worst_us = 0.0;  // total.worst at the bit rate
  [[nodiscard]] bool fits() const noexcept { return worst_us <= static_cast<double>(cycle_us); }
};

// The busiest cycle of `bus` (its cycle_us, its heartbeat producers) at `bitrate` bit/s.
CycleLoad worst_cycle(const BusConfig& bus, std::uint32_t bitrate, const SensorTraffic& sensor) noexcept;

}  // namespace can::master
