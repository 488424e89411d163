// Real drives' EDS/DCF files (../shared/eds: maxon EPOS4 Module 50/5, ZeroErr eDriver, Pilz PRBT's
// DCF, ros2_canopen's CiA 402 test slave) through the reader and the plan from the EDS: each is
// read to the letter of CiA 306, and its offline plan is accepted with the mode the master will use.
// The expected values are the files' own (read with another INI reader) and CiA 402's 0x6502 bits.
// Where the folder is absent the tests print a loud SKIPPED line and ctest reports them skipped.
#include <cstdio>
#include <filesystem>
#include <string>

#include "can/config/drive_plan.hpp"
#include "can/config/eds.hpp"
#include "device_rig.hpp"

#include <CppUTest/TestHarness.h>

namespace co = can::co;
using can::master::ObjectUse;
using can::master::OperatingMode;
using can::master::Optional;

namespace {

const std::string kDir = IVPF_REAL_EDS_DIR;

bool present() { return cantest::real_eds_present(kDir); }

can::config::EdsDictionary load(const std::string& name) {
  can::config::EdsDictionary d;
  const hal::Result<> r = can::config::load_eds(kDir + "/" + name, d);
  CHECK_TEXT(r.ok(), r.message().c_str());
  return d;
}

// The bus file's defaults (can/bus/default.yml without its 0x2100 request) for node `node`.
can::master::DriveConfig bus_defaults(std::uint8_t node) {
  can::master::DriveConfig c;
  c.node = node;
  return c;
}

can::config::DrivePlan plan(const can::config::EdsDictionary& d, std::uint8_t node, std::uint32_t bitrate = 1000000) {
  can::config::PlanRequest req;
  req.bitrate = bitrate;
  return can::config::plan_drive(d, bus_defaults(node), req);
}

std::string problems(const can::config::DrivePlan& p) {
  std::string s;
  for (const hal::Error& e : p.problems) s += e.message() + "\n";
  return s;
}

bool has_note(const can::config::DrivePlan& p, const std::string& text) {
  for (const std::string& n : p.notes) {
    if (n.find(text) != std::string::npos) return true;
  }
  return false;
}

// The plan's step (index, sub), or null.
const can::master::ConfigStep* step(const can::config::DrivePlan& p, co::SdoKind kind, std::uint16_t index, std::uint8_t sub) {
  for (int i = 0; i < p.plan.count; ++i) {
    const can::master::ConfigStep& st = p.plan.steps[static_cast<std::size_t>(i)];
    if (st.kind == kind && st.index == index && st.subindex == sub) return &st;
  }
  return nullptr;
}
const can::master::ConfigStep* write_of(const can::config::DrivePlan& p, std::uint16_t index, std::uint8_t sub) {
  return step(p, co::SdoKind::kDownloadRequest, index, sub);
}

// Every numeric DefaultValue and ParameterValue of the file is a value (CiA 306's numbers).
void every_value_reads(const can::config::EdsDictionary& d) {
  int numbers = 0;
  for (const can::config::EdsEntry& e : d.entries) {
    if (co::type_size(e.data_type) == 0) continue;
    const hal::Result<std::uint64_t> v = can::config::default_value(d, e, 5);
    CHECK_TEXT(v.ok(), v.message().c_str());
    const hal::Result<std::uint64_t> c = can::config::configured_value(d, e, 5);
    CHECK_TEXT(c.ok(), c.message().c_str());
    ++numbers;
  }
  CHECK(numbers > 50);
}

}  // namespace

TEST_GROUP(RealDrives){};

