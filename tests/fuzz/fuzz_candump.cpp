// The candump log parser (golden traces, canplayer logs) fed arbitrary text. A line that parses
// must format back to a line that parses to the same frame and time stamp.
#include <cstddef>
#include <cstdint>
#include <string>

#include "can/protocol/candump.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string line(reinterpret_cast<const char*>(data), size);  // NUL-terminated copy
  can::co::Frame f;
  std::uint64_t stamp = 0;
  if (!can::co::parse_candump(line.c_str(), f, stamp)) {
    return 0;
  }
  ivpf::fuzz::check(f.len <= 64 && (f.is_fd() || f.len <= 8), "parsed length in range");
  char buf[256];
  const std::size_t n = can::co::format_candump(f, stamp, "vcan0", buf, sizeof buf);
  ivpf::fuzz::check(n > 0 && n < sizeof buf, "formatted line fits");
  can::co::Frame again;
  std::uint64_t stamp_again = 0;
  ivpf::fuzz::check(can::co::parse_candump(buf, again, stamp_again), "formatted line parses");
  ivpf::fuzz::check(again == f && stamp_again == stamp, "candump round trip");
  return 0;
}
