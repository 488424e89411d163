#pragma once
// can::device::Axis: what a CiA 402 device drives: one joint's motion, seen from the drive. The
// slave asks it for position and velocity (SI units) and advances it by one cycle toward a target
// velocity; whatever implements it (a motor, the simulator's plant) decides how it gets there.
// Every call is noexcept, allocation-free and returns at once: time is the dt the slave passes.
namespace can::device {

// What one step of the axis ran into.
struct AxisStep {
  bool speed_limited = false;     // the target exceeded the axis's speed and was clamped
  bool position_limited = false;  // the axis reached a position limit and was stopped there
};

class Axis {
 public:
  virtual ~Axis() = default;
  [[nodiscard]] virtual double position() const noexcept = 0;  // rad
  [[nodiscard]] virtual double velocity() const noexcept = 0;  // rad/s
  // Advances by dt seconds toward `velocity_target` (rad/s; non-finite counts as 0).
  virtual AxisStep step(double velocity_target, double dt) noexcept = 0;
  // At rest at once where it stands (the device's reset node).
  virtual void stop() noexcept = 0;

 protected:
  Axis() = default;
  Axis(const Axis&) = default;
  Axis& operator=(const Axis&) = default;
};

}  // namespace can::device
