// Table-driven tests of the CANopen codecs and the project's PDO / obstacle mapping.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "can/protocol/candump.hpp"
#include "can/protocol/canopen.hpp"
#include "can/protocol/cia402.hpp"
#include "can/protocol/mapping.hpp"

using can::co::Frame;
using namespace can::co;

namespace {
Frame frame(std::uint32_t id, std::initializer_list<int> bytes) {
  Frame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (int b : bytes) {
    f.data[i++] = static_cast<std::uint8_t>(b);
  }
  return f;
}
std::string dump(const Frame& f) {
  char buf[200];
  can::co::format_candump(f, 0, "vcan0", buf, sizeof buf);
  std::string s{buf};
  return s.substr(s.find("vcan0 ") + 6, s.size() - s.find("vcan0 ") - 7);
}
}  // namespace

TEST_GROUP(Nmt){};

TEST(Nmt, EncodeTable) {
  struct Row { NmtCommand c; std::uint8_t node; const char* want; };
  const Row rows[] = {
      {NmtCommand::kStart, 1, "000#0101"},
      {NmtCommand::kStop, 6, "000#0206"},
      {NmtCommand::kEnterPreOperational, 0, "000#8000"},
      {NmtCommand::kResetNode, 127, "000#817F"},
      {NmtCommand::kResetCommunication, 3, "000#8203"},
  };
  for (const Row& r : rows) {
    const Frame f = encode_nmt(r.c, r.node);
    STRCMP_EQUAL(r.want, dump(f).c_str());
    Nmt back{};
    CHECK_TRUE(decode_nmt(f, back) == Status::kOk);
    CHECK_TRUE(back.command == r.c);
    CHECK_EQUAL(r.node, back.node);
  }
}

TEST(Nmt, DecodeRejectsBadInput) {
  struct Row { Frame f; Status want; };
  const Row rows[] = {
      {frame(0x001, {1, 1}), Status::kWrongId},
      {frame(0x000, {1}), Status::kWrongLength},
      {frame(0x000, {1, 1, 0}), Status::kWrongLength},
      {frame(0x000, {0x03, 1}), Status::kBadValue},
      {frame(0x000, {0x01, 200}), Status::kBadValue},
  };
  for (const Row& r : rows) {
    Nmt n{};
    CHECK_TRUE(decode_nmt(r.f, n) == r.want);
  }
}

TEST_GROUP(Sync){};

TEST(Sync, WithAndWithoutCounter) {
  int c = 0;
  STRCMP_EQUAL("080#", dump(encode_sync()).c_str());
  CHECK_TRUE(decode_sync(encode_sync(), c) == Status::kOk);
  CHECK_EQUAL(-1, c);
  CHECK_TRUE(decode_sync(encode_sync(7), c) == Status::kOk);
  CHECK_EQUAL(7, c);
  CHECK_TRUE(decode_sync(encode_sync(0), c) == Status::kBadValue);
  CHECK_TRUE(decode_sync(encode_sync(241), c) == Status::kBadValue);
  CHECK_TRUE(decode_sync(frame(0x80, {1, 2}), c) == Status::kWrongLength);
  CHECK_TRUE(decode_sync(frame(0x81, {}), c) == Status::kWrongId);
}

TEST_GROUP(Heartbeat){};

TEST(Heartbeat, Table) {
  struct Row { Frame f; Status want; std::uint8_t node; NmtState state; };
  const Row rows[] = {
      {frame(0x701, {0x00}), Status::kOk, 1, NmtState::kBootUp},
      {frame(0x706, {0x05}), Status::kOk, 6, NmtState::kOperational},
      {frame(0x77F, {0x7F}), Status::kOk, 127, NmtState::kPreOperational},
      {frame(0x702, {0x84}), Status::kOk, 2, NmtState::kStopped},  // toggle bit ignored
      {frame(0x702, {0x03}), Status::kBadValue, 0, NmtState::kBootUp},
      {frame(0x702, {}), Status::kWrongLength, 0, NmtState::kBootUp},
      {frame(0x700, {0x05}), Status::kWrongId, 0, NmtState::kBootUp},
      {frame(0x780, {0x05}), Status::kWrongId, 0, NmtState::kBootUp},
  };
  for (const Row& r : rows) {
    Heartbeat hb{};
    CHECK_TRUE(decode_heartbeat(r.f, hb) == r.want);
    if (r.want == Status::kOk) {
      CHECK_EQUAL(r.node, hb.node);
      CHECK_TRUE(hb.state == r.state);
    }
  }
  STRCMP_EQUAL("705#05", dump(encode_heartbeat(5, NmtState::kOperational)).c_str());
}

