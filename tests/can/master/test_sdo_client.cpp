// can::master::SdoClient (CiA 301, segmented and expedited) against a can::device slave's SDO
// server and against scripted misbehaving servers. Time is an argument: the timeout is tested
// without sleeping.
#include <cstring>
#include <string>
#include <vector>

#include "can/master/sdo_client.hpp"
#include "device_rig.hpp"
#include "trace.hpp"

#include <CppUTest/TestHarness.h>

using can::co::Frame;
using can::master::SdoClient;
namespace co = can::co;
using co::SdoFrame;
using co::SdoFrameKind;

namespace {
struct Rec final : can::co::FrameSink {
  std::vector<Frame> frames;
  bool send(const Frame& f) noexcept override {
    frames.push_back(f);
    return true;
  }
};

struct Pair {
  cantest::TestDrive drive{1};
  SdoClient client;
  Rec to_drive, to_client;
  std::uint64_t t = 1000;
  int frames = 0;
  cantest::Trace trace;
  Pair() {
    drive.power_on(0, to_client);
    to_client.frames.clear();
  }
  // Runs the exchange until the client is no longer busy (or 50 rounds).
  void run() {
    for (int i = 0; i < 50 && client.state() == SdoClient::State::kBusy; ++i) {
      client.process(t, to_drive);
      for (const Frame& f : to_drive.frames) {
        ++frames;
        trace.add(f);
        drive.on_frame(f, t, to_client);
      }
      to_drive.frames.clear();
      for (const Frame& f : to_client.frames) {
        ++frames;
        trace.add(f);
        client.on_frame(f, t);
      }
      to_client.frames.clear();
      t += 1000;
    }
    client.process(t, to_drive);  // a pending abort goes out
  }
};
}  // namespace

TEST_GROUP(SdoClient){
  Pair p;
};

TEST(SdoClient, GivenDeviceNameThenSegmentedUploadOfFourSegments) {
  CHECK_TRUE(p.client.upload(1, 0x1008, 0, p.t));
  p.run();
  CHECK_TRUE(p.client.state() == SdoClient::State::kDone);
  CHECK_FALSE(p.client.expedited());
  CHECK_EQUAL(4, p.client.segments());  // 27 bytes: 7 + 7 + 7 + 6
  STRCMP_EQUAL(cantest::kDeviceName,
               std::string(reinterpret_cast<const char*>(p.client.data()), p.client.size()).c_str());
  CHECK_EQUAL(10, p.frames);  // initiate + response, 4 x (request + segment)
}

TEST(SdoClient, GivenLabelThenSegmentedDownloadAndReadBack) {
  const char* text = "J2N6S200 shoulder lift";  // 22 bytes: 4 segments
  CHECK_TRUE(p.client.download(1, 0x2000, 0, reinterpret_cast<const std::uint8_t*>(text), std::strlen(text), p.t));
  p.run();
  CHECK_TRUE(p.client.state() == SdoClient::State::kDone);
  CHECK_EQUAL(4, p.client.segments());
  STRCMP_EQUAL(text, p.drive.label());
  CHECK_TRUE(p.client.upload(1, 0x2000, 0, p.t));
  p.run();
  STRCMP_EQUAL(text, std::string(reinterpret_cast<const char*>(p.client.data()), p.client.size()).c_str());
}

TEST(SdoClient, GivenFourBytesOrLessThenExpeditedBothWays) {
  const std::uint8_t wrist[] = {'w', 'r', 'i'};
  CHECK_TRUE(p.client.download(1, 0x2000, 0, wrist, 3, p.t));
  p.run();
  CHECK_TRUE(p.client.expedited());
  CHECK_EQUAL(0, p.client.segments());
  STRCMP_EQUAL("wri", p.drive.label());
  CHECK_TRUE(p.client.upload(1, 0x1000, 0, p.t));
  p.run();
  CHECK_TRUE(p.client.expedited());
  CHECK_EQUAL(4U, p.client.size());
  CHECK_EQUAL(0x92, p.client.data()[0]);
  CHECK_EQUAL(0x01, p.client.data()[1]);
}

