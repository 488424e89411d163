#pragma once
// firmware::cycle::ObstacleTracker: the sensor's tracks between its updates. Tracks are kept by id;
// between lists each is extrapolated with its velocity to the cycle's time; a track not updated
// for longer than the stale age is held at its last received pose (velocity 0) and counted stale.
// Tracks that leave the list are kept (conservative). Fixed size, no heap, noexcept.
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
// radius and half length along the orientation's z; box half extents).
ivpf::geometry::Shape to_shape(const hal::Obstacle& o, const ivpf::Vec3& p) noexcept;

class ObstacleTracker {
 public:
  // Takes a list when it is new (its stamp changed). Returns the first obstacle's check that
  // failed (kOk when every obstacle is plausible); an implausible list is not taken.
  ObstacleCheck update(const hal::ObstacleList& list, const WatchdogConfig& w) noexcept;
  // Fills in.obstacles with every track at time now_us; returns the number of stale tracks.
  // Ages and velocities are in the clock's time (scene time, hal/clock.hpp).
  int build(std::uint64_t now_us, std::uint64_t stale_age_us, ivpf::StepInput& in) const noexcept;

  [[nodiscard]] std::uint64_t last_list_us() const noexcept { return last_list_us_; }
  [[nodiscard]] std::uint32_t lists() const noexcept { return lists_; }
  [[nodiscard]] int tracks() const noexcept;
  void clear() noexcept { *this = ObstacleTracker{}; }

 private:
  struct Track {
    hal::Obstacle o{};
    bool used = false;
  };
  std::array<Track, hal::kMaxObstacles> tracks_{};
  std::uint64_t last_list_us_ = 0;
  std::uint32_t lists_ = 0;
};

}  // namespace firmware::cycle
