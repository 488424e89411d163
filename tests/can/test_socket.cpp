// SocketCAN wrapper paths that need no CAN kernel: failures are clear errors, never crashes.
#include <CppUTest/TestHarness.h>

#include <linux/can/error.h>

#include <cstring>
#include <string>

#include "can/master.hpp"
#include "can/socket.hpp"

TEST_GROUP(SocketErrors){};

TEST(SocketErrors, BadInterfaceNameIsAClearError) {
  can::Socket s;
  CHECK_FALSE(s.open(""));
  CHECK_FALSE(s.is_open());
  CHECK(std::string{s.error()}.find("invalid interface name") != std::string::npos);
  CHECK_FALSE(s.open("a-name-that-is-far-too-long"));
  CHECK(std::strlen(s.error()) > 0);
}

TEST(SocketErrors, MissingKernelSupportOrInterfaceIsAClearError) {
  can::Socket s;
  // Either this kernel has no AF_CAN (EAFNOSUPPORT) or it has no interface of that name: both
  // must leave the socket closed with a message that says which.
  CHECK_FALSE(s.open("nosuchcan0"));
  CHECK_FALSE(s.is_open());
  const std::string e = s.error();
  CHECK_TEXT(e.find("socket(PF_CAN") != std::string::npos || e.find("interface lookup") != std::string::npos,
             e.c_str());
  UT_PRINT(e.c_str());
}

TEST(SocketErrors, ClosedSocketRefusesIo) {
  can::Socket s;
  can::Frame f;
  std::uint64_t t = 0;
  CHECK_TRUE(s.send(f) == can::SendResult::kError);
  CHECK_TRUE(s.receive(f, t, 0) == can::RecvResult::kError);
  CHECK_EQUAL(0, s.flush());
  can::Socket moved{static_cast<can::Socket&&>(s)};
  CHECK_FALSE(moved.is_open());
}

TEST(SocketErrors, TooManyFiltersIsRejected) {
  can::SocketOptions o;
  o.filter_count = can::SocketOptions::kMaxFilters + 1;
  can::Socket s;
  CHECK_FALSE(s.open("vcan0", o));
  CHECK(std::string{s.error()}.find("filters") != std::string::npos);
}

TEST_GROUP(ErrorFrames){};

TEST(ErrorFrames, DecodeClasses) {
  can::Frame f;
  f.flags = can::Frame::kError;
  f.id = CAN_ERR_BUSOFF | CAN_ERR_CRTL;
  f.len = 8;
  f.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  const can::ErrorEvent e = can::decode_error_frame(f);
  CHECK_TRUE(e.bus_off);
  CHECK_TRUE(e.controller);
  CHECK_TRUE(e.controller_passive);
  CHECK_FALSE(e.ack);
  f.flags = 0;
  CHECK_FALSE(can::decode_error_frame(f).bus_off);  // not an error frame
}

TEST(ErrorFrames, GivenPassiveThenActiveThenRestartedFramesThenMasterRecoversAndReBringsUp) {
  can::BusMaster m;
  m.start(0);
  can::Frame f;
  f.flags = can::Frame::kError;
  f.len = 8;
  f.id = CAN_ERR_CRTL;
  f.data[1] = CAN_ERR_CRTL_RX_PASSIVE;
  can::apply_error_event(can::decode_error_frame(f), m, 10);
  CHECK_TRUE(m.bus_status().error_passive);
  f.data[1] = CAN_ERR_CRTL_ACTIVE;
  CHECK_TRUE(can::decode_error_frame(f).controller_active);
  can::apply_error_event(can::decode_error_frame(f), m, 20);
  CHECK_FALSE(m.bus_status().error_passive);
  f.id = CAN_ERR_BUSOFF;
  f.data[1] = 0;
  can::apply_error_event(can::decode_error_frame(f), m, 30);
  CHECK_TRUE(m.bus_status().bus_off);
  f.id = CAN_ERR_RESTARTED;
  can::apply_error_event(can::decode_error_frame(f), m, 40);
  CHECK_FALSE(m.bus_status().bus_off);
  CHECK_EQUAL(2U, m.drive(0).counters().bring_ups);
}
