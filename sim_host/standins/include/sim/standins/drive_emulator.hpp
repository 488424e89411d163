#pragma once
// sim::standins::DriveEmulator: one emulated CiA 402 drive: a can::device::Cia402Slave whose axis
// is a sim::JointPlant (acceleration, speed and position limits, so the drive moves as the
// in-process simulator's arm does), serving by default the shipped EDS
// (can/eds/ivpf_cia402_drive.eds, compiled in). DriveBank holds the six of the arm. Construction
// and load_dictionary allocate (start-up); the slave's calls are as can/device/cia402_slave.hpp
// says: noexcept, time an argument, frames out through a can::co::FrameSink.
#include <array>
#include <cstdint>

#include "can/config/eds.hpp"
#include "can/device/axis.hpp"
#include "can/device/cia402_slave.hpp"
#include "hal/joint_bus.hpp"
#include "hal/base/result.hpp"
#include "sim/joint_plant.hpp"

namespace sim::standins {

// The shipped EDS (can::config::shipped_eds_text), parsed once, at program start.
const can::config::EdsDictionary& shipped_eds() noexcept;

// A sim::JointPlant as a drive's axis.
class PlantAxis final : public can::device::Axis {
 public:
  PlantAxis() noexcept = default;
  PlantAxis(const JointPlantLimits& limits, double q0) noexcept : plant_{limits, q0} {}
  [[nodiscard]] double position() const noexcept override { return plant_.position(); }
  [[nodiscard]] double velocity() const noexcept override { return plant_.velocity(); }
  can::device::AxisStep step(double velocity_target, double dt) noexcept override {
    const PlantStep s = plant_.step(velocity_target, dt);
    return {s.speed_limited, s.position_limited};
  }
  void stop() noexcept override { plant_.reset(plant_.position()); }
  [[nodiscard]] const JointPlant& plant() const noexcept { return plant_; }

 private:
  JointPlant plant_{};
};

namespace detail {
// The axis as a base, so that it exists before the slave that is given it.
struct AxisBase {
  PlantAxis plant_axis_;
};
}  // namespace detail

class DriveEmulator : private detail::AxisBase, public can::device::Cia402Slave {
 public:
  DriveEmulator() noexcept;
  // With the shipped EDS's dictionary.
  DriveEmulator(std::uint8_t node, const JointPlantLimits& limits, double q0) noexcept;
  DriveEmulator(const DriveEmulator& o);
  DriveEmulator(DriveEmulator&& o) noexcept;
  DriveEmulator& operator=(const DriveEmulator& o);
  DriveEmulator& operator=(DriveEmulator&& o) noexcept;
  ~DriveEmulator() = default;

  // Replaces the dictionary by the one of `eds` (start-up only: it allocates); power_on() applies
  // its defaults. The error names the file, section and key of a DefaultValue that is no value.
  hal::Result<> load_dictionary(const can::config::EdsDictionary& eds);
  [[nodiscard]] const JointPlant& plant() const noexcept { return plant_axis_.plant(); }

  // What the shipped EDS holds (the tests compare the served values with these).
  static constexpr const char* kDeviceName = "IVPF CiA 402 drive emulator";  // 0x1008
  static constexpr std::uint32_t kVendorId = 0x49565046;  // 'IVPF' (this project's emulator)
  static constexpr std::uint32_t kProductCode = 0x00000402;
  static constexpr std::uint32_t kDeviceType = 0x00020192;  // CiA 402, servo drive
  static constexpr std::uint32_t kSupportedModes = 0x00000184;  // pv, csp, csv
};

class DriveBank {
 public:
  static constexpr int kDrives = hal::kJoints;
  // Nodes first_node..first_node+5 with the J2N6S200's limits, starting at the default pose.
  explicit DriveBank(std::uint8_t first_node = 1) noexcept;
  // The same with the given plant limits and start pose (e2e: the scenario's).
  DriveBank(std::uint8_t first_node, const std::array<JointPlantLimits, kDrives>& limits,
            const std::array<double, kDrives>& q0) noexcept;
  void power_on(std::uint64_t now_us, can::co::FrameSink& out) noexcept;
  void on_frame(const can::co::Frame& f, std::uint64_t now_us, can::co::FrameSink& out) noexcept;
  void process(std::uint64_t now_us, can::co::FrameSink& out) noexcept;
  // node 1..6 (relative to first_node), or 0 for all.
  bool inject(int node, can::device::DriveFault f, std::uint64_t now_us, can::co::FrameSink& out) noexcept;
  DriveEmulator& drive(int j) noexcept { return drives_[static_cast<std::size_t>(j)]; }
  const DriveEmulator& drive(int j) const noexcept { return drives_[static_cast<std::size_t>(j)]; }

 private:
  std::array<DriveEmulator, kDrives> drives_{};
};

}  // namespace sim::standins
