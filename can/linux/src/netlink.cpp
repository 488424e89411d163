#include "can/linux/netlink.hpp"

#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace can::socketcan {

namespace {

// One attribute: type and payload, read without casting the buffer (it need not be aligned).
struct Attr {
  std::uint16_t type = 0;
  const std::uint8_t* data = nullptr;
  std::size_t len = 0;
};

// The attributes of [p, p + len): calls f(attr) for each; false when one runs past the end.
template <typename F>
bool each_attr(const std::uint8_t* p, std::size_t len, F&& f) noexcept {
  std::size_t off = 0;
  while (off + sizeof(rtattr) <= len) {
    rtattr a{};
    std::memcpy(&a, p + off, sizeof a);
    if (a.rta_len < sizeof(rtattr) || off + a.rta_len > len) return false;
    f(Attr{static_cast<std::uint16_t>(a.rta_type & NLA_TYPE_MASK), p + off + RTA_LENGTH(0), a.rta_len - RTA_LENGTH(0)});
    off += RTA_ALIGN(a.rta_len);
  }
  return true;  // fewer bytes than an attribute header left: padding
}

bool parse_link(const std::uint8_t* msg, std::size_t len, LinkInfo& out, char* why, std::size_t why_size) noexcept {
  out = LinkInfo{};
  nlmsghdr h{};
  if (msg == nullptr || len < sizeof h) {
    std::snprintf(why, why_size, "netlink: short message (%zu bytes)", len);
    return false;
  }
  std::memcpy(&h, msg, sizeof h);
  if (h.nlmsg_len < sizeof h || h.nlmsg_len > len) {
    std::snprintf(why, why_size, "netlink: message length %u outside the %zu bytes received", h.nlmsg_len, len);
    return false;
  }
  if (h.nlmsg_type == NLMSG_ERROR) {
    nlmsgerr e{};
    if (h.nlmsg_len >= NLMSG_LENGTH(sizeof e)) std::memcpy(&e, msg + NLMSG_HDRLEN, sizeof e);
    char ebuf[128];
    std::snprintf(why, why_size, "netlink: RTM_GETLINK: %s", strerror_r(-e.error, ebuf, sizeof ebuf));
    return false;
  }
  if (h.nlmsg_type != RTM_NEWLINK) {
    std::snprintf(why, why_size, "netlink: message type %u, not RTM_NEWLINK", static_cast<unsigned>(h.nlmsg_type));
    return false;
  }
  const std::size_t attrs_at = NLMSG_HDRLEN + NLMSG_ALIGN(sizeof(ifinfomsg));
  if (h.nlmsg_len < attrs_at) {
    std::snprintf(why, why_size, "netlink: RTM_NEWLINK of %u bytes has no ifinfomsg", h.nlmsg_len);
    return false;
  }
  bool nested_ok = true;
  const bool ok = each_attr(msg + attrs_at, h.nlmsg_len - attrs_at, [&](const Attr& a) {
    if (a.type != IFLA_LINKINFO) return;
    nested_ok = nested_ok && each_attr(a.data, a.len, [&](const Attr& info) {
      if (info.type == IFLA_INFO_KIND) {
        const std::size_t n = info.len < sizeof out.kind - 1 ? info.len : sizeof out.kind - 1;
        std::memcpy(out.kind, info.data, n);
        out.kind[n] = '\0';
      } else if (info.type == IFLA_INFO_DATA) {
        nested_ok = nested_ok && each_attr(info.data, info.len, [&](const Attr& can) {
          if (can.type != IFLA_CAN_BITTIMING) return;
          if (can.len < sizeof(can_bittiming)) {
            nested_ok = false;
            return;
          }
          can_bittiming bt{};
          std::memcpy(&bt, can.data, sizeof bt);
          out.has_bittiming = true;
          out.bitrate = bt.bitrate;
          out.sample_point = bt.sample_point;
        });
      }
    });
  });
  if (!ok || !nested_ok) {
    std::snprintf(why, why_size, "netlink: RTM_NEWLINK with an attribute running past its end");
    return false;
  }
  return true;
}

bool ask_link(const char* ifname, LinkInfo& out, char* why, std::size_t why_size) noexcept {
  out = LinkInfo{};
  const std::size_t name_len = ifname != nullptr ? std::strlen(ifname) : 0;
  if (name_len == 0 || name_len >= 16) {
    std::snprintf(why, why_size, "'%s': not an interface name", ifname != nullptr ? ifname : "");
    return false;
  }
  const int fd = ::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (fd < 0) {
    char ebuf[128];
    std::snprintf(why, why_size, "socket(AF_NETLINK, NETLINK_ROUTE): %s", strerror_r(errno, ebuf, sizeof ebuf));
    return false;
  }
  struct Request {
    nlmsghdr h;
    ifinfomsg i;
    alignas(4) std::uint8_t attr[RTA_SPACE(16)];
  } req{};
  req.h.nlmsg_type = RTM_GETLINK;
  req.h.nlmsg_flags = NLM_F_REQUEST;
  req.h.nlmsg_seq = 1;
  req.i.ifi_family = AF_UNSPEC;
  rtattr a{};
  a.rta_type = IFLA_IFNAME;
  a.rta_len = static_cast<unsigned short>(RTA_LENGTH(name_len + 1));
  std::memcpy(req.attr, &a, sizeof a);
  std::memcpy(req.attr + RTA_LENGTH(0), ifname, name_len + 1);
  req.h.nlmsg_len = static_cast<std::uint32_t>(NLMSG_LENGTH(sizeof(ifinfomsg)) + RTA_SPACE(name_len + 1));
  bool ok = false;
  char ebuf[128];
  if (::send(fd, &req, req.h.nlmsg_len, 0) < 0) {
    std::snprintf(why, why_size, "netlink: send RTM_GETLINK %s: %s", ifname, strerror_r(errno, ebuf, sizeof ebuf));
  } else {
    static std::uint8_t buf[16384];  // start-up only
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, 1000);
    const ssize_t n = r > 0 ? ::recv(fd, buf, sizeof buf, 0) : -1;
    if (n < 0) {
      std::snprintf(why, why_size, "netlink: no answer to RTM_GETLINK %s: %s", ifname, r == 0 ? "timeout" : strerror_r(errno, ebuf, sizeof ebuf));
    } else {
      ok = parse_link(buf, static_cast<std::size_t>(n), out, why, why_size);
    }
  }
  ::close(fd);
  return ok;
}

}  // namespace