TEST(SdoClient, GivenTooLongOrReadOnlyThenServersAbortCodeWithItsMeaning) {
  std::uint8_t big[40];
  std::memset(big, 'x', sizeof big);
  CHECK_TRUE(p.client.download(1, 0x2000, 0, big, sizeof big, p.t));
  p.run();
  CHECK_TRUE(p.client.state() == SdoClient::State::kAborted);
  CHECK_TRUE(p.client.aborted_by_server());
  CHECK_EQUAL(co::abort_code::kTooLong, p.client.abort_code());
  CHECK_TRUE(p.client.download(1, 0x1008, 0, big, 10, p.t));
  p.run();
  CHECK_EQUAL(co::abort_code::kReadOnly, p.client.abort_code());
  CHECK_TRUE(p.client.upload(1, 0x1234, 0, p.t));
  p.run();
  CHECK_EQUAL(co::abort_code::kNoObject, p.client.abort_code());
}

TEST(SdoClient, GivenSilentServerThenTimeoutAbortIsSentAfterTheTimeout) {
  SdoClient c{50000};
  Rec out;
  CHECK_TRUE(c.upload(3, 0x1008, 0, 0));
  c.process(0, out);
  CHECK_EQUAL(1U, out.frames.size());
  c.process(50000, out);
  CHECK_TRUE(c.state() == SdoClient::State::kBusy);
  c.process(50001, out);
  CHECK_TRUE(c.state() == SdoClient::State::kAborted);
  CHECK_FALSE(c.aborted_by_server());
  CHECK_EQUAL(2U, out.frames.size());
  CHECK_EQUAL(0x603U, out.frames[1].id);
  CHECK_EQUAL(0x80, out.frames[1].data[0]);
  CHECK_EQUAL(co::abort_code::kTimeout, get_u32(out.frames[1], 4));
  CHECK_TRUE(c.upload(3, 0x1008, 0, 0));  // a new transfer may start
}

TEST(SdoClient, GivenServerThatRepeatsTheToggleThenClientAbortsWithToggleError) {
  SdoClient c;
  Rec out;
  c.upload(1, 0x1008, 0, 0);
  c.process(0, out);
  SdoFrame r;
  r.node = 1;
  r.index = 0x1008;
  r.kind = SdoFrameKind::kInitUploadResponse;
  r.size_indicated = true;
  r.value = 14;
  c.on_frame(co::encode_sdo_frame(r, true), 10);
  c.process(20, out);
  SdoFrame seg;
  seg.node = 1;
  seg.kind = SdoFrameKind::kUploadSegment;
  seg.len = 7;
  c.on_frame(co::encode_sdo_frame(seg, true), 30);  // toggle 0: right
  c.process(40, out);
  c.on_frame(co::encode_sdo_frame(seg, true), 50);  // toggle 0 again: wrong
  c.process(60, out);
  CHECK_TRUE(c.state() == SdoClient::State::kAborted);
  CHECK_EQUAL(co::abort_code::kToggleBit, c.abort_code());
  CHECK_EQUAL(co::abort_code::kToggleBit, get_u32(out.frames.back(), 4));
}

TEST(SdoClient, GivenClientThatRepeatsTheToggleThenTheServerAbortsWithToggleError) {
  Rec out;
  SdoFrame s;
  s.node = 1;
  s.index = 0x2000;
  s.kind = SdoFrameKind::kInitDownload;
  s.size_indicated = true;
  s.value = 14;
  p.drive.on_frame(co::encode_sdo_frame(s, false), 0, out);
  s = {};
  s.node = 1;
  s.kind = SdoFrameKind::kDownloadSegment;
  s.len = 7;
  p.drive.on_frame(co::encode_sdo_frame(s, false), 0, out);
  p.drive.on_frame(co::encode_sdo_frame(s, false), 0, out);  // toggle 0 twice
  SdoFrame a;
  CHECK_TRUE(co::decode_sdo_frame(out.frames.back(), true, a) == co::Status::kOk);
  CHECK_TRUE(a.kind == SdoFrameKind::kAbort);
  CHECK_EQUAL(co::abort_code::kToggleBit, a.value);
  CHECK_EQUAL(0x2000, a.index);
}

TEST(SdoClient, GivenSegmentedUploadAndDownloadThenTraceMatchesGolden) {
  CHECK_TRUE(p.client.upload(1, 0x1008, 0, p.t));
  p.run();
  const char* text = "J2N6S200 shoulder lift";
  CHECK_TRUE(p.client.download(1, 0x2000, 0, reinterpret_cast<const std::uint8_t*>(text), std::strlen(text), p.t));
  p.run();
  CHECK_EQUAL(20U, p.trace.lines.size());  // 27 bytes up, 22 down: 4 segments each, 10 frames each
  const std::string diff = cantest::check_golden("sdo_segmented.log", p.trace.text());
  CHECK_TEXT(diff.empty(), diff.c_str());
}
