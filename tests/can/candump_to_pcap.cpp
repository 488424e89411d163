// candump_to_pcap IN.log OUT.pcap: a candump log as a pcap file with link type
// LINKTYPE_CAN_SOCKETCAN (227), so that an independent decoder (tshark's CANopen dissector) can
// read the golden traces. Frames keep their order; each gets its own microsecond (golden traces
// carry normalised zero timestamps). Exit 0, or 1 on a line candump would not have written.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include "can/protocol/candump.hpp"

namespace {
void le32(std::FILE* f, std::uint32_t v) {
  const unsigned char b[4] = {static_cast<unsigned char>(v), static_cast<unsigned char>(v >> 8),
                              static_cast<unsigned char>(v >> 16), static_cast<unsigned char>(v >> 24)};
  std::fwrite(b, 1, 4, f);
}
void le16(std::FILE* f, std::uint16_t v) {
  const unsigned char b[2] = {static_cast<unsigned char>(v), static_cast<unsigned char>(v >> 8)};
  std::fwrite(b, 1, 2, f);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: candump_to_pcap IN.log OUT.pcap\n");
    return 2;
  }
  std::ifstream in(argv[1]);
  std::FILE* out = std::fopen(argv[2], "wb");
  if (!in || out == nullptr) {
    std::fprintf(stderr, "candump_to_pcap: cannot open %s or %s\n", argv[1], argv[2]);
    return 2;
  }
  // pcap global header: magic, version 2.4, zone 0, sigfigs 0, snaplen, link type 227.
  le32(out, 0xA1B2C3D4U);
  le16(out, 2);
  le16(out, 4);
  le32(out, 0);
  le32(out, 0);
  le32(out, 65535);
  le32(out, 227);
  std::string line;
  int n = 0, lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    can::co::Frame f;
    std::uint64_t stamp = 0;
    if (!can::co::parse_candump(line.c_str(), f, stamp)) {
      std::fprintf(stderr, "candump_to_pcap: %s:%d: not a candump line\n", argv[1], lineno);
      std::fclose(out);
      return 1;
    }
    stamp += static_cast<std::uint64_t>(n);
    const std::uint32_t len = 8U + (f.is_fd() ? 64U : 8U);
    le32(out, static_cast<std::uint32_t>(stamp / 1000000U));
    le32(out, static_cast<std::uint32_t>(stamp % 1000000U));
    le32(out, len);
    le32(out, len);
    // struct can_frame with can_id in network byte order (LINKTYPE_CAN_SOCKETCAN).
    std::uint32_t id = f.id;
    if (f.is_extended()) id |= 0x80000000U;
    if (f.is_rtr()) id |= 0x40000000U;
    if (f.is_error()) id |= 0x20000000U;
    const unsigned char idb[4] = {static_cast<unsigned char>(id >> 24), static_cast<unsigned char>(id >> 16),
                                  static_cast<unsigned char>(id >> 8), static_cast<unsigned char>(id)};
    std::fwrite(idb, 1, 4, out);
    const unsigned char hdr[4] = {f.len, static_cast<unsigned char>(f.is_fd() && (f.flags & can::co::Frame::kBrs) != 0 ? 1 : 0), 0, 0};
    std::fwrite(hdr, 1, 4, out);
    std::fwrite(f.data.data(), 1, len - 8U, out);
    ++n;
  }
  std::fclose(out);
  std::printf("%d\n", n);
  return 0;
}
