#pragma once
// can::socketcan::SocketBus: the one SocketCAN binding of the CiA 402 master (ivpf-fw and the vcan
// suite, and so the simulator's e2e, which runs ivpf-fw). Two ways to drive it:
//  * the master's phases in the cycle's order, each with its time, as ivpf-fw does: drain,
//    send_sync, collect (frames until every running drive has answered the SYNC, or a deadline),
//    send_commands;
//  * the hal::JointBus / hal::ObstacleFeed view: read() drains the socket into the BusMaster,
//    write() hands the targets over and runs one master cycle (RPDOs, SYNC, heartbeat).
// Error frames go to the master (bus-off, error passive, restart). Every frame sent and received
// can be logged in candump format. Allocation-free; the protocol work is the master's only.
#include "can/protocol/candump.hpp"
#include "can/master/master.hpp"
#include "can/linux/socket.hpp"
#include "hal/clock.hpp"

namespace can::socketcan {

// The filters the master needs: SYNC/EMCY (0x080-0x0FF), TPDO1, SDO responses, heartbeats, the
// obstacle sensor's frames, and what only another master would send (NMT, RPDO1: a socket never
// receives its own frames).
SocketOptions master_socket_options() noexcept;

class SocketBus final : public hal::JointBus, public hal::ObstacleFeed {
 public:
  SocketBus(Socket& socket, can::master::BusMaster& master, const hal::MonotonicClock& clock, co::CandumpLog* log = nullptr) noexcept
      : socket_{socket}, master_{master}, clock_{clock}, log_{log}, sink_{*this} {}

  void start() noexcept { master_.start(clock_.now_us()); }
  // Receives every frame already queued, then waits up to timeout_ms for more while the master
  // still awaits a reply. Returns the number of frames received.
  int poll(int timeout_ms) noexcept;
  // One master cycle now (RPDOs, SYNC, master heartbeat).
  void cycle() noexcept { master_.cycle(clock_.now_us(), sink_); }

  // The phases (can::master::BusMaster::send_sync / on_frame / send_commands over this socket):
  // Receives every queued frame without waiting, each at its own receive time (receive_time, no
  // later than now_us, the cycle's time, nor earlier than the previous frame's). Returns the number
  // received.
  int drain(std::uint64_t now_us) noexcept;
  // Retries what the kernel refused last cycle, then SYNC when a drive runs. True when sent.
  bool send_sync(std::uint64_t now_us) noexcept;
  // Receives until no running drive owes its TPDO for the last SYNC, or until deadline_us (the
  // clock's time base), waiting in ppoll. True when all answered.
  bool collect(std::uint64_t deadline_us) noexcept;
  // Each drive's bring-up step or RPDO1, the master heartbeat; then flushes the socket.
  void send_commands(std::uint64_t now_us) noexcept;
  // When the last TPDO1 of any node arrived (0: none yet).
  [[nodiscard]] std::uint64_t last_feedback_us() const noexcept { return last_tpdo_us_; }
  [[nodiscard]] can::master::BusMaster& master() noexcept { return master_; }
  [[nodiscard]] const SocketCounters& socket_counters() const noexcept { return socket_.counters(); }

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
  class Sink final : public co::FrameSink {
   public:
    explicit Sink(SocketBus& bus) noexcept : bus_{bus} {}
    bool send(const co::Frame& f) noexcept override;

   private:
    SocketBus& bus_;
  };
  void handle(const co::Frame& f, std::uint64_t kernel_us, std::uint64_t now_us) noexcept;

  Socket& socket_;
  can::master::BusMaster& master_;
  const hal::MonotonicClock& clock_;
  co::CandumpLog* log_;
  Sink sink_;
  ErrorEvent last_error_{};
  std::uint64_t last_tpdo_us_ = 0;
};

// Wall-clock microseconds (CLOCK_REALTIME), the time base of candump logs.
std::uint64_t realtime_us() noexcept;
// When a frame was received, on `clock`: the clock now less the frame's age, the kernel's receive
// stamp (SO_TIMESTAMP, wall clock) against the wall clock now; the clock now where the kernel gave
// no stamp. Frames drained together keep their own times (a clock read per frame).
std::uint64_t receive_time(const hal::MonotonicClock& clock, std::uint64_t kernel_us) noexcept;

}  // namespace can::socketcan