TEST_GROUP(Emcy){};

TEST(Emcy, RoundTripAndBadLength) {
  const Emcy e{3, emcy::kHeartbeat, 0x11, {1, 2, 3, 4, 5}};
  const Frame f = encode_emcy(e);
  STRCMP_EQUAL("083#3081110102030405", dump(f).c_str());
  Emcy back{};
  CHECK_TRUE(decode_emcy(f, back) == Status::kOk);
  CHECK_EQUAL(3, back.node);
  CHECK_EQUAL(0x8130, back.code);
  CHECK_EQUAL(0x11, back.error_register);
  CHECK_EQUAL(5, back.manufacturer[4]);
  CHECK_TRUE(decode_emcy(frame(0x083, {0x30, 0x81}), back) == Status::kWrongLength);
  CHECK_TRUE(decode_emcy(frame(0x080, {0, 0, 0, 0, 0, 0, 0, 0}), back) == Status::kWrongId);
}

TEST_GROUP(Sdo){};

TEST(Sdo, ExpeditedEncodeTable) {
  struct Row { bool request; Sdo s; const char* want; };
  const Row rows[] = {
      {true, {SdoKind::kDownloadRequest, 0x6060, 0, 9, 1}, "601#2F60600009000000"},
      {true, {SdoKind::kDownloadRequest, 0x1017, 0, 100, 2}, "601#2B17100064000000"},
      {true, {SdoKind::kDownloadRequest, 0x1016, 1, 0x007F0096, 4}, "601#2316100196007F00"},
      {true, {SdoKind::kDownloadRequest, 0x2000, 0, 0xABCDEF, 3}, "601#27002000EFCDAB00"},
      {true, {SdoKind::kUploadRequest, 0x6061, 0, 0, 0}, "601#4061600000000000"},
      {true, {SdoKind::kAbort, 0x6061, 0, abort_code::kTimeout, 0}, "601#8061600000000405"},
      {false, {SdoKind::kDownloadResponse, 0x6060, 0, 0, 0}, "581#6060600000000000"},
      {false, {SdoKind::kUploadResponse, 0x6061, 0, 9, 1}, "581#4F61600009000000"},
      {false, {SdoKind::kUploadResponse, 0x6064, 0, 0x12345678, 4}, "581#4364600078563412"},
      {false, {SdoKind::kAbort, 0x6060, 0, abort_code::kValueRange, 0}, "581#8060600030000906"},
  };
  for (const Row& r : rows) {
    const Frame f = r.request ? encode_sdo_request(1, r.s) : encode_sdo_response(1, r.s);
    STRCMP_EQUAL(r.want, dump(f).c_str());
    std::uint8_t node = 0;
    Sdo back{};
    const Status st = r.request ? decode_sdo_request(f, node, back) : decode_sdo_response(f, node, back);
    CHECK_TRUE(st == Status::kOk);
    CHECK_EQUAL(1, node);
    CHECK_TRUE(back.kind == r.s.kind);
    CHECK_EQUAL(r.s.index, back.index);
    CHECK_EQUAL(r.s.subindex, back.subindex);
    CHECK_EQUAL(r.s.value, back.value);
  }
}

TEST(Sdo, ValueIsMaskedToItsSize) {
  const Frame f = encode_sdo_request(2, {SdoKind::kDownloadRequest, 0x6060, 0, 0xFFFFFF09, 1});
  STRCMP_EQUAL("602#2F60600009000000", dump(f).c_str());
}