TEST(RealDrives, GivenTheMaxonEpos4ThenItIsReadAndPlannedInCyclicSynchronousVelocity) {
  if (!present()) return;
  const can::config::EdsDictionary d = load("maxon_epos4_module_50-5.eds");
  every_value_reads(d);
  CHECK_FALSE(d.dcf);
  CHECK_EQUAL(0xFBU, d.vendor);           // [DeviceInfo] VendorNumber=0x000000FB
  CHECK_EQUAL(0x61500000U, d.product);    // ProductNumber
  CHECK_EQUAL(4, d.rx_pdos);
  CHECK_EQUAL(4, d.tx_pdos);
  CHECK_FALSE(d.supports_bitrate(10000));  // BaudRate_10=0
  CHECK_TRUE(d.supports_bitrate(800000));
  // "$NODEID+0x40000180" (TPDO1's COB-ID, RTR not allowed) for node 3; "0x001" is 1.
  CHECK_EQUAL(0x40000183U, can::config::default_value(d, *d.find(0x1800, 1), 3).value());
  CHECK_EQUAL(1U, can::config::default_value(d, *d.find(0x6060, 0), 3).value());
  CHECK_EQUAL(0x1B, d.find(0x2100, 1)->data_type);  // 0x2100 is "additional identity" (a 64-bit serial), not velocity
  CHECK_EQUAL(1, d.find(0x6040, 0)->obj_flags);
  CHECK_FALSE(d.find(0x6502, 0)->has_default);

  const can::config::DrivePlan p = plan(d, 3);
  CHECK_TEXT(p.accepted(), problems(p).c_str());
  CHECK_TRUE(p.cfg.mode == OperatingMode::kCyclicSyncVelocity);
  CHECK_TRUE(has_note(p, "0x6502 has no DefaultValue: its bit 8 is checked at bring-up"));
  CHECK_EQUAL(0x100U, step(p, co::SdoKind::kUploadRequest, 0x6502, 0)->value);
  // Feedback from standard objects: TPDO1 0x6041 + 0x6064, TPDO2 0x606C + 0x603F.
  CHECK_EQUAL(0x60410010U, write_of(p, 0x1A00, 1)->value);
  CHECK_EQUAL(0x60640020U, write_of(p, 0x1A00, 2)->value);
  CHECK(write_of(p, 0x1A00, 3) == nullptr);
  CHECK_EQUAL(0x606C0020U, write_of(p, 0x1A01, 1)->value);
  CHECK_EQUAL(0x603F0010U, write_of(p, 0x1A01, 2)->value);
  CHECK_EQUAL(0x60FF0020U, write_of(p, 0x1600, 2)->value);
  // No 0x1006, 0x1029, 0x608F, 0x6091: skipped; 0x1014 is ro: checked; 0x60A9 rw: written.
  CHECK(write_of(p, 0x1006, 0) == nullptr);
  CHECK(write_of(p, 0x1029, 1) == nullptr);
  CHECK_TRUE(p.cfg.optional[static_cast<std::size_t>(Optional::kEmcyCobId)] == ObjectUse::kCheck);
  CHECK_EQUAL(0x83U, step(p, co::SdoKind::kUploadRequest, 0x1014, 0)->value);
  CHECK(write_of(p, 0x608F, 1) == nullptr);
  CHECK_EQUAL(0xFA100300U, write_of(p, 0x60A9, 0)->value);
  CHECK_TRUE(has_note(p, "0x1006:00 (communication cycle period) absent: skipped"));
  // Its 0x605A and 0x6007 are rw: the bus file's reactions are written.
  CHECK_EQUAL(2U, write_of(p, 0x605A, 0)->value);
  CHECK_EQUAL(1U, write_of(p, 0x6007, 0)->value);
  // At 10 kbit/s it is refused by name.
  const can::config::DrivePlan slow = plan(d, 3, 10000);
  CHECK_FALSE(slow.accepted());
  STRCMP_CONTAINS("[DeviceInfo] BaudRate_10: not 1", problems(slow).c_str());
}

TEST(RealDrives, GivenTheZeroErrEDriverThenItIsPlannedInCyclicSynchronousVelocityAtOneMegabitOnly) {
  if (!present()) return;
  const can::config::EdsDictionary d = load("zeroerr_driver_v1.5.eds");
  every_value_reads(d);
  CHECK_EQUAL(0x5A65726FU, d.vendor);
  CHECK_EQUAL(909U, can::config::default_value(d, *d.find(0x6502, 0), 1).value());  // pp, pv, tq, csp, csv, cst
  CHECK_EQUAL(0x80000302U, can::config::default_value(d, *d.find(0x1401, 1), 2).value());  // "$NodeID+0x80000300"
  const can::config::DrivePlan p = plan(d, 2);
  CHECK_TEXT(p.accepted(), problems(p).c_str());
  CHECK_TRUE(p.cfg.mode == OperatingMode::kCyclicSyncVelocity);
  CHECK_EQUAL(9U, write_of(p, 0x6060, 0)->value);
  CHECK_EQUAL(4000U, write_of(p, 0x1006, 0)->value);  // it has 0x1006 (rw)
  CHECK(write_of(p, 0x605A, 0) == nullptr);           // no 0x605A, 0x6007: skipped with a note
  CHECK(write_of(p, 0x6007, 0) == nullptr);
  CHECK_TRUE(has_note(p, "0x605A:00 (quick stop option) absent: skipped"));
  CHECK_TRUE(has_note(p, "0x608F:01 absent: the bus file's encoder_increments 0x00010000 is the drive's"));
  CHECK_EQUAL(0x82U, step(p, co::SdoKind::kUploadRequest, 0x1014, 0)->value);  // ro "$NodeID+0x80"
  const can::config::DrivePlan slow = plan(d, 2, 500000);
  CHECK_FALSE(slow.accepted());
  STRCMP_CONTAINS("[DeviceInfo] BaudRate_500: not 1: the drive does not declare the bus's 500000 bit/s", problems(slow).c_str());
}

