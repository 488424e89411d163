#pragma once
// candump log format: `(1700000000.123456) vcan0 123#DEADBEEF` (classic), `123##1DEAD` (FD, flags
// nibble after ##), `123#R` (remote), 8 hex digits for extended ids. canplayer replays such logs.
#include <cstdint>
#include <cstdio>

#include "can/protocol/frame.hpp"

namespace can::co {

// Writes one line (with '\n') into buf; returns the length, or 0 when buf is too small.
std::size_t format_candump(const Frame& f, std::uint64_t stamp_us, const char* ifname, char* buf,
                           std::size_t size) noexcept;

// Parses one candump line; returns false on malformed input (never crashes on garbage).
bool parse_candump(const char* line, Frame& out, std::uint64_t& stamp_us) noexcept;

// Appends candump lines to a FILE* (not owned). Disabled when the file is null.
class CandumpLog {
 public:
  CandumpLog(std::FILE* file, const char* ifname) noexcept : file_{file}, ifname_{ifname} {}
  void log(const Frame& f, std::uint64_t stamp_us) noexcept;

 private:
  std::FILE* file_;
  const char* ifname_;
};

}  // namespace can::co
