#pragma once
// In-memory implementations of the hal interfaces, for unit tests and the in-process simulator:
// a test (or the plant) sets what the firmware will read and inspects what it wrote.
#include <cmath>

#include "hal/clock.hpp"
#include "hal/joint_bus.hpp"
#include "hal/obstacle_feed.hpp"

namespace hal {

class ManualClock final : public MonotonicClock {
 public:
  explicit ManualClock(std::uint64_t t0_us = 0) noexcept : now_{t0_us} {}
  std::uint64_t now_us() const noexcept override { return now_; }
  // Sleeping is jumping there: a test's executive runs without waiting.
  void sleep_until_us(std::uint64_t t_us) const noexcept override {
    if (t_us > now_) now_ = t_us;
  }
  void set(std::uint64_t t_us) noexcept { now_ = t_us; }
  void advance(std::uint64_t dt_us) noexcept { now_ += dt_us; }

 private:
  mutable std::uint64_t now_;
};

class MemoryJointBus final : public JointBus {
 public:
  static constexpr int kRequestQueue = 8;

  bool read(JointBusFeedback& out) noexcept override {
    out = feedback;
    for (const auto& j : feedback.joints) {
      if (j.fresh) {
        return true;
      }
    }
    return false;
  }
  void write(const JointCommand& cmd) noexcept override {
    command = cmd;
    for (double& v : command.velocity_rad_s) {
      if (!std::isfinite(v)) {
        v = 0.0;
        ++rejected_commands;
      }
    }
    ++writes;
  }
  void request(DriveRequest r, int joint = -1) noexcept override {
    if (joint < -1 || joint >= kJoints) {
      ++rejected_requests;
      return;
    }
    if (request_count < kRequestQueue) {
      requests[static_cast<std::size_t>(request_count)] = {r, joint};
      ++request_count;
    } else {
      ++rejected_requests;
    }
  }

  struct Request {
    DriveRequest what;
    int joint;
  };
  JointBusFeedback feedback{};  // set by the test
  JointCommand command{};       // last write()
  std::uint32_t writes = 0;
  std::uint32_t rejected_commands = 0;
  std::array<Request, kRequestQueue> requests{};
  int request_count = 0;
  std::uint32_t rejected_requests = 0;
};

class MemoryObstacleFeed final : public ObstacleFeed {
 public:
  bool read(ObstacleList& out) noexcept override {
    out = list;
    return list.stamp_us != 0;
  }
  ObstacleList list{};  // set by the test
};

}  // namespace hal
