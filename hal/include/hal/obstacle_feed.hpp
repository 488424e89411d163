#pragma once
// hal::ObstacleFeed: the obstacle-tracking sensor as the firmware sees it: a fixed-size list of up
// to kMaxObstacles tracked obstacles, each with its own timestamp.
#include <array>
#include <cstdint>

#include "hal/base/enum_names.hpp"

namespace hal {

inline constexpr int kMaxObstacles = 16;

// The kind of a convex shape: the one enum of the sensor's obstacles, the scenario files'
// obstacles and the distance engine's shapes (the alternatives of ivpf::geometry::Shape, in this
// order). The sensor publishes spheres, capsules and boxes only; a hull is the engine's (a
// decimated mesh).
enum class ObstacleShape : std::uint8_t { kSphere = 0, kCapsule = 1, kBox = 2, kHull = 3 };
// Its names, as scenario files spell them.
inline constexpr EnumNames<ObstacleShape::kHull> kObstacleShapeNames{"sphere", "capsule", "box", "hull"};
inline const char* to_string(ObstacleShape s) noexcept { return kObstacleShapeNames.name(s); }

struct Obstacle {
  std::uint8_t id = 0;                        // the sensor's track id
  ObstacleShape shape = ObstacleShape::kSphere;
  std::array<double, 3> position_m{};         // centre, base frame
  std::array<double, 3> velocity_m_s{};
  // sphere: {radius, -, -}; capsule: {radius, half length along the orientation's z axis, -};
  // box: half extents {x, y, z} along the orientation's axes.
  std::array<double, 3> size_m{};
  std::array<double, 4> orientation_wxyz{1.0, 0.0, 0.0, 0.0};  // unit quaternion (capsule, box)
  std::uint64_t stamp_us = 0;                 // monotonic time of reception
};

struct ObstacleList {
  std::array<Obstacle, kMaxObstacles> items{};
  int count = 0;
  std::uint64_t stamp_us = 0;                 // when this list was completed (0: never)
  // When the sensor captured it, in the same clock (its age at sending subtracted from the
  // arrival); 0: not known, taken as stamp_us.
  std::uint64_t capture_us = 0;
  std::uint32_t sequence = 0;                 // publications received
  std::uint32_t error_count = 0;              // malformed / inconsistent frames (cumulative)
};

class ObstacleFeed {
 public:
  virtual ~ObstacleFeed() = default;
  // Copies the latest complete list into `out`. Returns false when none has arrived yet.
  virtual bool read(ObstacleList& out) noexcept = 0;
};

}  // namespace hal