TEST(Sdo, DecodeRejectsBadInput) {
  struct Row { Frame f; bool request; Status want; };
  const Row rows[] = {
      {frame(0x581, {0x60, 0x60, 0x60, 0}), false, Status::kWrongLength},
      {frame(0x601, {0x21, 0x60, 0x60, 0, 0, 0, 0, 0}), true, Status::kUnsupported},   // segmented download
      {frame(0x581, {0x41, 0x60, 0x60, 0, 4, 0, 0, 0}), false, Status::kUnsupported},  // segmented upload
      {frame(0x581, {0xE0, 0x60, 0x60, 0, 0, 0, 0, 0}), false, Status::kBadValue},
      {frame(0x601, {0xC0, 0x60, 0x60, 0, 0, 0, 0, 0}), true, Status::kUnsupported},   // block
      {frame(0x501, {0x60, 0x60, 0x60, 0, 0, 0, 0, 0}), false, Status::kWrongId},
      {frame(0x680, {0x40, 0x60, 0x60, 0, 0, 0, 0, 0}), true, Status::kWrongId},
  };
  for (const Row& r : rows) {
    std::uint8_t node = 0;
    Sdo s{};
    const Status st = r.request ? decode_sdo_request(r.f, node, s) : decode_sdo_response(r.f, node, s);
    CHECK_TRUE(st == r.want);
  }
}

TEST(Sdo, AbortTexts) {
  STRCMP_EQUAL("SDO protocol timed out", abort_text(abort_code::kTimeout));
  STRCMP_EQUAL("object does not exist in the object dictionary", abort_text(abort_code::kNoObject));
  STRCMP_EQUAL("unknown abort code", abort_text(0x12345678));
}

TEST_GROUP(Cia402){};

TEST(Cia402, StatuswordDecodeTable) {
  struct Row { std::uint16_t sw; hal::DriveState s; };
  const Row rows[] = {
      {0x0000, hal::DriveState::kNotReadyToSwitchOn}, {0x0250, hal::DriveState::kSwitchOnDisabled},
      {0x0231, hal::DriveState::kReadyToSwitchOn},    {0x0233, hal::DriveState::kSwitchedOn},
      {0x0237, hal::DriveState::kOperationEnabled},   {0x1637, hal::DriveState::kOperationEnabled},
      {0x0217, hal::DriveState::kQuickStopActive},    {0x021F, hal::DriveState::kFaultReactionActive},
      {0x0218, hal::DriveState::kFault},              {0x0208, hal::DriveState::kFault},
  };
  for (const Row& r : rows) {
    CHECK_TRUE(can::co::decode_state(r.sw) == r.s);
    CHECK_TRUE(can::co::decode_state(can::co::encode_state(r.s)) == r.s);
  }
}

TEST(Cia402, EnableSequenceIsOneTransitionPerCommand) {
  using can::co::next_enable_command;
  CHECK_EQUAL(0x06, next_enable_command(hal::DriveState::kSwitchOnDisabled));
  CHECK_EQUAL(0x07, next_enable_command(hal::DriveState::kReadyToSwitchOn));
  CHECK_EQUAL(0x0F, next_enable_command(hal::DriveState::kSwitchedOn));
  CHECK_EQUAL(0x0F, next_enable_command(hal::DriveState::kOperationEnabled));
  CHECK_EQUAL(0x00, next_enable_command(hal::DriveState::kFault));
}

TEST_GROUP(Pdo){};

TEST(Pdo, RpdoTpdoLayout) {
  const Frame r = can::co::encode_rpdo1(4, {0x000F, -1234567});
  STRCMP_EQUAL("204#0F007929EDFF", dump(r).c_str());
  const Frame t = can::co::encode_tpdo1(6, {0x0237, 4800000, -1500});
  STRCMP_EQUAL("186#3702003E490024FA", dump(t).c_str());
  std::uint8_t node = 0;
  can::co::Tpdo1 back{};
  CHECK_TRUE(can::co::decode_tpdo1(t, node, back) == Status::kOk);
  CHECK_EQUAL(6, node);
  CHECK_EQUAL(4800000, back.position);
  CHECK_EQUAL(-1500, back.velocity);
  can::co::Rpdo1 rb{};
  CHECK_TRUE(can::co::decode_rpdo1(r, node, rb) == Status::kOk);
  CHECK_EQUAL(-1234567, rb.target_velocity);
}

