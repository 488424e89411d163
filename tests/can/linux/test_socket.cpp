// SocketCAN wrapper paths that need no CAN kernel: failures are clear errors, never crashes.
#include <CppUTest/TestHarness.h>

#include <linux/can/error.h>

#include <cstring>
#include <string>

#include "can/master/master.hpp"
#include "can/linux/socket.hpp"

TEST_GROUP(SocketErrors){};

TEST(SocketErrors, BadInterfaceNameIsAClearError) {
  can::socketcan::Socket s;
  hal::Result<> r = s.open("");
  CHECK_FALSE(r.ok());
  CHECK_FALSE(s.is_open());
  STRCMP_EQUAL("", r.error().file.c_str());
  STRCMP_EQUAL("interface name", r.error().field.c_str());
  STRCMP_EQUAL("empty", r.error().reason.c_str());
  r = s.open(nullptr);
  STRCMP_EQUAL("interface name: empty", r.message().c_str());
  r = s.open("a-name-that-is-far-too-long");
  CHECK_FALSE(r.ok());
  CHECK_FALSE(s.is_open());
  STRCMP_EQUAL("a-name-that-is-far-too-long", r.error().file.c_str());
  STRCMP_EQUAL("interface name", r.error().field.c_str());
  STRCMP_EQUAL("longer than 15 characters", r.error().reason.c_str());
  STRCMP_EQUAL("a-name-that-is-far-too-long: interface name: longer than 15 characters", r.message().c_str());
}

TEST(SocketErrors, MissingKernelSupportOrInterfaceIsAClearError) {
  can::socketcan::Socket s;
  // Either this kernel has no AF_CAN (EAFNOSUPPORT) or it has no interface of that name: both
  // must leave the socket closed with an error that names the interface and says which step.
  const hal::Result<> r = s.open("nosuchcan0");
  CHECK_FALSE(r.ok());
  CHECK_FALSE(s.is_open());
  STRCMP_EQUAL("nosuchcan0", r.error().file.c_str());
  const std::string& step = r.error().field;
  CHECK_TEXT(step == "socket(PF_CAN, SOCK_RAW, CAN_RAW)" || step == "interface lookup (SIOCGIFINDEX)", step.c_str());
  CHECK_FALSE(r.error().reason.empty());
  UT_PRINT(r.message().c_str());
}

TEST(SocketErrors, ClosedSocketRefusesIo) {
  can::socketcan::Socket s;
  can::co::Frame f;
  std::uint64_t t = 0;
  CHECK_TRUE(s.send(f) == can::socketcan::SendResult::kError);
  CHECK_TRUE(s.receive(f, t, 0) == can::socketcan::RecvResult::kError);
  CHECK_EQUAL(0, s.flush());
  can::socketcan::Socket moved{static_cast<can::socketcan::Socket&&>(s)};
  CHECK_FALSE(moved.is_open());
}

TEST(SocketErrors, TooManyFiltersIsRejected) {
  can::socketcan::SocketOptions o;
  o.filter_count = can::socketcan::SocketOptions::kMaxFilters + 1;
  can::socketcan::Socket s;
  const hal::Result<> r = s.open("vcan0", o);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL("vcan0", r.error().file.c_str());
  STRCMP_EQUAL("filters", r.error().field.c_str());
  STRCMP_EQUAL("17: more than 16", r.error().reason.c_str());
}

TEST_GROUP(ErrorFrames){};

TEST(ErrorFrames, DecodeClasses) {
  can::co::Frame f;
  f.flags = can::co::Frame::kError;
  f.id = CAN_ERR_BUSOFF | CAN_ERR_CRTL;
  f.len = 8;
  f.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  const can::socketcan::ErrorEvent e = can::socketcan::decode_error_frame(f);
  CHECK_TRUE(e.bus_off);
  CHECK_TRUE(e.controller);
  CHECK_TRUE(e.controller_passive);
  CHECK_FALSE(e.ack);
  f.flags = 0;
  CHECK_FALSE(can::socketcan::decode_error_frame(f).bus_off);  // not an error frame
}

