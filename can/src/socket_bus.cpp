#include "can/socket_bus.hpp"

#include <ctime>

namespace can {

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
  o.filters[4] = {map::kObstacleEndId, 0x7FF};        // obstacle list end
  o.filters[5] = {map::kObstaclePoseBase, 0x7C0};     // 0x680-0x6BF: obstacle frames
  o.filters[6] = {co::kRpdo1Base, 0x780};             // 0x200-0x27F: RPDO1 of another producer
  o.filters[7] = {co::kNmtId, 0x7FF};                 // NMT from another master
  o.filter_count = 8;
  o.error_frames = true;
  return o;
}

bool SocketBus::Sink::send(const Frame& f) noexcept {
  const SendResult r = bus_.socket_.send(f);
  if (bus_.log_ != nullptr && (r == SendResult::kSent || r == SendResult::kQueued)) {
    bus_.log_->log(f, realtime_us());
  }
  // Queued frames go out on the next send/flush: for the protocol they are sent.
  return r == SendResult::kSent || r == SendResult::kQueued;
}

void SocketBus::handle(const Frame& f, std::uint64_t kernel_us) noexcept {
  if (log_ != nullptr) {
    log_->log(f, kernel_us != 0 ? kernel_us : realtime_us());
  }
  if (f.is_error()) {
    last_error_ = decode_error_frame(f);
    apply_error_event(last_error_, master_, clock_.now_us());
    return;
  }
  master_.on_frame(f, clock_.now_us());
}

int SocketBus::poll(int timeout_ms) noexcept {
  int n = 0;
  socket_.flush();
  const std::uint64_t deadline = clock_.now_us() + static_cast<std::uint64_t>(timeout_ms > 0 ? timeout_ms : 0) * 1000U;
  for (;;) {
    Frame f;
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
    handle(f, stamp);
    ++n;
  }
}

}  // namespace can
