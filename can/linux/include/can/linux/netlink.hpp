#pragma once
// The bit rate a CAN interface runs at, from the kernel over rtnetlink: RTM_GETLINK,
// whose answer carries IFLA_LINKINFO { IFLA_INFO_KIND "can" | "vcan" ..., IFLA_INFO_DATA
// { IFLA_CAN_BITTIMING (struct can_bittiming) } } (linux/can/netlink.h). vcan has no bit timing.
// Start-up only; the parser is pure so that it can be tested on canned bytes.
#include <cstddef>
#include <cstdint>

#include "hal/base/result.hpp"

namespace can::socketcan {

struct LinkInfo {
  char kind[16] = {};         // IFLA_INFO_KIND ("can", "vcan", ...; empty when the link has none)
  bool has_bittiming = false;  // IFLA_CAN_BITTIMING present (a real CAN controller)
  std::uint32_t bitrate = 0;   // bit/s
  std::uint32_t sample_point = 0;  // tenths of a percent (875 = 87.5 %)
};

// Parses one RTM_NEWLINK message (nlmsghdr first). An error for a message that is not
// RTM_NEWLINK, is an NLMSG_ERROR (its errno in the text), or whose lengths run past `len`.
hal::Result<LinkInfo> parse_link_message(const std::uint8_t* msg, std::size_t len);

// Asks the kernel about `ifname` (NETLINK_ROUTE socket, RTM_GETLINK by name).
hal::Result<LinkInfo> read_link(const char* ifname);

enum class BitrateCheck : std::uint8_t {
  kMatch,      // the interface runs at the configured rate
  kSkipped,    // no bit timing (vcan, or not a CAN controller): nothing to compare
  kMismatch,   // "CAN bitrate mismatch"
};
// Compares `link` with the configured bit rate: a three-way answer, not an error report (a
// mismatch is the caller's error to raise); `msg` says what was found in every case, e.g.
// "CAN bitrate mismatch: can0 runs at 500000 bit/s, the bus configuration says 1000000 bit/s".
BitrateCheck check_bitrate(const char* ifname, const LinkInfo& link, std::uint32_t configured, char* msg,
                           std::size_t msg_size) noexcept;

}  // namespace can::socketcan
