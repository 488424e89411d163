#include "can/linux/socket_bus.hpp"

#include <poll.h>

#include <ctime>

namespace can::socketcan {

std::uint64_t realtime_us() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000U + static_cast<std::uint64_t>(ts.tv_nsec) / 1000U;
}

SocketOptions master_socket_options() noexcept {
  SocketOptions o;
  o.filters[0] = {0x080, 0x780};                      // 0x080-0x0FF: EMCY (SYNC is ours)
  o.filters[1] = {co::kTpdo1Base, 0x780};             // 0x180-0x1FF: TPDO1
  o.filters[2] = {co::kSdoTxBase, 0x780};             // 0x580-0x5FF: SDO responses
  o.filters[3] = {co::kHeartbeatBase, 0x780};         // 0x700-0x77F: heartbeats
  o.filters[4] = {co::kObstacleEndId, 0x7FF};        // obstacle list end
  o.filters[5] = {co::kObstaclePoseBase, 0x7C0};     // 0x680-0x6BF: obstacle frames
  o.filters[6] = {co::kRpdo1Base, 0x780};             // 0x200-0x27F: RPDO1 of another producer
  o.filters[7] = {co::kNmtId, 0x7FF};                 // NMT from another master
  o.filters[8] = {co::kTpdo2Base, 0x780};             // 0x280-0x2FF: TPDO2 (velocity actual, standard mapping)
  o.filter_count = 9;
  o.error_frames = true;
  return o;
}

bool SocketBus::Sink::send(const co::Frame& f) noexcept {
  const SendResult r = bus_.socket_.send(f);
  if (bus_.log_ != nullptr && (r == SendResult::kSent || r == SendResult::kQueued)) {
    bus_.log_->log(f, realtime_us());
  }
  // Queued frames go out on the next send/flush: for the protocol they are sent.
  return r == SendResult::kSent || r == SendResult::kQueued;
}

void SocketBus::handle(const co::Frame& f, std::uint64_t kernel_us, std::uint64_t now_us) noexcept {
  if (log_ != nullptr) {
    log_->log(f, kernel_us != 0 ? kernel_us : realtime_us());
  }
  if (f.is_error()) {
    // The master keeps the bus state: passive until CAN_ERR_CRTL_ACTIVE, bus-off until the
    // restart, which also re-runs every drive's bring-up.
    last_error_ = decode_error_frame(f);
    apply_error_event(last_error_, master_, now_us);
    return;
  }
  master_.on_frame(f, now_us);
  if (!f.is_extended() && f.id > co::kTpdo1Base && f.id <= co::kTpdo1Base + 127) {
    last_tpdo_us_ = now_us;  // any node's TPDO1
  }
}

std::uint64_t receive_time(const hal::MonotonicClock& clock, std::uint64_t kernel_us) noexcept {
  const std::uint64_t now = clock.now_us();
  if (kernel_us == 0) return now;
  const std::uint64_t wall = realtime_us();
  const std::uint64_t age = wall > kernel_us ? wall - kernel_us : 0;
  return now > age ? now - age : 0;
}

int SocketBus::drain(std::uint64_t now_us) noexcept {
  int n = 0;
  co::Frame f;
  std::uint64_t stamp = 0;
  std::uint64_t last = 0;
  while (socket_.receive(f, stamp, 0) == RecvResult::kFrame) {
    std::uint64_t t = receive_time(clock_, stamp);
    t = t > now_us ? now_us : t;  // the cycle's feedback is never from its future
    t = t < last ? last : t;      // in receive order
    last = t;
    handle(f, stamp, t);
    ++n;
  }
  return n;
}

bool SocketBus::send_sync(std::uint64_t now_us) noexcept {
  socket_.flush();
  return master_.send_sync(now_us, sink_);
}

bool SocketBus::collect(std::uint64_t deadline_us) noexcept {
  for (;;) {
    drain(clock_.now_us());
    if (!master_.awaiting_feedback()) {
      return true;
    }
    const std::uint64_t now = clock_.now_us();
    if (now >= deadline_us) {
      return false;
    }
    const std::uint64_t wait = deadline_us - now;
    pollfd p{socket_.fd(), POLLIN, 0};
    const timespec ts{static_cast<time_t>(wait / 1000000U), static_cast<long>((wait % 1000000U) * 1000U)};
    ppoll(&p, 1, &ts, nullptr);
  }
}

void SocketBus::send_commands(std::uint64_t now_us) noexcept {
  master_.send_commands(now_us, sink_);
  socket_.flush();
}

int SocketBus::poll(int timeout_ms) noexcept {
  int n = 0;
  socket_.flush();
  const std::uint64_t deadline = clock_.now_us() + static_cast<std::uint64_t>(timeout_ms > 0 ? timeout_ms : 0) * 1000U;
  for (;;) {
    co::Frame f;
    std::uint64_t stamp = 0;
    int wait_ms = 0;
    if (timeout_ms > 0 && master_.awaiting_reply()) {
      const std::uint64_t now = clock_.now_us();
      if (now >= deadline) {
        wait_ms = 0;
      } else {
        wait_ms = static_cast<int>((deadline - now + 999U) / 1000U);
      }
    }
    const RecvResult r = socket_.receive(f, stamp, wait_ms);
    if (r != RecvResult::kFrame) {
      if (wait_ms == 0) {
        return n;
      }
      continue;  // timed out one slice: loop re-checks the deadline
    }
    handle(f, stamp, clock_.now_us());
    ++n;
  }
}

}  // namespace can::socketcan
