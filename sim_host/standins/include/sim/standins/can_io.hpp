#pragma once
// Glue for the CAN stand-ins: a can::co::FrameSink over a can::socketcan::Socket that also writes
// a candump log, the monotonic clock, and a stop flag set by SIGINT/SIGTERM.
#include <csignal>
#include <cstdio>

#include "can/protocol/candump.hpp"
#include "can/linux/socket.hpp"
#include "can/linux/socket_bus.hpp"
#include "hal/clock.hpp"

namespace sim::standins {

class SocketSink final : public can::co::FrameSink {
 public:
  SocketSink(can::socketcan::Socket& s, can::co::CandumpLog& log) noexcept : socket_{s}, log_{log} {}
  bool send(const can::co::Frame& f) noexcept override {
    const can::socketcan::SendResult r = socket_.send(f);
    const bool ok = r == can::socketcan::SendResult::kSent || r == can::socketcan::SendResult::kQueued;
    if (ok) {
      log_.log(f, can::socketcan::realtime_us());
    } else {
      ++failures;
    }
    return ok;
  }
  unsigned long failures = 0;

 private:
  can::socketcan::Socket& socket_;
  can::co::CandumpLog& log_;
};

inline volatile std::sig_atomic_t g_stop = 0;
inline void install_stop_handlers() {
  std::signal(SIGINT, [](int) { g_stop = 1; });
  std::signal(SIGTERM, [](int) { g_stop = 1; });
}

}  // namespace sim::standins
