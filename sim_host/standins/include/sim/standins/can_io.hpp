#pragma once
// Glue for the CAN stand-ins: a FrameSink over a can::Socket that also writes a candump log, the
// monotonic clock, and a stop flag set by SIGINT/SIGTERM.
#include <csignal>
#include <cstdio>

#include "can/candump.hpp"
#include "can/socket.hpp"
#include "can/socket_bus.hpp"
#include "hal/clock.hpp"

namespace sim::cli {

class SocketSink final : public can::FrameSink {
 public:
  SocketSink(can::Socket& s, can::CandumpLog& log) noexcept : socket_{s}, log_{log} {}
  bool send(const can::Frame& f) noexcept override {
    const can::SendResult r = socket_.send(f);
    const bool ok = r == can::SendResult::kSent || r == can::SendResult::kQueued;
    if (ok) {
      log_.log(f, can::realtime_us());
    } else {
      ++failures;
    }
    return ok;
  }
  unsigned long failures = 0;

 private:
  can::Socket& socket_;
  can::CandumpLog& log_;
};

inline volatile std::sig_atomic_t g_stop = 0;
inline void install_stop_handlers() {
  std::signal(SIGINT, [](int) { g_stop = 1; });
  std::signal(SIGTERM, [](int) { g_stop = 1; });
}

}  // namespace sim::cli