TEST(Pdo, WrongDlcIsAnError) {
  std::uint8_t node = 0;
  can::co::Tpdo1 t{};
  CHECK_TRUE(can::co::decode_tpdo1(frame(0x181, {0x37, 0x02, 0, 0, 0, 0}), node, t) == Status::kWrongLength);
  can::co::Rpdo1 r{};
  CHECK_TRUE(can::co::decode_rpdo1(frame(0x201, {0x0F, 0, 0, 0, 0, 0, 0, 0}), node, r) == Status::kWrongLength);
  Frame rtr = frame(0x181, {0, 0, 0, 0, 0, 0, 0, 0});
  rtr.flags = Frame::kRtr;
  CHECK_TRUE(can::co::decode_tpdo1(rtr, node, t) == Status::kWrongId);
}

TEST(Pdo, ScalingSaturatesAndFlagsNonFinite) {
  struct Row { double v; double unit; std::int32_t want; bool ok; };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Row rows[] = {
      {0.5, 1e-6, 500000, true},   {-0.6283, 1e-6, -628300, true}, {1e9, 1e-6, 2147483647, false},
      {-1e9, 1e-6, -2147483647 - 1, false}, {nan, 1e-6, 0, false},
  };
  for (const Row& r : rows) {
    bool ok = true;
    CHECK_EQUAL(r.want, can::co::to_i32(r.v, r.unit, ok));
    CHECK_EQUAL(r.ok, ok);
  }
  bool ok = true;
  CHECK_EQUAL(32767, can::co::to_i16(10.0, 1e-4, ok));
  CHECK_FALSE(ok);
}

TEST_GROUP(ObstacleFrames){};

TEST(ObstacleFrames, SphereAndBoxRoundTrip) {
  hal::Obstacle s;
  s.id = 7;
  s.shape = hal::ObstacleShape::kSphere;
  s.position_m = {0.5, -0.25, 0.8};
  s.velocity_m_s = {0.1, 0.0, -0.05};
  s.size_m = {0.06, 0, 0};
  hal::Obstacle b = s;
  b.id = 9;
  b.shape = hal::ObstacleShape::kBox;
  b.size_m = {0.1, 0.2, 0.05};
  b.orientation_wxyz = {0.0, 0.0, 0.0, 2.0};  // normalised on encode
  Frame fs[4];
  Frame fb[4];
  CHECK_EQUAL(3, can::co::encode_obstacle(0, 5, s, fs));
  STRCMP_EQUAL("680#0700F40106FF2003", dump(fs[0]).c_str());
  CHECK_EQUAL(4, can::co::encode_obstacle(1, 5, b, fb));
  STRCMP_EQUAL("6B1#000000000000FF7F", dump(fb[3]).c_str());
  can::co::ObstacleAssembler a;
  for (int i = 0; i < 3; ++i) CHECK_TRUE(a.on_frame(fs[i], 100));
  for (int i = 0; i < 4; ++i) CHECK_TRUE(a.on_frame(fb[i], 100));
  CHECK_TRUE(a.on_frame(can::co::encode_obstacle_end(5, 2, 1234), 110));
  const auto& l = a.latest();
  CHECK_EQUAL(2, l.count);
  CHECK_EQUAL(110U, l.stamp_us);
  CHECK_EQUAL(7, l.items[0].id);
  DOUBLES_EQUAL(-0.25, l.items[0].position_m[1], 1e-12);
  DOUBLES_EQUAL(-0.05, l.items[0].velocity_m_s[2], 1e-12);
  DOUBLES_EQUAL(0.06, l.items[0].size_m[0], 1e-12);
  CHECK_TRUE(l.items[1].shape == hal::ObstacleShape::kBox);
  DOUBLES_EQUAL(1.0, l.items[1].orientation_wxyz[3], 1e-12);
  CHECK_EQUAL(0U, a.errors());
}

