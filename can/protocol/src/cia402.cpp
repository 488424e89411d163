// The factor group's units (can/protocol/cia402.hpp).
#include <cmath>
#include <numbers>

#include "can/protocol/cia402.hpp"

namespace can::co {

bool si_velocity_unit(std::uint32_t code, double& rad_s) noexcept {
  const auto prefix = static_cast<std::int8_t>(static_cast<std::uint8_t>(code >> 24));
  const auto num = static_cast<std::uint8_t>(code >> 16);
  const auto den = static_cast<std::uint8_t>(code >> 8);
  if ((code & 0xFFU) != 0 || prefix < -9 || prefix > 3) return false;
  double n = 0.0;
  switch (num) {
    case si::kRadian: n = 1.0; break;
    case si::kDegree: n = std::numbers::pi / 180.0; break;
    case si::kRevolution: n = 2.0 * std::numbers::pi; break;
    default: return false;
  }
  double d = 0.0;
  switch (den) {
    case si::kSecond: d = 1.0; break;
    case si::kMinute: d = 60.0; break;
    default: return false;
  }
  rad_s = n / d * std::pow(10.0, prefix);
  return true;
}

bool units_of(const FactorGroup& f, DriveUnits& out) noexcept {
  double v = 0.0;
  if (f.encoder_increments == 0 || f.encoder_revolutions == 0 || f.gear_motor_revolutions == 0 ||
      f.gear_shaft_revolutions == 0 || !si_velocity_unit(f.si_unit_velocity, v)) {
    return false;
  }
  // One increment is 1/increments of encoder_revolutions motor turns; the joint turns
  // shaft/motor as far.
  out.position_rad = 2.0 * std::numbers::pi * static_cast<double>(f.encoder_revolutions) / static_cast<double>(f.encoder_increments) *
                     static_cast<double>(f.gear_shaft_revolutions) / static_cast<double>(f.gear_motor_revolutions);
  out.velocity_rad_s = v;
  out.velocity16_rad_s = 100.0 * v;
  return true;
}

}  // namespace can::co
