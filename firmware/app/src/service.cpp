// systemd notification, watchdog schedule, journal detection and the CAN interface check
// (firmware/app/service.hpp, docs/deploy.md).
#include "firmware/app/service.hpp"

#include <net/if.h>
#include <net/if_arp.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace firmware::app {

namespace {

bool parse_u64(const char* s, std::uint64_t& out) noexcept {
  if (s == nullptr || *s < '0' || *s > '9') return false;
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0') return false;
  out = v;
  return true;
}

}  // namespace

Notifier::~Notifier() {
  if (fd_ >= 0) ::close(fd_);
}

bool Notifier::open(const char* address) noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  error_[0] = '\0';
  if (address == nullptr || address[0] == '\0') return true;  // not under a service manager
  sockaddr_un sa{};
  sa.sun_family = AF_UNIX;
  const std::size_t n = std::strlen(address);
  if (address[0] != '/' && address[0] != '@') {
    std::snprintf(error_, sizeof error_, "NOTIFY_SOCKET '%s': neither a path nor '@' (abstract)", address);
    return false;
  }
  if (n >= sizeof sa.sun_path) {
    std::snprintf(error_, sizeof error_, "NOTIFY_SOCKET: address longer than %zu bytes", sizeof sa.sun_path - 1);
    return false;
  }
  std::memcpy(sa.sun_path, address, n);
  if (address[0] == '@') sa.sun_path[0] = '\0';  // abstract namespace: no terminating NUL counted
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + n + (address[0] == '@' ? 0 : 1));
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) {
    char why[96];
    std::snprintf(error_, sizeof error_, "NOTIFY_SOCKET: socket: %s", strerror_r(errno, why, sizeof why));
    return false;
  }
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&sa), len) != 0) {  // NOLINT(cppcoreguidelines-pro-type-reinterpret-cast): the sockets API
    char why[96];
    std::snprintf(error_, sizeof error_, "NOTIFY_SOCKET %s: connect: %s", address, strerror_r(errno, why, sizeof why));
    ::close(fd);
    return false;
  }
  fd_ = fd;
  return true;
}

bool Notifier::send(const char* message, std::size_t length) noexcept {
  if (fd_ < 0) return false;
  const ssize_t r = ::send(fd_, message, length, MSG_NOSIGNAL | MSG_DONTWAIT);
  if (r != static_cast<ssize_t>(length)) {
    failed_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  sent_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

std::uint64_t watchdog_interval_us(const char* watchdog_usec, const char* watchdog_pid, long pid) noexcept {
  std::uint64_t usec = 0;
  if (!parse_u64(watchdog_usec, usec) || usec == 0) return 0;
  if (watchdog_pid != nullptr && watchdog_pid[0] != '\0') {
    std::uint64_t p = 0;
    if (!parse_u64(watchdog_pid, p) || pid < 0 || p != static_cast<std::uint64_t>(pid)) return 0;
  }
  return usec;
}

bool journal_stream(const char* journal_stream, int fd) noexcept {
  if (journal_stream == nullptr) return false;
  std::uint64_t dev = 0;
  std::uint64_t ino = 0;
  const char* colon = std::strchr(journal_stream, ':');
  if (colon == nullptr || colon == journal_stream) return false;
  char dev_text[24];
  const auto dev_len = static_cast<std::size_t>(colon - journal_stream);
  if (dev_len >= sizeof dev_text) return false;
  std::memcpy(dev_text, journal_stream, dev_len);
  dev_text[dev_len] = '\0';
  if (!parse_u64(dev_text, dev) || !parse_u64(colon + 1, ino)) return false;
  struct stat st {};
  if (::fstat(fd, &st) != 0) return false;
  return static_cast<std::uint64_t>(st.st_dev) == dev && static_cast<std::uint64_t>(st.st_ino) == ino;
}

namespace {

bool can_interface_ok(const char* ifname, char* why, std::size_t why_size) noexcept {
  if (ifname == nullptr || ifname[0] == '\0' || std::strlen(ifname) >= IFNAMSIZ) {
    std::snprintf(why, why_size, "'%s': not a valid interface name (1-%d characters)", ifname != nullptr ? ifname : "",
                  IFNAMSIZ - 1);
    return false;
  }
  if (::if_nametoindex(ifname) == 0) {
    std::snprintf(why, why_size,
                  "CAN interface %s does not exist (is the adapter connected and its driver loaded? `ip link show "
                  "%s`; docs/deploy.md)",
                  ifname, ifname);
    return false;
  }
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return true;  // cannot ask: the CAN socket's own errors will say more
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, IFNAMSIZ, "%s", ifname);
  bool ok = true;
  if (::ioctl(fd, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    std::snprintf(why, why_size, "interface %s is not a CAN interface (link type %u)", ifname,
                  static_cast<unsigned>(ifr.ifr_hwaddr.sa_family));
    ok = false;
  } else if (::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) == 0) {
    std::snprintf(why, why_size,
                  "CAN interface %s is down (`systemctl start ivpf-can@%s` or `ip link set %s up type can bitrate "
                  "1000000 restart-ms 100`)",
                  ifname, ifname, ifname);
    ok = false;
  }
  ::close(fd);
  return ok;
}

}  // namespace

hal::Result<> check_can_interface(const char* ifname) {
  char why[256] = "";
  if (!can_interface_ok(ifname, why, sizeof why)) return hal::Error{"", "", why};
  return {};
}

}  // namespace firmware::app