TEST(ObstacleFrames, GivenTheListsAgeThenTheEndFrameCarriesItAndTheListItsCaptureTime) {
  // Protocol v2: seq, count, sensor time, age in 0.1 ms (little endian), 8 bytes.
  const Frame end = can::co::encode_obstacle_end(3, 0, 0x01020304U, 70049);
  STRCMP_EQUAL("6C0#030004030201BC02", dump(end).c_str());  // 700 x 0.1 ms (70.049 ms rounds to 70.0)
  can::co::ObstacleAssembler a;
  CHECK_TRUE(a.on_frame(end, 1000000));
  CHECK_EQUAL(1000000U, a.latest().stamp_us);
  CHECK_EQUAL(1000000U - 70000U, a.latest().capture_us);
  // Saturated at 6.5535 s.
  STRCMP_EQUAL("6C0#000000000000FFFF", dump(can::co::encode_obstacle_end(0, 0, 0, 9000000)).c_str());
  // A v1 sensor (6-byte list end, no age): refused, counted by name, no list.
  can::co::ObstacleAssembler old;
  CHECK_TRUE(old.on_frame(frame(0x6C0, {0, 0, 0, 0, 0, 0}), 5));
  CHECK_EQUAL(1U, old.v1_list_ends());
  CHECK_EQUAL(1U, old.errors());
  CHECK_EQUAL(0U, old.latest().stamp_us);
}

TEST(ObstacleFrames, GivenEverySlotAndShapeThenTheCobIdsAreOutsideEveryPredefinedCia301Range) {
  // CiA 301's predefined connection set and restricted ids: NMT 0x000, SYNC/EMCY 0x080-0x0FF, TIME
  // 0x100, PDOs 0x181-0x57F, SDO 0x581-0x67F, restricted 0x6E0-0x6FF, NMT error control 0x701-0x77F,
  // restricted 0x780-0x7FF; restricted 0x001-0x07F and 0x101-0x180 too. Only 0x680-0x6DF is free.
  int seen = 0;
  for (const auto shape : {hal::ObstacleShape::kSphere, hal::ObstacleShape::kCapsule, hal::ObstacleShape::kBox}) {
    hal::Obstacle o;
    o.shape = shape;
    o.size_m = {0.1, 0.1, 0.1};
    for (int slot = 0; slot < hal::kMaxObstacles; ++slot) {
      Frame f[4];
      const int n = can::co::encode_obstacle(slot, 0, o, f);
      for (int k = 0; k < n; ++k) {
        CHECK_TEXT(f[k].id >= 0x680 && f[k].id <= 0x6DF, dump(f[k]).c_str());
        ++seen;
      }
    }
  }
  CHECK_EQUAL(16 * (3 + 4 + 4), seen);
  const Frame end = can::co::encode_obstacle_end(0, 0, 0);
  CHECK_EQUAL(0x6C0U, end.id);
}

TEST(ObstacleFrames, NonFiniteIsNeverEncoded) {
  hal::Obstacle s;
  s.position_m[0] = std::numeric_limits<double>::quiet_NaN();
  Frame f[4];
  CHECK_EQUAL(0, can::co::encode_obstacle(0, 0, s, f));
  s.position_m[0] = 0.0;
  s.size_m[0] = -1.0;
  CHECK_EQUAL(0, can::co::encode_obstacle(0, 0, s, f));
  s.size_m[0] = 0.1;
  CHECK_EQUAL(0, can::co::encode_obstacle(16, 0, s, f));
}