TEST(ErrorFrames, GivenPassiveThenActiveThenRestartedFramesThenMasterRecoversAndReBringsUp) {
  can::master::BusMaster m;
  m.start(0);
  can::co::Frame f;
  f.flags = can::co::Frame::kError;
  f.len = 8;
  f.id = CAN_ERR_CRTL;
  f.data[1] = CAN_ERR_CRTL_RX_PASSIVE;
  can::socketcan::apply_error_event(can::socketcan::decode_error_frame(f), m, 10);
  CHECK_TRUE(m.bus_status().error_passive);
  f.data[1] = CAN_ERR_CRTL_ACTIVE;
  CHECK_TRUE(can::socketcan::decode_error_frame(f).controller_active);
  can::socketcan::apply_error_event(can::socketcan::decode_error_frame(f), m, 20);
  CHECK_FALSE(m.bus_status().error_passive);
  f.id = CAN_ERR_BUSOFF;
  f.data[1] = 0;
  can::socketcan::apply_error_event(can::socketcan::decode_error_frame(f), m, 30);
  CHECK_TRUE(m.bus_status().bus_off);
  f.id = CAN_ERR_RESTARTED;
  can::socketcan::apply_error_event(can::socketcan::decode_error_frame(f), m, 40);
  CHECK_FALSE(m.bus_status().bus_off);
  CHECK_EQUAL(2U, m.drive(0).counters().bring_ups);
}

// Every frame of one drain gets its own receive time: N frames queued 400 us apart, drained at
// once, reach the master with N distinct times in their order, each its age before the drain
// (the kernel's SO_TIMESTAMP on a socketpair; no CAN kernel needed).
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include "can/linux/socket_bus.hpp"
#include "hal/memory.hpp"

TEST_GROUP(DrainStamps){};

TEST(DrainStamps, GivenNFramesQueuedApartWhenDrainedAtOnceThenNDistinctReceiveTimesInOrder) {
  int sv[2] = {-1, -1};
  CHECK_EQUAL(0, ::socketpair(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0, sv));
  can::socketcan::Socket sock;
  const hal::Result<> adopted = sock.adopt(sv[0]);
  CHECK_TEXT(adopted.ok(), adopted.message().c_str());
  constexpr int kFrames = 6;
  // EMCYs of node 1 with distinct codes: the master keeps each one's time in its history.
  for (int i = 0; i < kFrames; ++i) {
    can_frame cf{};
    cf.can_id = 0x081;
    cf.len = 8;
    cf.data[0] = static_cast<std::uint8_t>(0x10 + i);
    cf.data[1] = 0x42;
    CHECK_EQUAL(static_cast<long>(sizeof cf), static_cast<long>(::write(sv[1], &cf, sizeof cf)));
    ::usleep(400);
  }
  can::master::BusMaster master;
  hal::ManualClock clock{50'000'000};
  can::socketcan::SocketBus bus{sock, master, clock};
  CHECK_EQUAL(kFrames, bus.drain(clock.now_us()));
  const can::master::Cia402Drive& d = master.drive(0);
  CHECK_EQUAL(kFrames, d.emcy_count());
  // History is newest first: emcy(0) is the last frame written.
  std::uint64_t later = clock.now_us() + 1;
  for (int i = 0; i < kFrames; ++i) {
    const can::master::EmcyRecord& e = d.emcy(i);
    CHECK_EQUAL(0x4210 + (kFrames - 1 - i), e.code);  // code 0x4210 + k for the k-th frame written
    CHECK(e.t_us < later);                       // strictly earlier than the next frame's
    CHECK(e.t_us <= clock.now_us());
    if (i + 1 < kFrames) CHECK(e.t_us - d.emcy(i + 1).t_us >= 300);  // about the 400 us they were apart
    later = e.t_us;
  }
  ::close(sv[1]);
}
