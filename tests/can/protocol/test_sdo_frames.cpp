// The SDO frames of every kind (CiA 301 7.2.4.3), byte by byte, and the abort codes' meanings.
#include "can/protocol/canopen.hpp"

#include <CppUTest/TestHarness.h>

using can::co::Frame;
namespace co = can::co;
using co::SdoFrame;
using co::SdoFrameKind;

TEST_GROUP(SdoCodec){};

TEST(SdoCodec, GivenEachSegmentedFrameThenCommandBytesAreCia301s) {
  SdoFrame s;
  s.node = 5;
  s.index = 0x1008;
  s.kind = SdoFrameKind::kInitDownload;
  s.size_indicated = true;
  s.value = 27;
  Frame f = co::encode_sdo_frame(s, false);
  CHECK_EQUAL(0x605U, f.id);
  CHECK_EQUAL(0x21, f.data[0]);  // ccs 1, e 0, s 1
  CHECK_EQUAL(27U, get_u32(f, 4));
  s = {};
  s.node = 5;
  s.kind = SdoFrameKind::kDownloadSegment;
  s.toggle = true;
  s.last = true;
  s.len = 3;
  s.data = {'a', 'b', 'c'};
  f = co::encode_sdo_frame(s, false);
  CHECK_EQUAL(0x19, f.data[0]);  // t 1, n 4, c 1
  CHECK_EQUAL('c', f.data[3]);
  CHECK_EQUAL(0, f.data[4]);
  s = {};
  s.node = 5;
  s.kind = SdoFrameKind::kUploadSegmentRequest;
  s.toggle = true;
  CHECK_EQUAL(0x70, co::encode_sdo_frame(s, false).data[0]);
  s.kind = SdoFrameKind::kDownloadSegmentResponse;
  CHECK_EQUAL(0x30, co::encode_sdo_frame(s, true).data[0]);
  s = {};
  s.node = 5;
  s.kind = SdoFrameKind::kInitUploadResponse;
  s.size_indicated = true;
  s.value = 27;
  f = co::encode_sdo_frame(s, true);
  CHECK_EQUAL(0x585U, f.id);
  CHECK_EQUAL(0x41, f.data[0]);
  SdoFrame back;
  CHECK_TRUE(co::decode_sdo_frame(f, true, back) == co::Status::kOk);
  CHECK_TRUE(back.kind == SdoFrameKind::kInitUploadResponse);
  CHECK_FALSE(back.expedited);
  CHECK_EQUAL(27U, back.value);
  Frame seg = f;
  seg.data[0] = 0x0B;  // upload segment: t 0, n 5 (2 bytes), c 1
  CHECK_TRUE(co::decode_sdo_frame(seg, true, back) == co::Status::kOk);
  CHECK_TRUE(back.kind == SdoFrameKind::kUploadSegment);
  CHECK_EQUAL(2, back.len);
  CHECK_TRUE(back.last);
  seg.data[0] = 0xC0;  // block upload: not supported, said so
  CHECK_TRUE(co::decode_sdo_frame(seg, true, back) == co::Status::kUnsupported);
  seg.len = 7;
  CHECK_TRUE(co::decode_sdo_frame(seg, true, back) == co::Status::kWrongLength);
}

TEST(SdoCodec, GivenAbortCodesThenCia301Meanings) {
  STRCMP_EQUAL("toggle bit not alternated", co::abort_text(co::abort_code::kToggleBit));
  STRCMP_EQUAL("object cannot be mapped to the PDO", co::abort_text(co::abort_code::kNotMappable));
  STRCMP_EQUAL("data type does not match, length of service parameter too high",
               co::abort_text(co::abort_code::kTooLong));
  STRCMP_EQUAL("data cannot be transferred or stored in the present device state",
               co::abort_text(co::abort_code::kDeviceState));
}