TEST(ObstacleFrames, IncompleteOrMixedListsAreCountedAndNotPublished) {
  can::co::ObstacleAssembler a;
  hal::Obstacle s;
  s.size_m = {0.05, 0, 0};
  Frame f[4];
  can::co::encode_obstacle(0, 1, s, f);
  a.on_frame(f[0], 1);
  a.on_frame(f[1], 1);  // size missing
  a.on_frame(can::co::encode_obstacle_end(1, 1, 0), 2);
  CHECK_EQUAL(0, a.latest().count);
  CHECK_EQUAL(0U, a.latest().stamp_us);
  CHECK_EQUAL(1U, a.errors());
  a.on_frame(frame(0x683, {1, 2}), 3);              // wrong DLC
  a.on_frame(frame(0x683, {1, 9, 0, 0, 0, 0, 0, 0}), 3);  // unknown shape
  a.on_frame(frame(0x6C0, {1, 17, 0, 0, 0, 0, 0, 0}), 3);  // count > 16
  CHECK_EQUAL(4U, a.errors());
  CHECK_EQUAL(0U, a.v1_list_ends());
  CHECK_FALSE(a.on_frame(frame(0x181, {}), 3));
}

TEST_GROUP(Candump){};

TEST(Candump, FormatAndParseTable) {
  Frame fd = frame(0x123, {0xDE, 0xAD});
  fd.flags = Frame::kFd | Frame::kBrs;
  Frame ext = frame(0x1ABCDE, {1});
  ext.flags = Frame::kExtended;
  Frame rtr = frame(0x701, {});
  rtr.flags = Frame::kRtr;
  struct Row { Frame f; const char* line; };
  const Row rows[] = {
      {frame(0x181, {0x37, 0x02, 0, 0, 0, 0, 0, 0}), "(1700000000.123456) vcan0 181#3702000000000000\n"},
      {encode_sync(), "(1700000000.123456) vcan0 080#\n"},
      {fd, "(1700000000.123456) vcan0 123##1DEAD\n"},
      {ext, "(1700000000.123456) vcan0 001ABCDE#01\n"},
      {rtr, "(1700000000.123456) vcan0 701#R\n"},
  };
  for (const Row& r : rows) {
    char buf[200];
    CHECK(can::co::format_candump(r.f, 1700000000123456ULL, "vcan0", buf, sizeof buf) > 0);
    STRCMP_EQUAL(r.line, buf);
    Frame back;
    std::uint64_t t = 0;
    CHECK_TRUE(can::co::parse_candump(buf, back, t));
    CHECK_EQUAL(1700000000123456ULL, t);
    CHECK_TRUE(back == r.f);
  }
}

TEST(Candump, GarbageIsRejected) {
  const char* bad[] = {"", "hello", "(1.1) vcan0 123#00", "(1700000000.123456) vcan0 1234#00",
                       "(1700000000.123456) vcan0 123#0", "(1700000000.123456) vcan0 123#001122334455667788",
                       "(1700000000.123456) vcan0 800#00", "(1700000000.123456)", nullptr};
  for (const char* l : bad) {
    Frame f;
    std::uint64_t t = 0;
    CHECK_FALSE(can::co::parse_candump(l, f, t));
  }
  char tiny[8];
  CHECK_EQUAL(0U, can::co::format_candump(encode_sync(), 0, "vcan0", tiny, sizeof tiny));
}

TEST_GROUP(ErrorRegister){};

// CiA 301's error register (0x1001) by error class: bit 0 with every error, the class bit beside it.
TEST(ErrorRegister, GivenErrorCodesThenTheClassBitsOfCia301) {
  CHECK_EQUAL(0x00, can::co::error_register_of(0x0000));  // error reset / no error
  CHECK_EQUAL(0x01, can::co::error_register_of(0x1000));  // generic
  CHECK_EQUAL(0x03, can::co::error_register_of(0x2310));  // current: output overcurrent
  CHECK_EQUAL(0x05, can::co::error_register_of(0x3210));  // voltage: DC link overvoltage
  CHECK_EQUAL(0x09, can::co::error_register_of(0x4210));  // temperature
  CHECK_EQUAL(0x01, can::co::error_register_of(0x7121));  // additional modules: motor blocked
  CHECK_EQUAL(0x11, can::co::error_register_of(0x8130));  // communication: heartbeat
  CHECK_EQUAL(0x11, can::co::error_register_of(0x8210));  // protocol: PDO length
  CHECK_EQUAL(0x21, can::co::error_register_of(0x8611));  // CiA 402 positioning controller
  CHECK_EQUAL(0x81, can::co::error_register_of(0xFF01));  // device specific
}
