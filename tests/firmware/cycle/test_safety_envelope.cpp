// firmware::cycle::SeparationMonitor's protective distance formula.
#include <cmath>
#include <limits>

#include "firmware/cycle/config.hpp"
#include "firmware/cycle/safety_envelope.hpp"

#include <CppUTest/TestHarness.h>

TEST_GROUP(FirmwareEnvelope){};

TEST(FirmwareEnvelope, ProtectiveDistanceFormula) {
  firmware::cycle::EnvelopeConfig e;
  e.reaction_time_s = 0.1;
  e.stop_decel = 2.0;
  e.intrusion = 0.01;
  e.z_d = 0.02;
  e.z_r = 0.005;
  // v_r = 0.4, v_h = 0.5: T_s = 0.2; S_h = 0.5*0.3 = 0.15; S_r = 0.04; S_s = 0.04; + 0.035
  DOUBLES_EQUAL(0.265, firmware::cycle::protective_distance(e, 0.4, 0.5), 1e-12);
  // The allowed speed is the inverse: S_p(v_allow) = d.
  const double v = firmware::cycle::allowed_approach_speed(e, 0.265, 0.5);
  DOUBLES_EQUAL(0.4, v, 1e-12);
  // Closer than the stationary part (v_h T_r + C + Z): no approach at all.
  DOUBLES_EQUAL(0.0, firmware::cycle::allowed_approach_speed(e, 0.08, 0.5), 0);
  // v_h_min is a floor of the obstacle's speed.
  e.v_h_min = 1.6;
  DOUBLES_EQUAL(1.6 * 0.1 + 0.035, firmware::cycle::protective_distance(e, 0.0, 0.0), 1e-12);
}