TEST(RealDrives, GivenTheRos2CanopenSlaveThenItIsPlannedInCyclicSynchronousPosition) {
  if (!present()) return;
  const can::config::EdsDictionary d = load("ros2_canopen_cia402_slave.eds");
  every_value_reads(d);
  CHECK_EQUAL(0x555U, d.vendor);
  CHECK_EQUAL(0xFFFF0192U, can::config::default_value(d, *d.find(0x1000, 0), 1).value());  // profile 402 = 0x192
  CHECK_EQUAL(0xA5U, can::config::default_value(d, *d.find(0x6502, 0), 1).value());        // pp, pv, hm, csp
  const can::config::DrivePlan p = plan(d, 1);
  CHECK_TEXT(p.accepted(), problems(p).c_str());
  // No CSV (bit 8 clear): cyclic synchronous position, the master's set-point into 0x607A.
  CHECK_TRUE(p.cfg.mode == OperatingMode::kCyclicSyncPosition);
  CHECK_TRUE(has_note(p, "not cyclic synchronous velocity (9): 0x6502 is 0x000000A5, without bit 8"));
  CHECK_EQUAL(8U, write_of(p, 0x6060, 0)->value);
  CHECK_EQUAL(0x607A0020U, write_of(p, 0x1600, 2)->value);
  CHECK_EQUAL(0x80U, step(p, co::SdoKind::kUploadRequest, 0x6502, 0)->value);
  // The following error window (rw) from the bus file's 0.05 rad in its increments:
  // 0.05 / (2 pi / (65536 x 100)) = 52151.9.
  CHECK_EQUAL(52152U, write_of(p, 0x6065, 0)->value);
  // Its 0x1014 is rw: still only checked (the master listens at 0x80 + node).
  CHECK_EQUAL(0x81U, step(p, co::SdoKind::kUploadRequest, 0x1014, 0)->value);
  CHECK(write_of(p, 0x1014, 0) == nullptr);
  CHECK_EQUAL(0U, write_of(p, 0x1029, 1)->value);
  // 0x608F:2 is ro: read, not written; 0x608F:1 rw: written; no 0x6091, 0x60A9.
  CHECK(write_of(p, 0x608F, 2) == nullptr);
  CHECK(step(p, co::SdoKind::kUploadRequest, 0x608F, 2) != nullptr);
  CHECK_EQUAL(65536U, write_of(p, 0x608F, 1)->value);
  CHECK(write_of(p, 0x60A9, 0) == nullptr);
  CHECK_TRUE(has_note(p, "TPDO2 without the error code: 0x603F:00 absent"));
}

