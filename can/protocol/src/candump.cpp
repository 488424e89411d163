#include "can/protocol/candump.hpp"

#include <cctype>
#include <cstring>

namespace can::co {

namespace {
constexpr char kHex[] = "0123456789ABCDEF";
int hexval(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}
}  // namespace

std::size_t format_candump(const Frame& f, std::uint64_t stamp_us, const char* ifname, char* buf,
                           std::size_t size) noexcept {
  char id[16];
  if (f.is_extended() || f.is_error()) {
    std::snprintf(id, sizeof id, "%08X", static_cast<unsigned>(f.id & 0x1FFFFFFFU) | (f.is_error() ? 0x20000000U : 0U));
  } else {
    std::snprintf(id, sizeof id, "%03X", static_cast<unsigned>(f.id & 0x7FFU));
  }
  const int head = std::snprintf(buf, size, "(%010llu.%06llu) %s %s#",
                                 static_cast<unsigned long long>(stamp_us / 1000000U),
                                 static_cast<unsigned long long>(stamp_us % 1000000U), ifname, id);
  if (head < 0 || static_cast<std::size_t>(head) >= size) {
    return 0;
  }
  std::size_t n = static_cast<std::size_t>(head);
  auto put = [&](char c) {
    if (n + 1 < size) {
      buf[n++] = c;
      return true;
    }
    return false;
  };
  bool ok = true;
  if (f.is_fd()) {
    ok = put('#') && put(kHex[(f.flags & Frame::kBrs) != 0 ? 1 : 0]);
  }
  if (f.is_rtr()) {
    ok = ok && put('R');
  } else {
    const std::size_t len = f.len > 64 ? 64 : f.len;
    for (std::size_t i = 0; i < len && ok; ++i) {
      ok = put(kHex[f.data[i] >> 4]) && put(kHex[f.data[i] & 0x0F]);
    }
  }
  ok = ok && put('\n');
  if (!ok) {
    return 0;
  }
  buf[n] = '\0';
  return n;
}

bool parse_candump(const char* line, Frame& out, std::uint64_t& stamp_us) noexcept {
  if (line == nullptr || *line != '(') {
    return false;
  }
  const char* p = line + 1;
  std::uint64_t sec = 0;
  std::uint64_t usec = 0;
  int digits = 0;
  while (std::isdigit(static_cast<unsigned char>(*p)) != 0 && digits < 19) {
    sec = sec * 10 + static_cast<std::uint64_t>(*p++ - '0');
    ++digits;
  }
  if (digits == 0 || *p++ != '.') {
    return false;
  }
  digits = 0;
  while (std::isdigit(static_cast<unsigned char>(*p)) != 0) {
    if (digits >= 6) return false;
    usec = usec * 10 + static_cast<std::uint64_t>(*p++ - '0');
    ++digits;
  }
  if (digits != 6 || *p++ != ')' || *p++ != ' ') {
    return false;
  }
  while (*p != ' ' && *p != '\0') ++p;  // interface name
  if (*p++ != ' ') {
    return false;
  }
  Frame f;
  std::uint32_t id = 0;
  int idlen = 0;
  while (hexval(*p) >= 0 && idlen < 9) {
    id = (id << 4) | static_cast<std::uint32_t>(hexval(*p++));
    ++idlen;
  }
  if ((idlen != 3 && idlen != 8) || *p++ != '#') {
    return false;
  }
  if (idlen == 8) {
    if ((id & 0x20000000U) != 0) f.flags |= Frame::kError;
    else f.flags |= Frame::kExtended;
    id &= 0x1FFFFFFFU;
  } else if (id > 0x7FF) {
    return false;
  }
  f.id = id;
  std::size_t max = 8;
  if (*p == '#') {
    ++p;
    const int fl = hexval(*p++);
    if (fl < 0) return false;
    f.flags |= Frame::kFd;
    if ((fl & 1) != 0) f.flags |= Frame::kBrs;
    max = 64;
  }
  if (*p == 'R') {
    f.flags |= Frame::kRtr;
    ++p;
  } else {
    std::size_t n = 0;
    while (hexval(p[0]) >= 0) {
      if (hexval(p[1]) < 0 || n >= max) return false;
      f.data[n++] = static_cast<std::uint8_t>((hexval(p[0]) << 4) | hexval(p[1]));
      p += 2;
    }
    f.len = static_cast<std::uint8_t>(n);
  }
  if (*p != '\0' && *p != '\n' && *p != '\r' && *p != ' ') {
    return false;
  }
  out = f;
  stamp_us = sec * 1000000U + usec;
  return true;
}

void CandumpLog::log(const Frame& f, std::uint64_t stamp_us) noexcept {
  if (file_ == nullptr) {
    return;
  }
  char buf[256];
  const std::size_t n = format_candump(f, stamp_us, ifname_, buf, sizeof buf);
  if (n != 0) {
    std::fwrite(buf, 1, n, file_);
  }
}

}  // namespace can::co
