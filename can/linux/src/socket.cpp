#include "can/linux/socket.hpp"

#include "can/master/master.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace can::socketcan {

ErrorEvent decode_error_frame(const co::Frame& f) noexcept {
  ErrorEvent e;
  if (!f.is_error()) {
    return e;
  }
  const std::uint32_t c = f.id;
  e.tx_timeout = (c & CAN_ERR_TX_TIMEOUT) != 0;
  e.lost_arbitration = (c & CAN_ERR_LOSTARB) != 0;
  e.controller = (c & CAN_ERR_CRTL) != 0;
  e.protocol = (c & CAN_ERR_PROT) != 0;
  e.ack = (c & CAN_ERR_ACK) != 0;
  e.bus_off = (c & CAN_ERR_BUSOFF) != 0;
  e.bus_error = (c & CAN_ERR_BUSERROR) != 0;
  e.restarted = (c & CAN_ERR_RESTARTED) != 0;
  if (e.controller && f.len >= 2) {
    e.controller_passive = (f.data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0;
    e.controller_active = (f.data[1] & CAN_ERR_CRTL_ACTIVE) != 0;
  }
  return e;
}

void apply_error_event(const ErrorEvent& e, can::master::BusMaster& master, std::uint64_t now_us) noexcept {
  if (e.bus_off) master.on_bus_event(can::master::BusEvent::kBusOff, now_us);
  if (e.controller_passive) master.on_bus_event(can::master::BusEvent::kErrorPassive, now_us);
  if (e.controller_active) master.on_bus_event(can::master::BusEvent::kErrorActive, now_us);
  if (e.restarted) master.on_bus_event(can::master::BusEvent::kRestarted, now_us);
}

Socket::~Socket() { close(); }

Socket::Socket(Socket&& o) noexcept { *this = static_cast<Socket&&>(o); }

Socket& Socket::operator=(Socket&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = o.fd_;
    fd_mode_ = o.fd_mode_;
    ifname_ = o.ifname_;
    queue_ = o.queue_;
    queue_head_ = o.queue_head_;
    queued_ = o.queued_;
    counters_ = o.counters_;
    o.fd_ = -1;
    o.queued_ = 0;
  }
  return *this;
}

void Socket::close() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  queued_ = 0;
  queue_head_ = 0;
}

hal::Error Socket::fail(const char* step, int err) {
  const char* hint = "";
  if (err == EAFNOSUPPORT) {
    hint = " (this kernel has no SocketCAN: load can and can-raw, or use the qemu vcan runner)";
  } else if (err == ENODEV) {
    hint = " (no such CAN interface: `ip link add dev vcan0 type vcan && ip link set vcan0 up`)";
  }
  char why[128];
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  return {ifname_.data(), step, std::string{err != 0 ? strerror_r(err, why, sizeof why) : "failed"} + hint};
}

hal::Result<> Socket::adopt(int fd) {
  close();
  std::snprintf(ifname_.data(), ifname_.size(), "fd %d", fd);
  fd_ = fd;
  const int on = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) {
    return fail("setsockopt(SO_TIMESTAMP)", errno);
  }
  return {};
}

hal::Result<> Socket::open(const char* ifname, const SocketOptions& opts) {
  close();
  ifname_[0] = '\0';
  if (ifname == nullptr || ifname[0] == '\0') return hal::Error{"", "interface name", "empty"};
  if (std::strlen(ifname) >= IFNAMSIZ) {
    return hal::Error{ifname, "interface name", "longer than " + std::to_string(IFNAMSIZ - 1) + " characters"};
  }
  if (opts.filter_count > SocketOptions::kMaxFilters) {
    return hal::Error{ifname, "filters",
                      std::to_string(opts.filter_count) + ": more than " + std::to_string(SocketOptions::kMaxFilters)};
  }
  std::snprintf(ifname_.data(), ifname_.size(), "%s", ifname);
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    return fail("socket(PF_CAN, SOCK_RAW, CAN_RAW)", errno);
  }
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, IFNAMSIZ, "%s", ifname);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
    return fail("interface lookup (SIOCGIFINDEX)", errno == ENODEV ? ENODEV : errno);
  }
  const int ifindex = ifr.ifr_ifindex;
  if (opts.filter_count >= 0) {
    can_filter f[SocketOptions::kMaxFilters];
    for (int i = 0; i < opts.filter_count; ++i) {
      f[i].can_id = opts.filters[static_cast<std::size_t>(i)].id;
      f[i].can_mask = opts.filters[static_cast<std::size_t>(i)].mask;
    }
    const auto bytes = static_cast<socklen_t>(sizeof(can_filter) * static_cast<std::size_t>(opts.filter_count));
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, opts.filter_count > 0 ? f : nullptr, bytes) < 0) {
      return fail("setsockopt(CAN_RAW_FILTER)", errno);
    }
  }
  if (opts.error_frames) {
    const can_err_mask_t mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_LOSTARB | CAN_ERR_CRTL | CAN_ERR_PROT |
                                CAN_ERR_ACK | CAN_ERR_BUSOFF | CAN_ERR_BUSERROR | CAN_ERR_RESTARTED;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) < 0) {
      return fail("setsockopt(CAN_RAW_ERR_FILTER)", errno);
    }
  }
  if (opts.receive_own) {
    const int on = 1;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof on) < 0) {
      return fail("setsockopt(CAN_RAW_RECV_OWN_MSGS)", errno);
    }
  }
  if (opts.fd) {
    if (::ioctl(fd_, SIOCGIFMTU, &ifr) < 0) {
      return fail("SIOCGIFMTU", errno);
    }
    if (ifr.ifr_mtu != CANFD_MTU) {
      close();
      return hal::Error{ifname, "mtu", "CAN FD requested but the interface mtu is not 72 (`ip link set vcan0 mtu 72`)"};
    }
    const int on = 1;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) {
      return fail("setsockopt(CAN_RAW_FD_FRAMES)", errno);
    }
    fd_mode_ = true;
  }
  const int on = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) {
    return fail("setsockopt(SO_TIMESTAMP)", errno);
  }
  if (::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) {
    return fail("setsockopt(SO_RXQ_OVFL)", errno);
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    return fail("bind", errno);
  }
  return {};
}