TEST(RealDrives, GivenThePilzPrbtDcfThenItIsPlannedInInterpolatedPositionWithItsConfiguredValues) {
  if (!present()) return;
  const can::config::EdsDictionary d = load("pilz_prbt_0_1.dcf");
  every_value_reads(d);
  CHECK_TRUE(d.dcf);
  CHECK_EQUAL(2, d.rx_pdos);  // NrOfRXPDO=2
  CHECK_EQUAL(0x43U, can::config::default_value(d, *d.find(0x6502, 0), 1).value());  // pp, vl, ip
  CHECK_EQUAL(0x60420010U, can::config::configured_value(d, *d.find(0x1600, 2), 1).value());
  CHECK_EQUAL(0x60C10120U, can::config::default_value(d, *d.find(0x1600, 2), 1).value());
  CHECK_EQUAL(0x204U, can::config::configured_value(d, *d.find(0x1400, 1), 4).value());  // "$NODEID+0x200"
  CHECK_EQUAL(0x84U, can::config::default_value(d, *d.find(0x1014, 0), 4).value());      // "$NodeID + 0x80"
  const can::config::DrivePlan p = plan(d, 4);
  CHECK_TEXT(p.accepted(), problems(p).c_str());
  // No CSV, no CSP (0x6502 bits 8 and 7 clear), no 0x60FF: interpolated position into 0x60C1:01.
  CHECK_TRUE(p.cfg.mode == OperatingMode::kInterpolatedPosition);
  CHECK_TRUE(has_note(p, "not cyclic synchronous velocity (9): 0x6502 is 0x00000043, without bit 8"));
  CHECK_TRUE(has_note(p, "not cyclic synchronous position (8): 0x6502 is 0x00000043, without bit 7"));
  CHECK_EQUAL(7U, write_of(p, 0x6060, 0)->value);
  CHECK_EQUAL(0x60C10120U, write_of(p, 0x1600, 2)->value);
  CHECK_EQUAL(0x40U, step(p, co::SdoKind::kUploadRequest, 0x6502, 0)->value);
  // Two RPDOs: RPDO2 disabled, no 0x1402/0x1403 written. TPDO2 carries 0x606C (no 0x603F here).
  CHECK_EQUAL(0x80000304U, write_of(p, 0x1401, 1)->value);
  CHECK(write_of(p, 0x1402, 1) == nullptr);
  CHECK_EQUAL(0x606C0020U, write_of(p, 0x1A01, 1)->value);
  CHECK(write_of(p, 0x1A01, 2) == nullptr);
  // 0x60C2: 4 ms = 4 x 10^-3 s written (rw), superseding the DCF's 10 ms; 0x6098 is const: not written;
  // 0x60C0 (rw) and 0x2060:02 (rw) get the DCF's values.
  CHECK_EQUAL(4U, write_of(p, 0x60C2, 1)->value);
  CHECK_TRUE(has_note(p, "0x60C2:01 ParameterValue 10: superseded by the master's own configuration"));
  CHECK(write_of(p, 0x6098, 0) == nullptr);
  CHECK_EQUAL(0U, write_of(p, 0x60C0, 0)->value);
  CHECK_EQUAL(2, write_of(p, 0x60C0, 0)->size);
  CHECK(write_of(p, 0x2060, 2) != nullptr);
  CHECK(write_of(p, 0x2060, 1) == nullptr);  // ro
  // Forced to cyclic synchronous velocity, it is refused by name.
  can::config::PlanRequest csv;
  csv.modes = {OperatingMode::kCyclicSyncVelocity};
  const can::config::DrivePlan refused = can::config::plan_drive(d, bus_defaults(4), csv);
  CHECK_FALSE(refused.accepted());
  STRCMP_CONTAINS("pilz_prbt_0_1.dcf: [6502] DefaultValue: no mode the master drives (cyclic synchronous velocity (9): "
                  "0x6502 is 0x00000043, without bit 8)",
                  problems(refused).c_str());
}

TEST(RealDrives, GivenEveryFileThenThePlanIsCheckedBeforeAnyFrameAndEveryStepFitsTheFile) {
  if (!present()) return;
  const char* const files[] = {"maxon_epos4_module_50-5.eds", "zeroerr_driver_v1.5.eds", "pilz_prbt_0_1.dcf",
                               "ros2_canopen_cia402_slave.eds"};
  for (const char* f : files) {
    const can::config::EdsDictionary d = load(f);
    const can::config::DrivePlan p = plan(d, 1);
    CHECK_TEXT(p.accepted(), (std::string{f} + ": " + problems(p)).c_str());
    // Independently of plan_drive: every write is to a writable object of the size written.
    for (int i = 0; i < p.plan.count; ++i) {
      const can::master::ConfigStep& st = p.plan.steps[static_cast<std::size_t>(i)];
      const can::config::EdsEntry* e = d.find(st.index, st.subindex);
      CHECK_TEXT(e != nullptr, (std::string{f} + ": " + can::config::describe(st)).c_str());
      if (st.kind == co::SdoKind::kDownloadRequest) {
        CHECK_TEXT(e->access != co::Access::kRo && e->access != co::Access::kConst, can::config::describe(st).c_str());
        CHECK_EQUAL(co::type_size(e->data_type), st.size);
      }
    }
    CHECK(p.plan.count > 30);
    CHECK(p.plan.count <= can::master::kMaxConfigSteps);
  }
}
