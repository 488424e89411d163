#pragma once
// firmware::executive::CyclePort: the executive's view of the bus, the CiA 402 master's phases in
// the cycle's order, each at the time given (ivpf-fw's CanPort over can::socketcan::SocketBus; the
// simulator's SimPort over its plant). Every phase is noexcept and must not allocate; only the
// print_ methods, called outside the loop or once on entering running, may.
#include <cstdint>
#include <cstdio>

#include "firmware/cycle/control_cycle.hpp"

namespace firmware::executive {

class CyclePort {
 public:
  CyclePort() = default;
  CyclePort(const CyclePort&) = delete;
  CyclePort& operator=(const CyclePort&) = delete;
  CyclePort(CyclePort&&) = delete;
  CyclePort& operator=(CyclePort&&) = delete;
  virtual ~CyclePort() = default;
  virtual void start(std::uint64_t now_us) noexcept = 0;  // every drive's bring-up begins
  virtual void drain(std::uint64_t now_us) noexcept = 0;
  virtual bool send_sync(std::uint64_t now_us) noexcept = 0;  // true: SYNC sent (a drive runs)
  // Frames until every running drive answered the SYNC (true) or deadline_us (false).
  virtual bool collect(std::uint64_t deadline_us) noexcept = 0;
  [[nodiscard]] virtual std::uint64_t last_feedback_us() const noexcept = 0;
  virtual void send_commands(std::uint64_t now_us) noexcept = 0;
  [[nodiscard]] virtual cycle::BusHealth health() const noexcept = 0;
  // The first joint whose bring-up failed (no boot-up, an SDO abort, ...), or -1.
  [[nodiscard]] virtual int failed_bring_up() const noexcept = 0;
  // Leaving: zero velocity and quick stop to every drive, sent at once.
  virtual void leave(std::uint64_t now_us) noexcept = 0;
  // After a refused start: one line per drive that is not running, and why.
  virtual void print_start_failure(std::FILE* out) const = 0;
  // On exit: the bus's counters (frames, errors, per drive).
  virtual void print_counters(std::FILE* out) const = 0;
  // Once running: what start-up found and did beyond the plain bring-up (a drive's fault reset).
  virtual void print_start_report(std::FILE* /*out*/) const {}
};

}  // namespace firmware::executive
