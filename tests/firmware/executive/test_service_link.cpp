// firmware::executive::WatchdogSchedule: WATCHDOG=1 at half the interval systemd asks for, as a
// pure function of the cycle's time; NullServiceLink drops every message.
#include <cstdint>

#include "firmware/executive/service_link.hpp"

#include <CppUTest/TestHarness.h>

TEST_GROUP(Watchdog){};

TEST(Watchdog, GivenATwoSecondInterval_ThenPingsAtTheFirstCycleAndEverySecond) {
  firmware::executive::WatchdogSchedule w(2000000);
  CHECK(w.enabled());
  CHECK_EQUAL(std::uint64_t{1000000}, w.every_us());
  CHECK(w.due(5000000));
  CHECK_FALSE(w.due(5004000));
  CHECK_FALSE(w.due(5999999));
  CHECK(w.due(6000000));
  CHECK_FALSE(w.due(6500000));
  CHECK(w.due(7200000));  // a late cycle pings at once; the next one is a second after it
  CHECK_FALSE(w.due(8100000));
  CHECK(w.due(8200000));
}

TEST(Watchdog, GivenNoInterval_ThenNeverDue) {
  firmware::executive::WatchdogSchedule w(0);
  CHECK_FALSE(w.enabled());
  CHECK_FALSE(w.due(0));
  CHECK_FALSE(w.due(10000000));
}

TEST(Watchdog, GivenNoServiceManager_ThenTheNullLinkDropsEveryMessage) {
  firmware::executive::NullServiceLink link;
  firmware::executive::ServiceLink& as_base = link;
  CHECK_FALSE(as_base.send("WATCHDOG=1"));
  CHECK_FALSE(as_base.send("READY=1", 7));
}
