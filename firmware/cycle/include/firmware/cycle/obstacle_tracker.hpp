#pragma once
// firmware::cycle::ObstacleTracker: the sensor's tracks between its updates. Tracks are kept by id,
// each at its list's capture time (the arrival less the sensor's age at sending); between lists each
// is extrapolated with its velocity from its capture to the cycle's time; a track captured longer
// ago than the stale bound is held at its last reported pose (velocity 0) and counted stale.
// Tracks that leave the list are kept (conservative). With a declared sensor error or obstacle
// acceleration (SensorConfig) every track's shape is inflated by what is not known of it:
//   fresh: noise + velocity noise x age + min(a_max age^2 / 2, 2 v_max age)
//   stale: the same + |v| x age (it is held where it was, not where it went)
// up to max_margin. With `velocity: estimated` the velocity is the tracker's own, an alpha-beta
// filter over the reported positions at their capture times (alpha 0.5, beta 0.2: the reported
// velocity is not used). Fixed size, no heap, noexcept.
#include <array>
#include <cstdint>

#include "firmware/cycle/config.hpp"
#include "hal/obstacle_feed.hpp"
#include "ivpf/controller.hpp"

namespace firmware::cycle {

// The tracker copies every obstacle of a sensor list into ivpf::StepInput: the two rooms' bounds
// must agree (hal's is the wire's, ivpf's the step's fixed arrays), and this is where they meet.
static_assert(hal::kMaxObstacles == ivpf::kMaxObstacles,
              "hal::kMaxObstacles (sensor lists) and ivpf::kMaxObstacles (the step's arrays) must agree");

enum class ObstacleCheck : std::uint8_t { kOk, kNonFinite, kOutOfRange };

// Checks one obstacle's numbers against the watchdog's plausibility limits.
ObstacleCheck check_obstacle(const hal::Obstacle& o, const WatchdogConfig& w) noexcept;

// The controller's shape of a sensor obstacle at position `p` (hal sizes: sphere radius; capsule
// radius and half length along the orientation's z; box half extents), grown by `margin` (m):
// radius or half extents plus the margin (for a box a superset of its margin's Minkowski sum).
ivpf::geometry::Shape to_shape(const hal::Obstacle& o, const ivpf::Vec3& p, double margin = 0.0) noexcept;

// What the tracker needs of the configuration (SensorConfig, sensor_timing).
struct TrackPolicy {
  std::uint64_t stale_us = 100000;
  bool margins = false;
  double noise_m = 0.0;
  double velocity_noise_m_s = 0.0;
  double max_speed_m_s = 2.0;
  double max_accel_m_s2 = 0.0;
  double max_margin_m = 0.3;
  bool estimate_velocity = false;
};
TrackPolicy track_policy(const Config& c) noexcept;
// The margin of a track `age_s` after its capture, moving at `speed` (m/s), fresh or stale.
double track_margin(const TrackPolicy& p, double age_s, double speed, bool stale) noexcept;

inline constexpr double kVelocityAlpha = 0.5;  // the estimate's position gain
inline constexpr double kVelocityBeta = 0.2;   // ... and velocity gain (per capture interval)

class ObstacleTracker {
 public:
  // Takes a list when it is new (its stamp changed). Returns the first obstacle's check that
  // failed (kOk when every obstacle is plausible); an implausible list is not taken.
  ObstacleCheck update(const hal::ObstacleList& list, const WatchdogConfig& w, const TrackPolicy& p = {}) noexcept;
  // Fills in.obstacles with every track at time now_us; returns the number of stale tracks.
  // Ages and velocities are in the clock's time (scene time, hal/clock.hpp).
  int build(std::uint64_t now_us, const TrackPolicy& p, ivpf::StepInput& in) noexcept;
  int build(std::uint64_t now_us, std::uint64_t stale_age_us, ivpf::StepInput& in) noexcept {
    TrackPolicy p;
    p.stale_us = stale_age_us;
    return build(now_us, p, in);
  }

  [[nodiscard]] std::uint64_t last_list_us() const noexcept { return last_list_us_; }
  // The newest list's age at its arrival (arrival - capture), us.
  [[nodiscard]] std::uint64_t last_list_age_us() const noexcept { return last_age_us_; }
  // The largest margin the last build gave a track (m).
  [[nodiscard]] double last_max_margin() const noexcept { return max_margin_; }
  [[nodiscard]] std::uint32_t lists() const noexcept { return lists_; }
  [[nodiscard]] int tracks() const noexcept;
  void clear() noexcept { *this = ObstacleTracker{}; }

 private:
  struct Track {
    hal::Obstacle o{};             // the last report; with an estimated velocity, the estimate
    std::uint64_t capture_us = 0;  // when it was captured
    int reports = 0;               // reports taken since the slot was given to this id
    bool used = false;
  };
  static void estimate(Track& t, const hal::Obstacle& before, std::uint64_t before_us) noexcept;
  std::array<Track, hal::kMaxObstacles> tracks_{};
  std::uint64_t last_list_us_ = 0;
  std::uint64_t last_age_us_ = 0;
  double max_margin_ = 0.0;
  std::uint32_t lists_ = 0;
};

}  // namespace firmware::cycle
