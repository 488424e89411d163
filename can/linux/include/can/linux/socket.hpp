#pragma once
// can::socketcan::Socket: RAII over a SocketCAN CAN_RAW socket. Filters, error frames as events, a non-blocking
// send that parks frames refused with ENOBUFS/EAGAIN in a fixed queue (retried on the next send or
// flush, counted), recvmsg with the kernel's receive timestamp (SO_TIMESTAMP) and drop count
// (SO_RXQ_OVFL), optional CAN FD. Opening never throws or aborts: failure leaves the socket closed
// with a human-readable reason in error().
//
// The folder is can/linux, its namespace can::socketcan: `linux` is a macro (defined to 1) in the
// GNU modes of GCC and Clang (-std=gnu++20, CMake's default), so a namespace can::linux would not
// survive the preprocessor.
#include <array>
#include <cstdint>

#include "can/protocol/frame.hpp"
#include "hal/base/result.hpp"

namespace can::master {
class BusMaster;
}  // namespace can::master

namespace can::socketcan {

struct CanFilter {
  std::uint32_t id;
  std::uint32_t mask;  // CAN_SFF_MASK (0x7FF) for an exact standard id
};

struct SocketOptions {
  static constexpr int kMaxFilters = 16;
  std::array<CanFilter, kMaxFilters> filters{};
  int filter_count = -1;        // -1: receive everything; 0: receive nothing
  bool error_frames = true;     // bus-off, controller problems, ACK and bus errors as events
  bool fd = false;              // CAN FD frames (the interface needs mtu 72)
  bool receive_own = false;     // CAN_RAW_RECV_OWN_MSGS
};

enum class SendResult : std::uint8_t { kSent, kQueued, kDropped, kError };
enum class RecvResult : std::uint8_t { kFrame, kTimeout, kError };

// What a SocketCAN error frame reports (linux/can/error.h classes, decoded without a kernel).
struct ErrorEvent {
  bool bus_off = false;
  bool controller = false;      // data[1]: rx/tx overflow, warning, passive
  bool controller_passive = false;
  bool controller_active = false;  // CAN_ERR_CRTL_ACTIVE: back to error active
  bool ack = false;
  bool bus_error = false;
  bool protocol = false;
  bool lost_arbitration = false;
  bool restarted = false;
  bool tx_timeout = false;
};
ErrorEvent decode_error_frame(const co::Frame& f) noexcept;
// Hands an error frame's conditions to the master (bus-off, passive, active, restarted).
void apply_error_event(const ErrorEvent& e, can::master::BusMaster& master, std::uint64_t now_us) noexcept;

struct SocketCounters {
  std::uint64_t sent = 0;
  std::uint64_t received = 0;
  std::uint64_t retries = 0;        // frames refused with ENOBUFS/EAGAIN and queued
  std::uint64_t dropped_tx = 0;     // refused while the retry queue was full
  std::uint64_t error_frames = 0;
  std::uint64_t bus_off = 0;
  std::uint32_t kernel_drops = 0;   // SO_RXQ_OVFL: frames the kernel dropped for this socket
  std::uint64_t bad_frames = 0;     // reads of unexpected size
};

class Socket {
 public:
  static constexpr int kRetryQueue = 32;

  Socket() noexcept = default;
  ~Socket();
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  Socket(Socket&& o) noexcept;
  Socket& operator=(Socket&& o) noexcept;

  // Opens and binds to `ifname` (start-up: an error allocates). The error names the interface,
  // the step that failed (the field: "interface lookup (SIOCGIFINDEX)") and why, with a hint
  // where the kernel or the interface is missing.
  hal::Result<> open(const char* ifname, const SocketOptions& opts = {});
  // Takes over an open datagram fd that carries struct can_frame records (a test's socketpair end),
  // with SO_TIMESTAMP as open() sets it. The socket closes it.
  hal::Result<> adopt(int fd);
  void close() noexcept;
  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  [[nodiscard]] int fd() const noexcept { return fd_; }
  [[nodiscard]] const char* ifname() const noexcept { return ifname_.data(); }

  // Non-blocking send; frames the kernel refuses for lack of buffer space are queued in order.
  SendResult send(const co::Frame& f) noexcept;
  // Retries queued frames; returns how many are still queued.
  int flush() noexcept;
  [[nodiscard]] int queued() const noexcept { return queued_; }

  // Waits up to timeout_ms (0: poll, -1: forever) for one frame. stamp_us: kernel receive time
  // (CLOCK_REALTIME, SO_TIMESTAMP). Error frames come back with Frame::kError set.
  RecvResult receive(co::Frame& out, std::uint64_t& stamp_us, int timeout_ms) noexcept;

  [[nodiscard]] const SocketCounters& counters() const noexcept { return counters_; }

 private:
  hal::Error fail(const char* step, int err);  // closes the socket
  int raw_send(const co::Frame& f) noexcept;  // 0 ok, else errno

  int fd_ = -1;
  bool fd_mode_ = false;
  std::array<char, 16> ifname_{};
  std::array<co::Frame, kRetryQueue> queue_{};
  int queue_head_ = 0;
  int queued_ = 0;
  SocketCounters counters_{};
};

}  // namespace can::socketcan
