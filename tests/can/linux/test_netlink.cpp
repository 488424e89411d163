// The interface's bit rate over rtnetlink (can/netlink.hpp): the parser on canned RTM_NEWLINK
// messages as the kernel sends them for a real CAN controller, a vcan and a damaged answer, and
// the comparison with the configured rate. (This kernel has no CAN: no real interface to open.)
#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "can/linux/netlink.hpp"
#include "result_text.hpp"

#include <CppUTest/TestHarness.h>

namespace nl = can::socketcan;

namespace {
// An RTM_NEWLINK message built field by field, attributes appended with their 4-byte padding.
struct Message {
  std::vector<std::uint8_t> b;
  Message() {
    nlmsghdr h{};
    h.nlmsg_type = RTM_NEWLINK;
    put(&h, sizeof h);
    ifinfomsg i{};
    i.ifi_family = AF_UNSPEC;
    i.ifi_index = 7;
    put(&i, sizeof i);
  }
  void put(const void* p, std::size_t n) {
    const auto* c = static_cast<const std::uint8_t*>(p);
    b.insert(b.end(), c, c + n);
    while (b.size() % 4 != 0) b.push_back(0);
  }
  // Opens an attribute; close() writes its length.
  std::size_t open(std::uint16_t type) {
    const std::size_t at = b.size();
    rtattr a{};
    a.rta_type = type;
    put(&a, sizeof a);
    return at;
  }
  void close(std::size_t at, std::size_t unpadded_end) {
    rtattr a{};
    std::memcpy(&a, b.data() + at, sizeof a);
    a.rta_len = static_cast<unsigned short>(unpadded_end - at);
    std::memcpy(b.data() + at, &a, sizeof a);
  }
  void attr(std::uint16_t type, const void* p, std::size_t n) {
    const std::size_t at = open(type);
    const std::size_t start = b.size();
    put(p, n);
    close(at, start + n);
  }
  const std::uint8_t* finish() {
    nlmsghdr h{};
    std::memcpy(&h, b.data(), sizeof h);
    h.nlmsg_len = static_cast<std::uint32_t>(b.size());
    std::memcpy(b.data(), &h, sizeof h);
    return b.data();
  }
};

Message link_message(const char* kind, const can_bittiming* bt) {
  Message m;
  m.attr(IFLA_IFNAME, "can0", 5);
  const std::uint32_t mtu = 16;
  m.attr(IFLA_MTU, &mtu, sizeof mtu);
  const std::size_t info = m.open(IFLA_LINKINFO);
  m.attr(IFLA_INFO_KIND, kind, std::strlen(kind) + 1);
  if (bt != nullptr) {
    const std::size_t data = m.open(IFLA_INFO_DATA);
    const can_ctrlmode cm{0, 0};
    m.attr(IFLA_CAN_CTRLMODE, &cm, sizeof cm);
    m.attr(IFLA_CAN_BITTIMING, bt, sizeof *bt);
    const std::uint32_t restart_ms = 100;
    m.attr(IFLA_CAN_RESTART_MS, &restart_ms, sizeof restart_ms);
    m.close(data, m.b.size());
  }
  m.close(info, m.b.size());
  const std::uint8_t flags = 1;
  m.attr(IFLA_CARRIER, &flags, sizeof flags);
  return m;
}
}  // namespace

TEST_GROUP(Netlink){};

