#pragma once
// The rig the can, firmware-over-can and stand-in tests share: frame sinks that record or queue
// what is sent; a master and a bank of drives on an in-memory bus (MemoryBus); the real drives'
// files (../shared/eds: where they are, the loud SKIPPED line when they are not, the units a bus
// file declares for them); and a can::device::Cia402Slave over a test axis, serving the shipped
// EDS (can/eds/ivpf_cia402_drive.eds, read from IVPF_CAN_DIR, where the test defines it).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "can/master/master.hpp"
#ifdef IVPF_CAN_DIR  // the slave part: can_device and can_config
#include "can/config/eds.hpp"
#include "can/device/axis.hpp"
#include "can/device/cia402_slave.hpp"
#endif

namespace cantest {

// Every frame sent, in order (a vector: the tests index and clear it).
struct FrameLog final : can::co::FrameSink {
  std::vector<can::co::Frame> frames;
  bool send(const can::co::Frame& f) noexcept override {
    frames.push_back(f);
    return true;
  }
  // The newest frame with `id`, or null.
  [[nodiscard]] const can::co::Frame* last(std::uint32_t id) const {
    for (auto it = frames.rbegin(); it != frames.rend(); ++it)
      if (it->id == id) return &*it;
    return nullptr;
  }
  [[nodiscard]] int count(std::uint32_t id) const {
    int n = 0;
    for (const can::co::Frame& f : frames) n += f.id == id ? 1 : 0;
    return n;
  }
};

// Frames in flight one way on an in-memory bus.
struct FrameQueue final : can::co::FrameSink {
  std::deque<can::co::Frame> q;
  bool send(const can::co::Frame& f) noexcept override {
    q.push_back(f);
    return true;
  }
};

// The master and a bank of drives (anything with on_frame(frame, t, sink) and process(t, sink), e.g.
// sim::standins::DriveBank) on an in-memory bus, the time `t` in microseconds. deliver(): what the
// master sent reaches the drives, the drives' timers run, what they sent reaches the master (unless
// drop_to_master: the master's receiver is gone); `seen` watches every frame delivered either way.
template <typename Bank>
struct MemoryBus {
  can::master::BusMaster master;
  Bank bank;
  FrameQueue to_bank, to_master;
  std::uint64_t t = 1000000;
  bool drop_to_master = false;
  std::function<void(const can::co::Frame&)> seen;

  explicit MemoryBus(const can::master::BusConfig& c = can::master::default_bus_config()) : master{c} {}
  // The drives' power-on frames (boot-ups) go nowhere: they are on before the master listens.
  void power_on() {
    bank.power_on(t, to_master);
    to_master.q.clear();
  }
  void deliver() {
    while (!to_bank.q.empty()) {
      const can::co::Frame f = to_bank.q.front();
      to_bank.q.pop_front();
      if (seen) seen(f);
      bank.on_frame(f, t, to_master);
    }
    bank.process(t, to_master);
    while (!to_master.q.empty()) {
      const can::co::Frame f = to_master.q.front();
      to_master.q.pop_front();
      if (seen) seen(f);
      if (!drop_to_master) master.on_frame(f, t);
    }
  }
  // One master cycle (its commands and SYNC), delivered; then the time moves on one period.
  void cycle() {
    master.cycle(t, to_bank);
    deliver();
    t += master.config().cycle_us;
  }
};

// ---- the real drives' files (../shared/eds, IVPF_REAL_EDS_DIR where the test defines it) --------

// The folder's path with `name` in it, from the folder the build was configured with or, in the
// vcan VM, the copies vcan_runner.sh put in /tests; "" when neither has it.
inline std::string real_eds_path(const std::string& dir, const std::string& name) {
  for (const std::string& d : {dir, std::string{"/tests"}}) {
    if (std::filesystem::exists(d + "/" + name)) return d + "/" + name;
  }
  return "";
}
// Whether the real drives' files are there; the first time they are not, a loud SKIPPED line (the
// tests' SKIP_REGULAR_EXPRESSION matches it).
inline bool real_eds_present(const std::string& dir) {
  const bool here = std::filesystem::exists(dir + "/maxon_epos4_module_50-5.eds");
  static bool told = false;
  if (!here && !told) {
    told = true;
    std::printf(
        "\n**********************************************************************\n"
        "*** SKIPPED: the real drives' EDS files are absent: %s\n"
        "*** (the interoperability tests need ../shared/eds beside the project;\n"
        "***  configure with -DIVPF_REAL_EDS_DIR=... where they live elsewhere)\n"
        "**********************************************************************\n",
        dir.c_str());
  }
  return here;
}
// The units a bus file declares for a drive whose EDS lacks (part of) the factor group, and the
// emulator's fixed units for it: 2^17 increments per motor turn, 160:1, 10^-4 degree/s.
inline const can::co::FactorGroup kDeclaredUnits{131072, 1, 160, 1,
                                                 can::co::si::velocity(-4, can::co::si::kDegree, can::co::si::kSecond)};

// The shipped EDS's identity (0x1008, 0x1018:1).
inline constexpr const char* kDeviceName = "IVPF CiA 402 drive emulator";
inline constexpr std::uint32_t kVendorId = 0x49565046;

// ---- a slave over a test axis with the shipped EDS (tests that define IVPF_CAN_DIR) ---------------
#ifdef IVPF_CAN_DIR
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

#endif  // IVPF_CAN_DIR

}  // namespace cantest
