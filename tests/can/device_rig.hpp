#pragma once
// What the can tests need of a device: a can::device::Cia402Slave over a test axis, serving the
// shipped EDS (can/eds/ivpf_cia402_drive.eds, read from IVPF_CAN_DIR), and the values that EDS holds.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "can/config/eds.hpp"
#include "can/device/axis.hpp"
#include "can/device/cia402_slave.hpp"

namespace cantest {

// The shipped EDS's identity (0x1008, 0x1018:1).
inline constexpr const char* kDeviceName = "IVPF CiA 402 drive emulator";
inline constexpr std::uint32_t kVendorId = 0x49565046;

inline std::string shipped_eds_path() { return std::string{IVPF_CAN_DIR} + "/eds/ivpf_cia402_drive.eds"; }

// The shipped EDS as node `node`'s dictionary.
inline std::vector<can::device::OdEntry> shipped_dictionary(std::uint8_t node) {
  can::config::EdsDictionary eds;
  std::vector<can::device::OdEntry> od;
  hal::Result<> r = can::config::load_eds(shipped_eds_path(), eds);
  if (r) r = can::config::device_dictionary(eds, node, od);
  if (!r) std::fprintf(stderr, "%s\n", r.message().c_str());
  return od;
}

// Replaces `slave`'s dictionary by the one of `eds` (as the stand-ins' DriveEmulator does).
inline hal::Result<> load_dictionary(can::device::Cia402Slave& slave, const can::config::EdsDictionary& eds) {
  std::vector<can::device::OdEntry> od;
  if (hal::Result<> r = can::config::device_dictionary(eds, slave.node(), od); !r) return r;
  slave.set_dictionary(std::move(od));
  return {};
}

// An axis that follows its target within an acceleration limit, clamped to a speed, and stops at
// its position limits (unless continuous).
struct AxisLimits {
  bool continuous = true;
  double lower = 0.0;
  double upper = 0.0;
  double max_speed = 0.6;
  double max_accel = 2.0;
};
class TestAxis final : public can::device::Axis {
 public:
  TestAxis() = default;
  TestAxis(const AxisLimits& l, double q0) : lim_{l}, q_{q0} {}
  [[nodiscard]] double position() const noexcept override { return q_; }
  [[nodiscard]] double velocity() const noexcept override { return v_; }
  can::device::AxisStep step(double target, double dt) noexcept override {
    can::device::AxisStep r;
    if (!std::isfinite(target)) target = 0.0;
    if (std::abs(target) > lim_.max_speed) {
      r.speed_limited = true;
      target = std::copysign(lim_.max_speed, target);
    }
    const double v = v_ + std::clamp(target - v_, -lim_.max_accel * dt, lim_.max_accel * dt);
    q_ += 0.5 * (v_ + v) * dt;
    v_ = v;
    if (!lim_.continuous && (q_ <= lim_.lower || q_ >= lim_.upper)) {
      q_ = std::clamp(q_, lim_.lower, lim_.upper);
      v_ = 0.0;
      r.position_limited = true;
    }
    return r;
  }
  void stop() noexcept override { v_ = 0.0; }

 private:
  AxisLimits lim_{};
  double q_ = 0.0;
  double v_ = 0.0;
};

struct AxisHolder {
  TestAxis test_axis_;
};
// A slave with its own test axis and the shipped dictionary.
class TestDrive : private AxisHolder, public can::device::Cia402Slave {
 public:
  explicit TestDrive(std::uint8_t node = 1, const AxisLimits& l = {}, double q0 = 0.0)
      : AxisHolder{TestAxis{l, q0}}, Cia402Slave{node, test_axis_} {
    set_dictionary(shipped_dictionary(node));
  }
  TestDrive(const TestDrive&) = delete;
  TestDrive& operator=(const TestDrive&) = delete;
};

}  // namespace cantest