TEST(Netlink, GivenACanLinkWithBitTimingThenTheBitrateAndSamplePointAreRead) {
  can_bittiming bt{};
  bt.bitrate = 500000;
  bt.sample_point = 875;
  bt.tq = 125;
  bt.prop_seg = 6;
  bt.phase_seg1 = 7;
  bt.phase_seg2 = 2;
  bt.sjw = 1;
  bt.brp = 10;
  Message m = link_message("can", &bt);
  const std::uint8_t* p = m.finish();
  nl::LinkInfo info;
  std::string why;
  CHECK_TEXT(assign(nl::parse_link_message(p, m.b.size()), info, why), why.c_str());
  STRCMP_EQUAL("can", info.kind);
  CHECK_TRUE(info.has_bittiming);
  CHECK_EQUAL(500000U, info.bitrate);
  CHECK_EQUAL(875U, info.sample_point);
  char msg[200];
  CHECK_TRUE(nl::check_bitrate("can0", info, 500000, msg, sizeof msg) == nl::BitrateCheck::kMatch);
  STRCMP_EQUAL("can0 runs at 500000 bit/s (sample point 87.5 %) as configured", msg);
  CHECK_TRUE(nl::check_bitrate("can0", info, 1000000, msg, sizeof msg) == nl::BitrateCheck::kMismatch);
  STRCMP_EQUAL("CAN bitrate mismatch: can0 runs at 500000 bit/s, the bus configuration says 1000000 bit/s", msg);
}

TEST(Netlink, GivenAVcanLinkThenThereIsNoBitTimingAndTheCheckIsSkipped) {
  Message m = link_message("vcan", nullptr);
  const std::uint8_t* p = m.finish();
  nl::LinkInfo info;
  info.bitrate = 99;  // replaced by the parser's answer
  std::string why;
  CHECK_TEXT(assign(nl::parse_link_message(p, m.b.size()), info, why), why.c_str());
  STRCMP_EQUAL("vcan", info.kind);
  CHECK_FALSE(info.has_bittiming);
  CHECK_EQUAL(0U, info.bitrate);
  char msg[200];
  CHECK_TRUE(nl::check_bitrate("vcan0", info, 1000000, msg, sizeof msg) == nl::BitrateCheck::kSkipped);
  STRCMP_EQUAL("vcan0 (vcan) has no bit timing: bit rate check skipped (configured 1000000 bit/s)", msg);
}

TEST(Netlink, GivenDamagedOrErrorAnswersThenTheParserRefusesThem) {
  can_bittiming bt{};
  bt.bitrate = 1000000;
  Message m = link_message("can", &bt);
  m.finish();
  nl::LinkInfo info;
  std::string why;
  // Cut inside the bit timing: the nested attributes run past the message.
  std::vector<std::uint8_t> cut(m.b.begin(), m.b.end() - 20);
  nlmsghdr h{};
  std::memcpy(&h, cut.data(), sizeof h);
  h.nlmsg_len = static_cast<std::uint32_t>(cut.size());
  std::memcpy(cut.data(), &h, sizeof h);
  CHECK_FALSE(assign(nl::parse_link_message(cut.data(), cut.size()), info, why));
  STRCMP_EQUAL("netlink: RTM_NEWLINK with an attribute running past its end", why.c_str());
  // A header claiming more than was received.
  CHECK_FALSE(assign(nl::parse_link_message(m.b.data(), m.b.size() - 4), info, why));
  CHECK(why.find("outside the") != std::string::npos);
  // The kernel's answer for an unknown interface: NLMSG_ERROR with -ENODEV.
  std::vector<std::uint8_t> e(NLMSG_LENGTH(sizeof(nlmsgerr)), 0);
  nlmsghdr eh{};
  eh.nlmsg_len = static_cast<std::uint32_t>(e.size());
  eh.nlmsg_type = NLMSG_ERROR;
  std::memcpy(e.data(), &eh, sizeof eh);
  nlmsgerr err{};
  err.error = -ENODEV;
  std::memcpy(e.data() + NLMSG_HDRLEN, &err, sizeof err);
  CHECK_FALSE(assign(nl::parse_link_message(e.data(), e.size()), info, why));
  STRCMP_EQUAL("netlink: RTM_GETLINK: No such device", why.c_str());
}

TEST(Netlink, GivenTheLoopbackThenTheKernelAnswersWithNoCanBitTiming) {
  nl::LinkInfo info;
  std::string why;
  CHECK_TEXT(assign(nl::read_link("lo"), info, why), why.c_str());
  CHECK_FALSE(info.has_bittiming);
  CHECK_FALSE(assign(nl::read_link("no-such-if0"), info, why));
  STRCMP_EQUAL("netlink: RTM_GETLINK: No such device", why.c_str());
}
