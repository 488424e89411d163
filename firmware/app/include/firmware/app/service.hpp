#pragma once
// What ivpf-fw needs from the service manager and the operating system when it runs as a systemd
// service (docs/deploy.md):
//
// * Notifier: systemd's notification protocol (sd_notify(3)), written here rather than linked
//   from libsystemd: one AF_UNIX datagram per message, "KEY=VALUE" lines, to the socket named by
//   $NOTIFY_SOCKET (a path, or '@' for the abstract namespace). The socket is opened and
//   connected at start-up; send() is then one non-blocking send(2) of a caller's buffer, no
//   allocation, so the cyclic executive can ping the watchdog (the executive's ServiceLink).
// * watchdog_interval_us: the interval systemd asks for (executive::WatchdogSchedule pings at half).
// * journal_stream: whether stderr is connected to journald ($JOURNAL_STREAM), so that lines can
//   carry a "<N>" syslog priority prefix, which journald reads and a terminal should not see.
// * check_can_interface: a clear start-up error when the CAN interface is missing, down or not CAN.
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "firmware/executive/service_link.hpp"
#include "hal/base/result.hpp"

namespace firmware::app {

class Notifier final : public executive::ServiceLink {
 public:
  Notifier() noexcept = default;
  Notifier(const Notifier&) = delete;
  Notifier& operator=(const Notifier&) = delete;
  Notifier(Notifier&&) = delete;
  Notifier& operator=(Notifier&&) = delete;
  ~Notifier() override;

  // Opens a datagram socket connected to `address` (a path, or "@name" for the abstract
  // namespace). nullptr or "" leaves the notifier disabled and is not an error (not under
  // systemd). Returns false with error() set when the address is invalid or cannot be reached.
  bool open(const char* address) noexcept;
  // Sends one message, e.g. "READY=1" or "STATUS=running\nREADY=1". Non-blocking: a full socket
  // buffer loses the message (counted). Returns true when sent; false when disabled or failed.
  using executive::ServiceLink::send;
  bool send(const char* message, std::size_t length) noexcept override;

  [[nodiscard]] bool enabled() const noexcept { return fd_ >= 0; }
  [[nodiscard]] const char* error() const noexcept { return error_; }
  [[nodiscard]] std::uint64_t sent() const noexcept { return sent_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t failed() const noexcept { return failed_.load(std::memory_order_relaxed); }

 private:
  // The cycle thread (WATCHDOG=1, READY=1) and the telemetry thread (STATUS=) share one socket.
  int fd_ = -1;
  std::atomic<std::uint64_t> sent_{0};
  std::atomic<std::uint64_t> failed_{0};
  char error_[160] = "";
};

// The watchdog interval systemd asks for: $WATCHDOG_USEC (microseconds, > 0), only when
// $WATCHDOG_PID is unset or equals `pid`. 0: no watchdog.
std::uint64_t watchdog_interval_us(const char* watchdog_usec, const char* watchdog_pid, long pid) noexcept;

// True when `journal_stream` ("DEVICE:INODE", as systemd sets $JOURNAL_STREAM) names the stream
// open on `fd` (systemd.exec(5): the test that stderr still goes to the journal).
bool journal_stream(const char* journal_stream, int fd) noexcept;

// Checks, before the socket is opened, that `ifname` exists, is a CAN interface and is up; the
// error's reason is one line that names the interface. A name that does not exist is the usual
// case on a machine whose CAN adapter is unplugged or not configured.
hal::Result<> check_can_interface(const char* ifname);

}  // namespace firmware::app
