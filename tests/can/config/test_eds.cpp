// The EDS reader: the shipped EDS holds every object the master writes, each kind of mistake is an
// error naming the file, the section and the key, and a can::device slave built from an EDS serves
// every object with its default.
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>
#include <unistd.h>

#include "can/config/eds.hpp"
#include "device_rig.hpp"

#include <CppUTest/TestHarness.h>

namespace co = can::co;

namespace {
const std::string kEds = std::string{IVPF_CAN_DIR} + "/eds/ivpf_cia402_drive.eds";

// A file in a fresh temporary folder; removed with the fixture.
struct TempDir {
  std::string dir;
  TempDir() {
    char t[] = "/tmp/ivpf-eds-XXXXXX";
    dir = mkdtemp(t);
  }
  ~TempDir() { std::system(("rm -rf " + dir).c_str()); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = dir + "/" + name;
    std::ofstream(p) << text;
    return p;
  }
};

std::string read_file(const std::string& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_GROUP(Eds){
  TempDir tmp;
};

TEST(Eds, GivenTheShippedEdsThenEveryObjectTheMasterWritesIsThereWithItsSizeAndAccess) {
  can::config::EdsDictionary d;
  const hal::Result<> loaded = can::config::load_eds(kEds, d);
  CHECK_TEXT(loaded.ok(), loaded.message().c_str());
  CHECK(d.entries.size() > 100);
  const can::config::EdsEntry* e = d.find(0x1A00, 3);
  CHECK(e != nullptr);
  CHECK_EQUAL(0x0007, e->data_type);
  STRCMP_EQUAL("1A00sub3", e->section.c_str());
  CHECK_TRUE(d.find(0x6041, 0)->pdo_mapping);
  const hal::Result<> checked = can::config::check_plan(d, can::master::make_config_plan(can::master::DriveConfig{}));
  CHECK_TEXT(checked.ok(), checked.message().c_str());
}

TEST(Eds, GivenAnEdsThatDisagreesThenTheCheckNamesSectionAndKey) {
  can::config::EdsDictionary d;
  const std::string text = read_file(kEds);
  struct Row { std::string from, to; const char* field; const char* reason; };
  const Row rows[] = {
      {"[6060]\nParameterName=Modes of operation\nObjectType=0x7\nDataType=0x0002\nAccessType=rww",
       "[6060]\nParameterName=Modes of operation\nObjectType=0x7\nDataType=0x0002\nAccessType=ro",
       "[6060] AccessType", "is ro: the master writes 0x6060:00 (the mode of operation)"},
      {"[1017]\nParameterName=Producer heartbeat time\nObjectType=0x7\nDataType=0x0006",
       "[1017]\nParameterName=Producer heartbeat time\nObjectType=0x7\nDataType=0x0007",
       "[1017] DataType", "is 0x0007 (4 bytes): the master writes 2 bytes to 0x1017:00 (the drive's heartbeat, which the master watches)"},
      {"DataType=0x0003\nAccessType=ro\nDefaultValue=0\nPDOMapping=1", "DataType=0x0003\nAccessType=ro\nDefaultValue=0\nPDOMapping=0",
       "[2100] PDOMapping", "is 0: the master maps 0x2100:00 into 0x1A00:03 (the 16-bit velocity feedback the bus file asks for)"},
      {"[60C2sub2]", "[60C2subX]", "[60C2sub2] or [60C2]", "no such section: the master writes 0x60C2:02 (the interpolation period)"},
  };
  for (const Row& r : rows) {
    std::string t = text;
    const auto at = t.find(r.from);
    CHECK_TEXT(at != std::string::npos, r.from.c_str());
    t.replace(at, r.from.size(), r.to);
    const std::string p = tmp.write("drive.eds", t);
    const hal::Result<> loaded = can::config::load_eds(p, d);
    CHECK_TEXT(loaded.ok(), loaded.message().c_str());
    const hal::Result<> checked = can::config::check_plan(d, can::master::make_config_plan(can::master::DriveConfig{}));
    CHECK_FALSE(checked.ok());
    STRCMP_EQUAL(p.c_str(), checked.error().file.c_str());
    STRCMP_EQUAL(r.field, checked.error().field.c_str());
    STRCMP_EQUAL(r.reason, checked.error().reason.c_str());
    STRCMP_EQUAL((p + ": " + r.field + ": " + r.reason).c_str(), checked.message().c_str());
  }
}

TEST(Eds, GivenABrokenEdsThenTheErrorNamesFileFieldAndReason) {
  can::config::EdsDictionary d;
  const std::string bad = tmp.write("bad.eds", "[1000]\nDataType=0x0007\nAccessType=rx\n");
  hal::Result<> r = can::config::load_eds(bad, d);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL(bad.c_str(), r.error().file.c_str());
  STRCMP_EQUAL("[1000] AccessType", r.error().field.c_str());
  STRCMP_EQUAL("unknown: 'rx'", r.error().reason.c_str());
  const std::string untyped = tmp.write("untyped.eds", "[1000]\nAccessType=ro\n");
  r = can::config::load_eds(untyped, d);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL("[1000] DataType", r.error().field.c_str());
  STRCMP_EQUAL("missing", r.error().reason.c_str());
  // A line inih cannot parse: the file and the line, no field.
  const std::string broken = tmp.write("broken.eds", "[1000]\nDataType=0x0007\nthis line is no key\n");
  r = can::config::load_eds(broken, d);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL(broken.c_str(), r.error().file.c_str());
  CHECK_EQUAL(3, r.error().line);
  STRCMP_EQUAL("", r.error().field.c_str());
  STRCMP_EQUAL((broken + ":3: not an INI file (inih stopped at this line)").c_str(), r.message().c_str());
  r = can::config::load_eds(tmp.dir + "/absent.eds", d);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL("cannot open", r.error().reason.c_str());
}

TEST(Eds, GivenADeviceThenEveryEdsObjectAnswersAndPdoDefaultsAreTheEdsDefaults) {
  can::config::EdsDictionary d;
  CHECK_TRUE(can::config::load_eds(kEds, d).ok());
  cantest::TestDrive drive{3};
  struct Rec final : can::co::FrameSink {
    can::co::Frame last{};
    bool send(const can::co::Frame& f) noexcept override {
      last = f;
      return true;
    }
  } rec;
  drive.power_on(0, rec);
  int checked = 0;
  for (const can::config::EdsEntry& e : d.entries) {
    if (e.access == can::co::Access::kWo) continue;
    drive.on_frame(co::encode_sdo_request(3, {co::SdoKind::kUploadRequest, e.index, e.subindex, 0, 0}), 0, rec);
    co::SdoFrame r;
    CHECK_TRUE(co::decode_sdo_frame(rec.last, true, r) == co::Status::kOk);
    CHECK_TEXT(r.kind == co::SdoFrameKind::kInitUploadResponse, e.section.c_str());
    const bool pdo = (e.index >= 0x1400 && e.index < 0x1C00) && e.subindex != 0;
    if (pdo && r.expedited) {
      std::string dv = e.default_value;
      std::uint32_t base = 0;
      if (dv.rfind("$NODEID+", 0) == 0) {
        dv = dv.substr(8);
        base = 3;
      }
      CHECK_EQUAL_TEXT(static_cast<std::uint32_t>(std::stoul(dv, nullptr, 0)) + base, r.value, e.section.c_str());
    }
    ++checked;
  }
  CHECK(checked > 100);
}

namespace {
struct LastFrame final : can::co::FrameSink {
  can::co::Frame last{};
  bool send(const can::co::Frame& f) noexcept override {
    last = f;
    return true;
  }
};

co::SdoFrame upload(can::device::Cia402Slave& drive, LastFrame& rec, std::uint16_t index, std::uint8_t sub) {
  drive.on_frame(co::encode_sdo_request(drive.node(), {co::SdoKind::kUploadRequest, index, sub, 0, 0}), 0, rec);
  co::SdoFrame r;
  CHECK_TRUE(co::decode_sdo_frame(rec.last, true, r) == co::Status::kOk);
  return r;
}

// The text of an EDS without the sections whose name starts with one of `drop`.
std::string without(const std::string& eds, const std::vector<std::string>& drop) {
  std::string out;
  bool skip = false;
  for (std::size_t at = 0; at < eds.size();) {
    std::size_t end = eds.find('\n', at);
    if (end == std::string::npos) end = eds.size();
    const std::string line = eds.substr(at, end - at);
    at = end + 1;
    if (!line.empty() && line[0] == '[') {
      skip = false;
      for (const auto& d : drop) skip = skip || line.rfind("[" + d, 0) == 0;
    }
    if (!skip) out += line + "\n";
  }
  return out;
}
}  // namespace

TEST(Eds, GivenADeviceBuiltFromTheEdsThenItServesEveryObjectWithItsDefaultValue) {
  can::config::EdsDictionary d;
  CHECK_TRUE(can::config::load_eds(kEds, d).ok());
  cantest::TestDrive drive{5};
  const hal::Result<> loaded = cantest::load_dictionary(drive, d);
  CHECK_TEXT(loaded.ok(), loaded.message().c_str());
  LastFrame rec;
  drive.power_on(0, rec);
  CHECK_EQUAL(d.entries.size(), drive.dictionary().size());
  int numbers = 0, strings = 0;
  for (const can::config::EdsEntry& e : d.entries) {
    const co::SdoFrame r = upload(drive, rec, e.index, e.subindex);
    CHECK_TEXT(r.kind == co::SdoFrameKind::kInitUploadResponse, e.section.c_str());
    if (e.index == 0x6041) continue;  // the statusword reports the power state (Switch on disabled, remote)
    if (can::co::type_size(e.data_type) == 0) {
      // VISIBLE_STRING: expedited up to 4 bytes, else its length (the segments are test_can_master_sdo_client's)
      const std::size_t n = r.expedited ? r.len : r.value;
      CHECK_EQUAL_TEXT(e.default_value.size(), n, e.section.c_str());
      ++strings;
      continue;
    }
    const hal::Result<std::uint32_t> want = can::config::default_number(d, e, 5);
    CHECK_TEXT(want.ok(), want.message().c_str());
    CHECK_EQUAL_TEXT(want.value(), r.value, e.section.c_str());
    ++numbers;
  }
  CHECK_EQUAL(2, strings);  // 0x1008, 0x2000
  CHECK_EQUAL(static_cast<int>(d.entries.size()) - 1, numbers + strings);
  CHECK_EQUAL(0x00001005U, upload(drive, rec, 0x1018, 4).value);  // $NODEID+0x00001000
}

TEST(Eds, GivenAnEdsWithoutAnObjectThenTheDeviceDoesNotServeItAndTheMasterStopsThere) {
  const std::string text = without(read_file(kEds), {"6502", "2100", "1A03"});
  const std::string path = tmp.write("lean.eds", text);
  can::config::EdsDictionary d;
  CHECK_TRUE(can::config::load_eds(path, d).ok());
  cantest::TestDrive drive{1};
  CHECK_TRUE(cantest::load_dictionary(drive, d).ok());
  LastFrame rec;
  drive.power_on(0, rec);
  co::SdoFrame r = upload(drive, rec, 0x6502, 0);
  CHECK_TRUE(r.kind == co::SdoFrameKind::kAbort);
  CHECK_EQUAL(co::abort_code::kNoObject, r.value);
  CHECK_EQUAL(co::abort_code::kNoObject, upload(drive, rec, 0x1A03, 1).value);
  CHECK_EQUAL(co::abort_code::kNoSubindex, upload(drive, rec, 0x1018, 9).value);
  // 0x2100 cannot be mapped any more: the master's TPDO1 entry is refused with "no object".
  drive.on_frame(co::encode_sdo_request(1, {co::SdoKind::kDownloadRequest, 0x1800, 1, 0x80000181, 4}), 0, rec);
  drive.on_frame(co::encode_sdo_request(1, {co::SdoKind::kDownloadRequest, 0x1A00, 0, 0, 1}), 0, rec);
  drive.on_frame(co::encode_sdo_request(1, {co::SdoKind::kDownloadRequest, 0x1A00, 3, 0x21000010, 4}), 0, rec);
  CHECK_TRUE(co::decode_sdo_frame(rec.last, true, r) == co::Status::kOk);
  CHECK_EQUAL(co::abort_code::kNoObject, r.value);
  // The objects still there answer as before.
  CHECK_EQUAL(0x00020192U, upload(drive, rec, 0x1000, 0).value);
  // The master's start-up check names what is missing before anything is sent.
  const hal::Result<> checked = can::config::check_plan(d, can::master::make_config_plan(can::master::DriveConfig{}));
  CHECK_FALSE(checked.ok());
  STRCMP_EQUAL("[6502sub0] or [6502]", checked.error().field.c_str());
  STRCMP_EQUAL("no such section: the master reads 0x6502:00 (the supported modes)", checked.error().reason.c_str());
}

TEST(Eds, GivenAnEdsWithOtherDefaultsThenTheDeviceIsThatDrive) {
  std::string text = read_file(kEds);
  const auto at = text.find("[608Fsub1]");
  const auto dv = text.find("DefaultValue=4096", at);
  CHECK(dv != std::string::npos);
  text.replace(dv, 17, "DefaultValue=131072");
  can::config::EdsDictionary d;
  CHECK_TRUE(can::config::load_eds(tmp.write("other.eds", text), d).ok());
  cantest::TestDrive drive{2};
  CHECK_TRUE(cantest::load_dictionary(drive, d).ok());
  LastFrame rec;
  drive.power_on(0, rec);
  CHECK_EQUAL(131072U, upload(drive, rec, 0x608F, 1).value);
  CHECK_EQUAL(131072U, drive.factor_group().encoder_increments);
  // A DefaultValue that is no number is an error naming the file, the section and the key.
  const std::string bad = tmp.write("bad_default.eds", "[1017]\nDataType=0x0006\nAccessType=rw\nDefaultValue=often\n");
  CHECK_TRUE(can::config::load_eds(bad, d).ok());
  const hal::Result<> refused = cantest::load_dictionary(drive, d);
  CHECK_FALSE(refused.ok());
  STRCMP_EQUAL(bad.c_str(), refused.error().file.c_str());
  STRCMP_EQUAL("[1017] DefaultValue", refused.error().field.c_str());
  STRCMP_EQUAL("'often': not a number of 2 bytes (not a number)", refused.error().reason.c_str());
  const std::string big = tmp.write("big_default.eds", "[1017]\nDataType=0x0006\nAccessType=rw\nDefaultValue=70000\n");
  CHECK_TRUE(can::config::load_eds(big, d).ok());
  CHECK_FALSE(cantest::load_dictionary(drive, d).ok());
}

// CiA 306's numbers, $NODEID terms, 64-bit values, CompactSubObj, ObjFlags, a DCF's values and its
// commissioning section, each read as the standard says; mistakes name file, section and key.
TEST(Eds, GivenCia306NumbersThenDecimalHexOctalNodeIdAnd64BitAreRead) {
  const std::string text =
      "[DeviceInfo]\nVendorNumber=0x000000FB\nNrOfRXPDO=2\nNrOfTXPDO=0x4\nBaudRate_500=1\nBaudRate_1000=0\n"
      "[DeviceComissioning]\nNodeID=0x05\nBaudrate=500\n"
      "[1014]\nDataType=0x0007\nAccessType=ro\nDefaultValue=$NODEID+0x80\n"
      "[1400sub1]\nDataType=0x0007\nAccessType=rw\nDefaultValue=0x200 + $NodeID\nParameterValue=$NODEID+0x80000200\n"
      "[2000]\nDataType=0x0005\nAccessType=rw\nDefaultValue=010\nPDOMapping=0x1\nObjFlags=0x3\n"
      "[2001]\nDataType=0x0003\nAccessType=rw\nDefaultValue=-32768\n"
      "[2002]\nDataType=0x001B\nAccessType=ro\nDefaultValue=0xFFFFFFFFFFFFFFFF\n"
      "[2003]\nDataType=0x0015\nAccessType=ro\nDefaultValue=-1\n"
      "[2004]\nDataType=0x0007\nAccessType=ro\n"
      "[2005]\nDataType=0x0008\nAccessType=rw\nDefaultValue=1.5\n"
      "[2006]\nObjectType=0x8\nDataType=0x0006\nAccessType=rw\nPDOMapping=1\nCompactSubObj=3\nDefaultValue=7\n"
      "[2006Value]\nNrOfEntries=1\n2=0x22\n"
      "[2006Name]\nNrOfEntries=1\n1=first\n";
  can::config::EdsDictionary d;
  const hal::Result<> r = can::config::load_eds(tmp.write("cia306.dcf", text), d);
  CHECK_TEXT(r.ok(), r.message().c_str());
  CHECK_TRUE(d.dcf);
  CHECK_EQUAL(5, d.node_id);
  CHECK_EQUAL(500000U, d.bitrate);
  CHECK_EQUAL(0xFBU, d.vendor);
  CHECK_EQUAL(2, d.rx_pdos);
  CHECK_EQUAL(4, d.tx_pdos);
  CHECK_TRUE(d.supports_bitrate(500000));
  CHECK_FALSE(d.supports_bitrate(1000000));
  CHECK_FALSE(d.supports_bitrate(250000));  // not listed: not declared
  const auto value = [&](std::uint16_t i, std::uint8_t s) { return can::config::default_value(d, *d.find(i, s), 5).value(); };
  CHECK_EQUAL(0x85U, value(0x1014, 0));
  CHECK_EQUAL(0x205U, value(0x1400, 1));
  CHECK_EQUAL(0x80000205U, can::config::configured_value(d, *d.find(0x1400, 1), 5).value());
  CHECK_EQUAL(8U, value(0x2000, 0));  // octal
  CHECK_TRUE(d.find(0x2000, 0)->pdo_mapping);
  CHECK_EQUAL(3, d.find(0x2000, 0)->obj_flags);
  CHECK_EQUAL(0x8000U, value(0x2001, 0));  // two's complement in 16 bits
  CHECK_TRUE(value(0x2002, 0) == 0xFFFFFFFFFFFFFFFFULL);
  CHECK_TRUE(value(0x2003, 0) == 0xFFFFFFFFFFFFFFFFULL);
  CHECK_FALSE(d.find(0x2004, 0)->has_default);
  CHECK_EQUAL(0U, value(0x2004, 0));  // no DefaultValue: 0
  CHECK_EQUAL(0x3FC00000U, value(0x2005, 0));  // 1.5f
  // CompactSubObj=3: sub 0 = 3 (u8 ro), subs 1..3 of the main section's type, values from [2006Value].
  CHECK_EQUAL(3U, value(0x2006, 0));
  CHECK_EQUAL(0x0005, d.find(0x2006, 0)->data_type);
  CHECK_TRUE(d.find(0x2006, 0)->access == co::Access::kRo);
  CHECK_EQUAL(7U, value(0x2006, 1));
  CHECK_EQUAL(0x22U, value(0x2006, 2));
  CHECK_EQUAL(0x0006, d.find(0x2006, 3)->data_type);
  CHECK_TRUE(d.find(0x2006, 3)->pdo_mapping);
  STRCMP_EQUAL("first", d.find(0x2006, 1)->name.c_str());
  CHECK(d.find(0x2006, 4) == nullptr);
  // A 64-bit value where 32 bits are read is an error, not a truncation.
  CHECK_FALSE(can::config::default_number(d, *d.find(0x2002, 0), 5).ok());

  // Mistakes: each names the file, the section and the key.
  struct Row { std::string text; const char* field; const char* reason; };
  const Row rows[] = {
      {"[2000]\nDataType=0x0005\nAccessType=rw\nPDOMapping=2\n", "[2000] PDOMapping", "not 0 or 1: '2'"},
      {"[2000]\nDataType=0x0005\nAccessType=rw\nObjFlags=x\n", "[2000] ObjFlags", "not a number of 8 bits: 'x'"},
      {"[2006]\nObjectType=0x8\nDataType=0x0006\nAccessType=rw\nCompactSubObj=many\n", "[2006] CompactSubObj",
       "not a number of sub-indices 0..254: 'many'"},
      {"[DeviceComissioning]\nNodeID=200\n", "[DeviceComissioning] NodeID", "not a node id 1..127: 200"},
      {"[DeviceComissioning]\nBaudrate=100\n", "[DeviceComissioning] Baudrate", "100 kbit/s: not a CiA 301 bit rate"},
      {"[DeviceInfo]\nNrOfRXPDO=four\n", "[DeviceInfo] NrOfRXPDO", "not a number: 'four'"},
  };
  for (const Row& row : rows) {
    const std::string p = tmp.write("bad.eds", row.text);
    const hal::Result<> bad = can::config::load_eds(p, d);
    CHECK_FALSE(bad.ok());
    STRCMP_EQUAL(p.c_str(), bad.error().file.c_str());
    STRCMP_EQUAL(row.field, bad.error().field.c_str());
    STRCMP_EQUAL(row.reason, bad.error().reason.c_str());
  }
  // Values that are none: named at the key they came from.
  const std::string p = tmp.write("values.eds",
                                  "[2000]\nDataType=0x0005\nAccessType=rw\nDefaultValue=256\n"
                                  "[2001]\nDataType=0x0005\nAccessType=rw\nDefaultValue=09\n"
                                  "[2002]\nDataType=0x0007\nAccessType=rw\nDefaultValue=$NODEID+$NODEID\n"
                                  "[2003]\nDataType=0x0007\nAccessType=rw\nDefaultValue=-1\n"
                                  "[2004]\nObjectType=0x8\nDataType=0x0005\nAccessType=rw\nCompactSubObj=1\n"
                                  "[2004Value]\n1=0x1FF\n");
  CHECK_TRUE(can::config::load_eds(p, d).ok());
  const struct { std::uint16_t index; std::uint8_t sub; const char* field; const char* reason; } values[] = {
      {0x2000, 0, "[2000] DefaultValue", "'256': not a number of 1 bytes (too large)"},
      {0x2001, 0, "[2001] DefaultValue", "'09': not a number of 1 bytes (not a number)"},  // 0 prefix: octal
      {0x2002, 0, "[2002] DefaultValue", "'$NODEID+$NODEID': not a number of 4 bytes ($NODEID twice)"},
      {0x2003, 0, "[2003] DefaultValue", "'-1': not a number of 4 bytes (negative)"},
      {0x2004, 1, "[2004Value] 1", "'0x1FF': not a number of 1 bytes (too large)"},
  };
  for (const auto& v : values) {
    const hal::Result<std::uint64_t> got = can::config::default_value(d, *d.find(v.index, v.sub), 1);
    CHECK_FALSE(got.ok());
    STRCMP_EQUAL(v.field, got.error().field.c_str());
    STRCMP_EQUAL(v.reason, got.error().reason.c_str());
  }
}
