// sim::standins::DriveEmulator and DriveBank (see sim/standins/drive_emulator.hpp).
#include "sim/standins/drive_emulator.hpp"

#include <cstdio>
#include <utility>
#include <vector>

namespace sim::standins {

const can::config::EdsDictionary& shipped_eds() noexcept {
  static const can::config::EdsDictionary d = [] {
    can::config::EdsDictionary out;
    if (const hal::Result<> r = can::config::load_eds_text(can::config::kShippedEdsName, can::config::shipped_eds_text(), out);
        !r) {
      std::fprintf(stderr, "%s\n", r.message().c_str());  // a build defect: the EDS tests check the file
    }
    return out;
  }();
  return d;
}

namespace {
// Parsed at program start, not inside the first emulator's user (a test's leak count sees only that).
[[maybe_unused]] const can::config::EdsDictionary& kShippedAtStart = shipped_eds();
}  // namespace

DriveEmulator::DriveEmulator() noexcept : DriveEmulator(1, JointPlantLimits{}, 0.0) {}

DriveEmulator::DriveEmulator(std::uint8_t node, const JointPlantLimits& limits, double q0) noexcept
    : AxisBase{PlantAxis{limits, q0}}, Cia402Slave{node, plant_axis_} {
  if (const hal::Result<> r = load_dictionary(shipped_eds()); !r) {
    std::fprintf(stderr, "%s\n", r.message().c_str());
  }
}

DriveEmulator::DriveEmulator(const DriveEmulator& o) : AxisBase(o), Cia402Slave{o} { rebind(plant_axis_); }

DriveEmulator::DriveEmulator(DriveEmulator&& o) noexcept : AxisBase(o), Cia402Slave{std::move(o)} { rebind(plant_axis_); }

DriveEmulator& DriveEmulator::operator=(const DriveEmulator& o) {
  AxisBase::operator=(o);
  Cia402Slave::operator=(o);
  rebind(plant_axis_);
  return *this;
}

DriveEmulator& DriveEmulator::operator=(DriveEmulator&& o) noexcept {
  AxisBase::operator=(o);
  Cia402Slave::operator=(std::move(o));
  rebind(plant_axis_);
  return *this;
}

hal::Result<> DriveEmulator::load_dictionary(const can::config::EdsDictionary& eds) {
  std::vector<can::device::OdEntry> od;
  if (const hal::Result<> r = can::config::device_dictionary(eds, node(), od); !r) return r;
  set_dictionary(std::move(od));
  return {};
}

DriveBank::DriveBank(std::uint8_t first_node) noexcept
    : DriveBank(first_node, j2n6s200_plant_limits(), default_start_pose()) {}

DriveBank::DriveBank(std::uint8_t first_node, const std::array<JointPlantLimits, kDrives>& lim,
                     const std::array<double, kDrives>& q0) noexcept {
  for (std::size_t j = 0; j < drives_.size(); ++j) {
    drives_[j] = DriveEmulator{static_cast<std::uint8_t>(first_node + j), lim[j], q0[j]};
  }
}

void DriveBank::power_on(std::uint64_t now_us, can::co::FrameSink& out) noexcept {
  for (auto& d : drives_) d.power_on(now_us, out);
}

void DriveBank::on_frame(const can::co::Frame& f, std::uint64_t now_us, can::co::FrameSink& out) noexcept {
  for (auto& d : drives_) d.on_frame(f, now_us, out);
}

void DriveBank::process(std::uint64_t now_us, can::co::FrameSink& out) noexcept {
  for (auto& d : drives_) d.process(now_us, out);
}

bool DriveBank::inject(int node, can::device::DriveFault f, std::uint64_t now_us, can::co::FrameSink& out) noexcept {
  if (node < 0 || node > kDrives) {
    return false;
  }
  for (int j = 0; j < kDrives; ++j) {
    if (node == 0 || node == j + 1) drive(j).inject(f, now_us, out);
  }
  return true;
}

}  // namespace sim::standins
