#pragma once
// can::SocketBus: the CAN-backed implementation of hal::JointBus and hal::ObstacleFeed. read()
// drains the socket into the BusMaster; write() hands the targets over and runs one master cycle
// (RPDOs, SYNC, heartbeat) through the socket. Every frame sent and received can be logged in
// candump format.
#include "can/candump.hpp"
#include "can/master.hpp"
#include "can/socket.hpp"
#include "hal/clock.hpp"

namespace can {

// The filters the master needs: SYNC/EMCY (0x080-0x0FF), TPDO1, SDO responses, heartbeats, the
// obstacle sensor's frames, and what only another master would send (NMT, RPDO1: a socket never
// receives its own frames).
SocketOptions master_socket_options() noexcept;

class SocketBus final : public hal::JointBus, public hal::ObstacleFeed {
 public:
  SocketBus(Socket& socket, BusMaster& master, const hal::MonotonicClock& clock, CandumpLog* log = nullptr) noexcept
      : socket_{socket}, master_{master}, clock_{clock}, log_{log}, sink_{*this} {}

  void start() noexcept { master_.start(clock_.now_us()); }
  // Receives every frame already queued, then waits up to timeout_ms for more while the master
  // still awaits a reply. Returns the number of frames received.
  int poll(int timeout_ms) noexcept;
  // One master cycle now (RPDOs, SYNC, master heartbeat).
  void cycle() noexcept { master_.cycle(clock_.now_us(), sink_); }

  bool read(hal::JointBusFeedback& out) noexcept override {
    poll(0);
    return master_.read(out);
  }
  void write(const hal::JointCommand& cmd) noexcept override {
    master_.write(cmd);
    cycle();
  }
  void request(hal::DriveRequest r, int joint = -1) noexcept override { master_.request(r, joint); }
  bool read(hal::ObstacleList& out) noexcept override {
    poll(0);
    return master_.read(out);
  }

  [[nodiscard]] std::uint64_t error_frames() const noexcept { return socket_.counters().error_frames; }
  [[nodiscard]] const ErrorEvent& last_error() const noexcept { return last_error_; }

 private:
  class Sink final : public FrameSink {
   public:
    explicit Sink(SocketBus& bus) noexcept : bus_{bus} {}
    bool send(const Frame& f) noexcept override;

   private:
    SocketBus& bus_;
  };
  void handle(const Frame& f, std::uint64_t kernel_us) noexcept;

  Socket& socket_;
  BusMaster& master_;
  const hal::MonotonicClock& clock_;
  CandumpLog* log_;
  Sink sink_;
  ErrorEvent last_error_{};
};

// Wall-clock microseconds (CLOCK_REALTIME), the time base of candump logs.
std::uint64_t realtime_us() noexcept;

}  // namespace can