hal::Result<LinkInfo> parse_link_message(const std::uint8_t* msg, std::size_t len) {
  LinkInfo info;
  char why[160] = "";
  if (!parse_link(msg, len, info, why, sizeof why)) return hal::Error{"", "", why};
  return info;
}

hal::Result<LinkInfo> read_link(const char* ifname) {
  LinkInfo info;
  char why[256] = "";
  if (!ask_link(ifname, info, why, sizeof why)) return hal::Error{"", "", why};
  return info;
}

BitrateCheck check_bitrate(const char* ifname, const LinkInfo& link, std::uint32_t configured, char* msg,
                           std::size_t msg_size) noexcept {
  if (!link.has_bittiming) {
    std::snprintf(msg, msg_size, "%s (%s) has no bit timing: bit rate check skipped (configured %u bit/s)", ifname,
                  link.kind[0] != '\0' ? link.kind : "no link kind", configured);
    return BitrateCheck::kSkipped;
  }
  if (link.bitrate != configured) {
    std::snprintf(msg, msg_size, "CAN bitrate mismatch: %s runs at %u bit/s, the bus configuration says %u bit/s", ifname,
                  link.bitrate, configured);
    return BitrateCheck::kMismatch;
  }
  std::snprintf(msg, msg_size, "%s runs at %u bit/s (sample point %.1f %%) as configured", ifname, link.bitrate,
                static_cast<double>(link.sample_point) / 10.0);
  return BitrateCheck::kMatch;
}

}  // namespace can::socketcan
