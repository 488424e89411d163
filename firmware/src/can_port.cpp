#include "can_port.hpp"

#include <poll.h>

#include <ctime>

#include "can/socket_bus.hpp"

namespace firmware {

std::uint64_t monotonic_us() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000U + static_cast<std::uint64_t>(ts.tv_nsec) / 1000U;
}

bool CanPort::open(const char* ifname) noexcept { return socket_.open(ifname, can::master_socket_options()); }

void CanPort::handle(const can::Frame& f, std::uint64_t now_us) noexcept {
  if (f.is_error()) {
    // The master keeps the bus state: passive until CAN_ERR_CRTL_ACTIVE, bus-off until the
    // restart, which also re-runs every drive's bring-up.
    can::apply_error_event(can::decode_error_frame(f), master_, now_us);
    health_.bus_off = master_.bus_status().bus_off;
    health_.error_passive = master_.bus_status().error_passive;
    return;
  }
  master_.on_frame(f, now_us);
  if (f.id > can::co::kTpdo1Base && f.id <= can::co::kTpdo1Base + 127) last_rx_us_ = now_us;  // any TPDO1
}

int CanPort::drain(std::uint64_t now_us) noexcept {
  int n = 0;
  can::Frame f;
  std::uint64_t stamp = 0;
  while (socket_.receive(f, stamp, 0) == can::RecvResult::kFrame) {
    handle(f, now_us);
    ++n;
  }
  return n;
}

bool CanPort::send_sync(std::uint64_t now_us) noexcept {
  socket_.flush();
  return master_.send_sync(now_us, sink_);
}

bool CanPort::collect(std::uint64_t deadline_us) noexcept {
  for (;;) {
    drain(monotonic_us());
    if (!master_.awaiting_feedback()) return true;
    const std::uint64_t now = monotonic_us();
    if (now >= deadline_us) return false;
    const std::uint64_t wait = deadline_us - now;
    pollfd p{socket_.fd(), POLLIN, 0};
    const timespec ts{static_cast<time_t>(wait / 1000000U), static_cast<long>((wait % 1000000U) * 1000U)};
    ppoll(&p, 1, &ts, nullptr);
  }
}

void CanPort::send_commands(std::uint64_t now_us) noexcept {
  master_.send_commands(now_us, sink_);
  socket_.flush();
}

}  // namespace firmware
