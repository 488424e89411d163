#pragma once
// ivpf-fw's binding of the CAN layer: the SocketCAN socket and the CiA 402 master, driven through
// the master's phases in the cycle's order (send_sync, frames in until the TPDOs are in or a
// deadline, send_commands), with the bus health the master keeps from the controller's error
// frames. The protocol work (SYNC, heartbeat, bring-up) is the master's only. Allocation-free
// after open().
#include <cstdint>

#include "can/master.hpp"
#include "can/socket.hpp"
#include "firmware/control_cycle.hpp"

namespace firmware {

class CanPort {
 public:
  explicit CanPort(const can::BusConfig& cfg) noexcept : master_{cfg} {}
  bool open(const char* ifname) noexcept;
  [[nodiscard]] const char* error() const noexcept { return socket_.error(); }

  void start(std::uint64_t now_us) noexcept { master_.start(now_us); }
  // Receives every queued frame (no waiting).
  int drain(std::uint64_t now_us) noexcept;
  // The master's SYNC phase, when a drive is running. Returns true when sent.
  bool send_sync(std::uint64_t now_us) noexcept;
  // Receives until every running drive has answered the SYNC or deadline_us (CLOCK_MONOTONIC).
  // Returns true when all answered.
  bool collect(std::uint64_t deadline_us) noexcept;
  // Each drive's cycle (bring-up steps, RPDO1 with the target set by write()), the heartbeat.
  void send_commands(std::uint64_t now_us) noexcept;

  can::BusMaster& master() noexcept { return master_; }
  [[nodiscard]] const BusHealth& health() const noexcept { return health_; }
  [[nodiscard]] const can::SocketCounters& socket_counters() const noexcept { return socket_.counters(); }
  [[nodiscard]] std::uint64_t last_feedback_us() const noexcept { return last_rx_us_; }
  [[nodiscard]] bool any_running() const noexcept { return master_.any_running(); }
  [[nodiscard]] bool any_failed() const noexcept { return master_.any_failed(); }

 private:
  class Sink final : public can::FrameSink {
   public:
    explicit Sink(can::Socket& s) noexcept : s_{s} {}
    bool send(const can::Frame& f) noexcept override {
      const can::SendResult r = s_.send(f);
      return r == can::SendResult::kSent || r == can::SendResult::kQueued;
    }

   private:
    can::Socket& s_;
  };
  void handle(const can::Frame& f, std::uint64_t now_us) noexcept;

  can::Socket socket_;
  can::BusMaster master_;
  Sink sink_{socket_};
  BusHealth health_{};
  std::uint64_t last_rx_us_ = 0;
};

std::uint64_t monotonic_us() noexcept;

}  // namespace firmware
