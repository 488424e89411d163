// The simulated obstacle sensor (sim/sensor_model.hpp).
#include "sim/sensor_model.hpp"

#include <algorithm>
#include <cmath>

#include "sim/sensor.hpp"

namespace sim {

SensorDeclaration sensor_declaration(const Scenario& s) noexcept {
  SensorDeclaration d;
  d.rate_hz = s.sensor_rate;
  d.latency_s = s.sensor_latency;
  d.latency_jitter_s = s.sensor_latency_jitter;
  d.noise_m = kSensorErrorBound * s.sensor_noise;
  d.velocity_noise_m_s = kSensorErrorBound * s.sensor_velocity_noise;
  d.max_accel_m_s2 = s.sensor_max_accel;
  if (s.sensor_dropout > 0.0) {
    const int runs = static_cast<int>(std::ceil(std::log(1e-6) / std::log(s.sensor_dropout)));
    d.lost_lists = std::clamp(runs - 1, 2, 10);
  }
  return d;
}

SensorModel::SensorModel(const Scenario& s, double workspace_radius)
    : s_{s}, workspace_radius_{workspace_radius}, rng_{s.sensor_seed}, miss_left_(s.obstacles.size(), 0) {}

double SensorModel::gauss_clipped(double sigma) noexcept {
  if (!(sigma > 0.0)) return 0.0;
  std::normal_distribution<double> n(0.0, sigma);
  return std::clamp(n(rng_), -kSensorErrorBound * sigma, kSensorErrorBound * sigma);
}

bool SensorModel::capture(double t_s, std::uint64_t capture_us) noexcept {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Drawn whatever happens to the list, so that one key's value does not move another's draws.
  const bool lost = unit(rng_) < s_.sensor_dropout;
  const double jitter = s_.sensor_latency_jitter > 0.0 ? (2.0 * unit(rng_) - 1.0) * s_.sensor_latency_jitter : 0.0;
  hal::ObstacleList l{};
  for (std::size_t i = 0; i < s_.obstacles.size(); ++i) {
    const ScenarioObstacle& o = s_.obstacles[i];
    bool miss = false;
    if (s_.sensor_miss > 0.0) {
      if (miss_left_[i] > 0) {
        --miss_left_[i];
        miss = true;
      } else if (unit(rng_) < s_.sensor_miss) {
        // A burst of on average miss_burst lists, this one the first.
        std::geometric_distribution<int> burst(1.0 / std::max(1.0, s_.sensor_miss_burst));
        miss_left_[i] = burst(rng_);
        miss = true;
      }
    }
    hal::Obstacle h = sensor_obstacle(o, t_s);
    for (std::size_t k = 0; k < 3; ++k) {
      h.position_m[k] += gauss_clipped(s_.sensor_noise);
      h.velocity_m_s[k] += gauss_clipped(s_.sensor_velocity_noise);
    }
    // The sensor sees the workspace only: an obstacle that has flown beyond the radius the
    // firmware accepts is not in the list (the CAN sensor emulator drops what its frames cannot
    // carry); the tracker keeps its last track.
    if (obstacle_position_at(o, t_s).norm() > workspace_radius_) continue;
    if (miss) {
      ++missed_;
      continue;
    }
    if (l.count >= hal::kMaxObstacles) break;
    l.items[static_cast<std::size_t>(l.count++)] = h;
  }
  if (lost || count_ >= kSensorInFlight) {
    ++dropped_;
    return false;
  }
  const double latency = std::max(0.0, s_.sensor_latency + jitter);
  std::uint64_t arrival = capture_us + static_cast<std::uint64_t>(std::llround(latency * 1e6));
  arrival = std::max(arrival, last_arrival_us_);  // in order: one pipeline
  last_arrival_us_ = arrival;
  l.stamp_us = arrival;
  l.capture_us = capture_us;
  for (int i = 0; i < l.count; ++i) l.items[static_cast<std::size_t>(i)].stamp_us = arrival;
  ring_[static_cast<std::size_t>((head_ + count_) % kSensorInFlight)] = l;
  ++count_;
  return true;
}

std::uint64_t SensorModel::next_arrival_us() const noexcept {
  return count_ == 0 ? ~std::uint64_t{0} : ring_[static_cast<std::size_t>(head_)].stamp_us;
}

bool SensorModel::deliver(std::uint64_t now_us, hal::ObstacleList& out) noexcept {
  if (count_ == 0) return false;
  const hal::ObstacleList& l = ring_[static_cast<std::size_t>(head_)];
  if (l.stamp_us > now_us) return false;
  out = l;
  head_ = (head_ + 1) % kSensorInFlight;
  --count_;
  return true;
}

}  // namespace sim