int Socket::raw_send(const co::Frame& f) noexcept {
  if (f.is_fd()) {
    if (!fd_mode_ || f.len > CANFD_MAX_DLEN) {
      return EINVAL;
    }
    canfd_frame cf{};
    cf.can_id = f.id | (f.is_extended() ? CAN_EFF_FLAG : 0U);
    cf.len = f.len;
    cf.flags = (f.flags & co::Frame::kBrs) != 0 ? CANFD_BRS : 0;
    std::memcpy(cf.data, f.data.data(), f.len);
    const ssize_t n = ::send(fd_, &cf, sizeof cf, MSG_DONTWAIT);
    return n == static_cast<ssize_t>(sizeof cf) ? 0 : (n < 0 ? errno : EIO);
  }
  if (f.len > CAN_MAX_DLEN) {
    return EINVAL;
  }
  can_frame cf{};
  cf.can_id = f.id | (f.is_extended() ? CAN_EFF_FLAG : 0U) | (f.is_rtr() ? CAN_RTR_FLAG : 0U);
  cf.len = f.len;
  std::memcpy(cf.data, f.data.data(), f.len);
  const ssize_t n = ::send(fd_, &cf, sizeof cf, MSG_DONTWAIT);
  return n == static_cast<ssize_t>(sizeof cf) ? 0 : (n < 0 ? errno : EIO);
}

int Socket::flush() noexcept {
  while (queued_ > 0 && fd_ >= 0) {
    const int err = raw_send(queue_[static_cast<std::size_t>(queue_head_)]);
    if (err == ENOBUFS || err == EAGAIN) {
      break;
    }
    if (err == 0) {
      ++counters_.sent;
    }
    queue_head_ = (queue_head_ + 1) % kRetryQueue;
    --queued_;
  }
  return queued_;
}

SendResult Socket::send(const co::Frame& f) noexcept {
  if (fd_ < 0) {
    return SendResult::kError;
  }
  int err = 0;
  if (flush() == 0) {
    err = raw_send(f);
    if (err == 0) {
      ++counters_.sent;
      return SendResult::kSent;
    }
    if (err != ENOBUFS && err != EAGAIN) {
      return SendResult::kError;
    }
  }
  if (queued_ >= kRetryQueue) {
    ++counters_.dropped_tx;
    return SendResult::kDropped;
  }
  queue_[static_cast<std::size_t>((queue_head_ + queued_) % kRetryQueue)] = f;
  ++queued_;
  ++counters_.retries;
  return SendResult::kQueued;
}

RecvResult Socket::receive(co::Frame& out, std::uint64_t& stamp_us, int timeout_ms) noexcept {
  if (fd_ < 0) {
    return RecvResult::kError;
  }
  if (timeout_ms != 0) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r == 0) {
      return RecvResult::kTimeout;
    }
    if (r < 0) {
      return errno == EINTR ? RecvResult::kTimeout : RecvResult::kError;
    }
  }
  canfd_frame cf{};
  iovec iov{&cf, sizeof cf};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(std::uint32_t))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n < 0) {
    return (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) ? RecvResult::kTimeout : RecvResult::kError;
  }
  stamp_us = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMP) {
      timeval tv{};
      std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
      stamp_us = static_cast<std::uint64_t>(tv.tv_sec) * 1000000U + static_cast<std::uint64_t>(tv.tv_usec);
    } else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
      std::memcpy(&counters_.kernel_drops, CMSG_DATA(c), sizeof counters_.kernel_drops);
    }
  }
  co::Frame f;
  if (n == static_cast<ssize_t>(CANFD_MTU)) {
    f.flags |= co::Frame::kFd;
    if ((cf.flags & CANFD_BRS) != 0) f.flags |= co::Frame::kBrs;
    f.len = cf.len > CANFD_MAX_DLEN ? CANFD_MAX_DLEN : cf.len;
  } else if (n == static_cast<ssize_t>(CAN_MTU)) {
    f.len = cf.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : cf.len;
  } else {
    ++counters_.bad_frames;
    return RecvResult::kTimeout;
  }
  if ((cf.can_id & CAN_ERR_FLAG) != 0) {
    f.flags |= co::Frame::kError;
    f.id = cf.can_id & CAN_ERR_MASK;
    ++counters_.error_frames;
    if ((f.id & CAN_ERR_BUSOFF) != 0) ++counters_.bus_off;
  } else if ((cf.can_id & CAN_EFF_FLAG) != 0) {
    f.flags |= co::Frame::kExtended;
    f.id = cf.can_id & CAN_EFF_MASK;
  } else {
    f.id = cf.can_id & CAN_SFF_MASK;
  }
  if ((cf.can_id & CAN_RTR_FLAG) != 0) f.flags |= co::Frame::kRtr;
  std::memcpy(f.data.data(), cf.data, f.len);
  out = f;
  ++counters_.received;
  return RecvResult::kFrame;
}

}  // namespace can::socketcan
