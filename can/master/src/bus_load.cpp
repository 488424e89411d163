#include "can/master/bus_load.hpp"

#include <cmath>

namespace can::master {

namespace {
constexpr int kRpdo1Bytes = 6;     // controlword + target velocity
constexpr int kTpdo1Bytes = 8;     // statusword + position + velocity
constexpr int kTpdo1StandardBytes = 6;
constexpr int kSyncBytes = 0;      // SYNC without counter
constexpr int kHeartbeatBytes = 1;
constexpr int kObstacleBytes = 8;  // pose / velocity / size / orientation; the list end (6) counted as 8

void add(Bits& b, int bytes, int count) noexcept {
  b.nominal += static_cast<std::uint32_t>(frame_bits(bytes) * count);
  b.worst += static_cast<std::uint32_t>(frame_bits_worst(bytes) * count);
}
}  // namespace

CycleLoad worst_cycle(const BusConfig& bus, std::uint32_t bitrate, const SensorTraffic& sensor) noexcept {
  CycleLoad c;
  c.bitrate = bitrate;
  c.cycle_us = bus.cycle_us;
  add(c.control, kRpdo1Bytes, hal::kJoints);
  for (const DriveConfig& d : bus.drives) {
    if (d.velocity_feedback == VelocityFeedback::kVelocityActual) {
      add(c.control, kTpdo1StandardBytes, 1);  // statusword + position
      add(c.control, d.error_code_feedback ? 6 : 4, 1);  // TPDO2: velocity actual [+ error code]
    } else {
      add(c.control, kTpdo1Bytes, 1);
    }
  }
  add(c.control, kSyncBytes, 1);
  c.heartbeat_frames = bus.master_heartbeat_ms > 0 ? 1 : 0;
  for (const DriveConfig& d : bus.drives) c.heartbeat_frames += d.producer_heartbeat_ms > 0 ? 1 : 0;
  add(c.heartbeats, kHeartbeatBytes, c.heartbeat_frames);
  if (sensor.rate_hz > 0.0 && sensor.obstacles > 0) {
    const int per_list = 4 * sensor.obstacles + 1;
    const double share = static_cast<double>(per_list) * static_cast<double>(bus.cycle_us) * sensor.rate_hz * 1e-6;
    c.sensor_frames = share >= per_list ? per_list : static_cast<int>(std::ceil(share - 1e-9));
    add(c.sensor, kObstacleBytes, c.sensor_frames);
    add(c.sensor_burst, kObstacleBytes, per_list);
  }
  c.total.nominal = c.control.nominal + c.heartbeats.nominal + c.sensor.nominal;
  c.total.worst = c.control.worst + c.heartbeats.worst + c.sensor.worst;
  const double us_per_bit = bitrate > 0 ? 1e6 / static_cast<double>(bitrate) : 0.0;
  c.nominal_us = c.total.nominal * us_per_bit;
  c.worst_us = c.total.worst * us_per_bit;
  return c;
}

}  // namespace can::master
