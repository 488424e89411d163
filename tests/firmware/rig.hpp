#pragma once
// A ControlCycle on hal's in-memory bus and feed, with time passed in: six drives in Operation
// enabled at Kinova's home pose, one sphere obstacle published at 30 Hz.
#include <cmath>
#include <cstdlib>

#include "firmware/cycle/control_cycle.hpp"
#include "hal/memory.hpp"
#include "kinematics/model.hpp"

namespace fwtest {

inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Rig {
  firmware::cycle::Config cfg;
  ivpf::Model model;
  hal::MemoryJointBus bus;
  hal::MemoryObstacleFeed feed;
  std::uint64_t now = 1000000;  // us
  std::uint64_t period = 4000;
  int sensor_every = 8;         // cycles between lists (~30 Hz at 250 Hz)
  bool sensor_on = true;
  bool drives_answer = true;
  int silent_joint = -1;        // this joint's feedback stamp stops advancing
  std::uint32_t seq = 0;
  firmware::cycle::ControlCycle* cc = nullptr;

  Rig() {
    cfg.has_target = true;
    cfg.target.position = ivpf::Vec3(0.45, 0.0, 0.4);
    if (!ivpf::make_model(kinematics::j2n6s200(kinematics::HandModel::kFine), cfg.params, model)) std::abort();
    const double home[6] = {275, 167.5, 57, 240, 82.5, 75};
    for (int j = 0; j < 6; ++j) {
      hal::JointFeedback& f = bus.feedback.joints[static_cast<std::size_t>(j)];
      f.position_rad = home[j] * kDeg;
      f.state = hal::DriveState::kOperationEnabled;
      f.statusword = 0x0027;
      f.fresh = true;
    }
    hal::Obstacle& o = feed.list.items[0];
    o.id = 1;
    o.shape = hal::ObstacleShape::kSphere;
    o.position_m = {0.45, 0.1, 0.4};
    o.size_m = {0.08, 0.0, 0.0};
    feed.list.count = 1;
  }
  ~Rig() { delete cc; }

  firmware::cycle::ControlCycle& make() {
    cc = new firmware::cycle::ControlCycle(cfg, model, bus, feed);
    cc->start(now);
    return *cc;
  }

  // The world before cycle k: drives answered the SYNC just sent, the sensor published maybe.
  void world() {
    if (drives_answer) {
      for (int j = 0; j < 6; ++j) {
        if (j != silent_joint) bus.feedback.joints[static_cast<std::size_t>(j)].stamp_us = now - 300;
      }
    }
    if (sensor_on && (seq == 0 || (now / period) % static_cast<std::uint64_t>(sensor_every) == 0)) {
      ++seq;
      feed.list.sequence = seq;
      feed.list.stamp_us = now - 500;
      for (int i = 0; i < feed.list.count; ++i) feed.list.items[static_cast<std::size_t>(i)].stamp_us = now - 500;
    }
  }

  const firmware::cycle::CycleRecord& step(const firmware::cycle::BusHealth& h = {}) {
    world();
    const firmware::cycle::CycleRecord& r = cc->cycle(now, h);
    now += period;
    return r;
  }

  bool quick_stop_requested() const {
    for (int i = 0; i < bus.request_count; ++i) {
      if (bus.requests[static_cast<std::size_t>(i)].what == hal::DriveRequest::kQuickStop) return true;
    }
    return false;
  }
  bool command_zero() const {
    for (double v : bus.command.velocity_rad_s) {
      if (v != 0.0) return false;
    }
    return true;
  }
};

}  // namespace fwtest
