#pragma once
// What the executive tells the service manager, and when it pings its watchdog. ServiceLink is
// the sink of the one-line messages (READY=1, STATUS=..., STOPPING=1, WATCHDOG=1): ivpf-fw's is
// systemd's notification socket (firmware::app::Notifier), a NullServiceLink drops them (tests,
// the simulator). WatchdogSchedule says when a ping is due ($WATCHDOG_USEC / 2, as
// sd_watchdog_enabled(3) recommends), as a pure function of the time passed in. No heap, no
// exceptions; send() must not block.
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace firmware::executive {

class ServiceLink {
 public:
  ServiceLink() noexcept = default;
  ServiceLink(const ServiceLink&) = delete;
  ServiceLink& operator=(const ServiceLink&) = delete;
  ServiceLink(ServiceLink&&) = delete;
  ServiceLink& operator=(ServiceLink&&) = delete;
  virtual ~ServiceLink() = default;
  // One message ("KEY=VALUE" lines); true when it went out.
  virtual bool send(const char* message, std::size_t length) noexcept = 0;
  bool send(const char* message) noexcept { return send(message, std::strlen(message)); }
};

// Not under a service manager: every message is dropped.
class NullServiceLink final : public ServiceLink {
 public:
  bool send(const char* /*message*/, std::size_t /*length*/) noexcept override { return false; }
};

// Pings at half the interval. due() is called every cycle with the cycle's time; it returns true
// when a WATCHDOG=1 should be sent now and then counts it as sent. Interval 0: never.
class WatchdogSchedule {
 public:
  explicit WatchdogSchedule(std::uint64_t interval_us) noexcept : every_us_{interval_us / 2} {}
  [[nodiscard]] bool enabled() const noexcept { return every_us_ > 0; }
  [[nodiscard]] std::uint64_t every_us() const noexcept { return every_us_; }
  bool due(std::uint64_t now_us) noexcept {
    if (every_us_ == 0) return false;
    if (last_us_ != 0 && now_us - last_us_ < every_us_) return false;
    last_us_ = now_us != 0 ? now_us : 1;
    return true;
  }

 private:
  std::uint64_t every_us_;
  std::uint64_t last_us_ = 0;
};

}  // namespace firmware::executive
