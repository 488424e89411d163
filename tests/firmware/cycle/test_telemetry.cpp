// firmware::cycle::SpscRing (the telemetry ring): drops when full, keeps the order.
#include "firmware/cycle/telemetry.hpp"

#include <CppUTest/TestHarness.h>

TEST_GROUP(FirmwareTelemetry){};

TEST(FirmwareTelemetry, RingDropsWhenFullAndKeepsOrder) {
  auto* ring = new firmware::cycle::SpscRing<int, 4>;
  for (int i = 0; i < 6; ++i) ring->push(i);
  CHECK_EQUAL(2U, ring->dropped());
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    CHECK(ring->pop(v));
    CHECK_EQUAL(i, v);
  }
  CHECK_FALSE(ring->pop(v));
  delete ring;
}
