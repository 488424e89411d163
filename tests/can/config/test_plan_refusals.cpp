// Every refusal of the plan from the EDS (can/config/src/drive_plan.cpp, eds_check.cpp), each
// produced by a crafted EDS: the shipped EDS (can/eds/ivpf_cia402_drive.eds) with one change, or
// a bus file value the file contradicts, planned as a bus file's drive (mode auto, the standard
// feedback 0x606C, units configure). Given the change, when planned, then the drive is refused and
// the refusal is exactly the documented line (file, [section] key, object, purpose). Table-driven:
// a row per message the planner can give.
#include <cctype>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "can/config/drive_plan.hpp"
#include "can/config/eds.hpp"

#include <CppUTest/TestHarness.h>

namespace co = can::co;

namespace {

std::string shipped_text() {
  std::ifstream f(std::string{IVPF_CAN_DIR} + "/eds/ivpf_cia402_drive.eds");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The line range [begin, end) of section `name` (the header and its keys), or npos.
std::size_t section_begin(const std::string& t, const std::string& name) {
  const std::string head = "[" + name + "]";
  std::size_t p = 0;
  while ((p = t.find(head, p)) != std::string::npos) {
    if (p == 0 || t[p - 1] == '\n') return p;
    p += head.size();
  }
  return std::string::npos;
}
std::size_t section_end(const std::string& t, std::size_t begin) {
  std::size_t p = t.find("\n[", begin);
  return p == std::string::npos ? t.size() : p + 1;
}

// An edit of the EDS text.
using Edit = std::function<void(std::string&)>;

// Section `name` without its keys: removed.
Edit drop(const std::string& name) {
  return [name](std::string& t) {
    const std::size_t b = section_begin(t, name);
    if (b == std::string::npos) {
      std::fprintf(stderr, "drop: no section [%s]\n", name.c_str());
      return;
    }
    t.erase(b, section_end(t, b) - b);
  };
}
// `key=value` in section `name` (replaced, or added).
Edit set(const std::string& name, const std::string& key, const std::string& value) {
  return [name, key, value](std::string& t) {
    std::size_t b = section_begin(t, name);
    if (b == std::string::npos) {  // a new section at the end
      if (!t.empty() && t.back() != '\n') t += "\n";
      t += "[" + name + "]\n";
      b = section_begin(t, name);
    }
    const std::size_t e = section_end(t, b);
    std::size_t line = t.find('\n', b) + 1;
    while (line < e) {
      const std::size_t next = t.find('\n', line);
      const std::string l = t.substr(line, next - line);
      if (l.rfind(key + "=", 0) == 0) {
        t.replace(line, next - line, key + "=" + value);
        return;
      }
      line = next + 1;
    }
    t.insert(e, key + "=" + value + "\n");
  };
}
// A new variable `index` (hex, 4 digits) of `data_type` with `access` and a DCF ParameterValue.
Edit add_variable(const std::string& index, const std::string& data_type, const std::string& access,
                  const std::string& parameter) {
  return [=](std::string& t) {
    for (const Edit& e : {set(index, "ParameterName", "crafted " + index), set(index, "ObjectType", "0x7"),
                          set(index, "DataType", data_type), set(index, "AccessType", access),
                          set(index, "DefaultValue", "0"), set(index, "PDOMapping", "0"),
                          set(index, "ParameterValue", parameter)}) {
      e(t);
    }
  };
}

struct Row {
  const char* what;
  std::vector<Edit> edits;
  std::function<void(can::master::DriveConfig&, can::config::PlanRequest&)> bus;  // the bus file's side
  const char* message;  // one of the refusals, exactly
};

void no_bus_change(can::master::DriveConfig&, can::config::PlanRequest&) {}

can::config::DrivePlan plan_of(const std::string& text, const Row* row, const char* name, std::string& load_error) {
  can::config::EdsDictionary d;
  const hal::Result<> r = can::config::load_eds_text(name, text.c_str(), d);
  if (!r) load_error = r.message();
  can::master::DriveConfig c;
  c.node = 1;
  can::config::PlanRequest req;
  req.bitrate = 1000000;
  if (row != nullptr && row->bus) row->bus(c, req);
  return can::config::plan_drive(d, c, req);
}

std::string all_problems(const can::config::DrivePlan& p) {
  std::string s;
  for (const hal::Error& e : p.problems) s += "  " + e.message() + "\n";
  return s;
}

}  // namespace

TEST_GROUP(PlanRefusals){};

TEST(PlanRefusals, GivenTheShippedEdsUnchangedThenTheStandardFeedbackPlanIsAccepted) {
  std::string err;
  const can::config::DrivePlan p = plan_of(shipped_text(), nullptr, "drive.eds", err);
  STRCMP_EQUAL("", err.c_str());
  CHECK_TEXT(p.accepted(), all_problems(p).c_str());
  CHECK_TRUE(p.cfg.mode == can::master::OperatingMode::kCyclicSyncVelocity);
  CHECK_TRUE(p.cfg.velocity_feedback == can::master::VelocityFeedback::kVelocityActual);
}

TEST(PlanRefusals, GivenOneCraftedChangePerRefusalThenEachIsRefusedWithItsExactMessage) {
  using Cfg = can::master::DriveConfig;
  using Req = can::config::PlanRequest;
  const std::vector<Row> rows = {
      // --- the mode (choose_mode) ---
      {"no mode in 0x6502", {set("6502", "DefaultValue", "0x00000001")}, no_bus_change,
       "drive.eds: [6502] DefaultValue: no mode the master drives (cyclic synchronous velocity (9): 0x6502 is "
       "0x00000001, without bit 8; cyclic synchronous position (8): 0x6502 is 0x00000001, without bit 7; "
       "interpolated position (7): 0x6502 is 0x00000001, without bit 6; profile velocity (3): 0x6502 is 0x00000001, "
       "without bit 2)"},
      {"the target absent", {drop("60FF")}, no_bus_change,
       "drive.eds: [6502] DefaultValue: no mode the master drives (cyclic synchronous velocity (9): 0x60FF:00 absent; "
       "cyclic synchronous position (8): 0x607A:00 absent; interpolated position (7): 0x6502 is 0x00000184, without "
       "bit 6; profile velocity (3): 0x60FF:00 absent)"},
      {"the target not mappable", {set("60FF", "PDOMapping", "0")}, [](Cfg&, Req& r) { r.modes = {can::master::OperatingMode::kCyclicSyncVelocity}; },
       "drive.eds: [6502] DefaultValue: no mode the master drives (cyclic synchronous velocity (9): 0x60FF:00 not "
       "mappable ([60FF] PDOMapping=0))"},
      {"the target 16 bits", {set("60FF", "DataType", "0x0003")}, [](Cfg&, Req& r) { r.modes = {can::master::OperatingMode::kCyclicSyncVelocity}; },
       "drive.eds: [6502] DefaultValue: no mode the master drives (cyclic synchronous velocity (9): 0x60FF:00 is 16 "
       "bits, not 32)"},
      {"the target read-only", {set("60FF", "AccessType", "ro")}, [](Cfg&, Req& r) { r.modes = {can::master::OperatingMode::kCyclicSyncVelocity}; },
       "drive.eds: [6502] DefaultValue: no mode the master drives (cyclic synchronous velocity (9): 0x60FF:00 not "
       "writable)"},
      {"a forced mode without 0x6502's bit", {}, [](Cfg&, Req& r) { r.modes = {can::master::OperatingMode::kInterpolatedPosition}; },
       "drive.eds: [6502] DefaultValue: no mode the master drives (interpolated position (7): 0x6502 is 0x00000184, "
       "without bit 6)"},
      // --- the feedback (choose_feedback) ---
      {"one transmit PDO", {drop("1801"), drop("1801sub0"), drop("1801sub1"), drop("1801sub2")}, no_bus_change,
       "drive.eds: [1801]: no such section: the master needs a second transmit PDO for 0x606C (the velocity "
       "feedback)"},
      // --- the optional objects (choose_optional) ---
      {"product code to check, absent", {drop("1018sub2")}, [](Cfg& c, Req&) { c.product_code = 0x402; },
       "drive.eds: [1018sub2]: no such section: the bus file's product_code is checked in 0x1018:02 (product code)"},
      {"read-only with another value", {set("60C2sub2", "AccessType", "ro"), set("60C2sub2", "DefaultValue", "-2")}, no_bus_change,
       "drive.eds: [60C2sub2] DefaultValue: ro 0x60C2:02 (interpolation period index) holds 0x000000FE, the master "
       "needs 0x000000FD"},
      {"a position unit other than increments (0x60A8)",
       {set("60A8", "ParameterName", "SI unit position"), set("60A8", "ObjectType", "0x7"), set("60A8", "DataType", "0x0007"),
        set("60A8", "AccessType", "ro"), set("60A8", "DefaultValue", "0xFD410000"), set("60A8", "PDOMapping", "0")},
       no_bus_change,
       "drive.eds: [60A8] DefaultValue: ro 0x60A8:00 (SI unit position) holds 0xFD410000, the master needs 0x00B50000"},
      {"read-only, not a number", {set("1014", "DefaultValue", "0x8O")}, no_bus_change,
       "drive.eds: [1014] DefaultValue: '0x8O': not a number of 4 bytes (not a number)"},
      // --- the units (choose_units) ---
      {"a write-only factor object read", {set("608Fsub1", "AccessType", "wo")}, [](Cfg& c, Req&) { c.units = can::master::UnitsPolicy::kRead; },
       "drive.eds: [608Fsub1] AccessType: is wo: the master reads 0x608F:01 (the units)"},
      {"position too coarse", {}, [](Cfg& c, Req&) { c.factor.encoder_increments = 10; },
       "drive.eds: [608F]: units: (0x608F) position coarser than 1e-4 rad per increment"},
      {"a zero in the gear ratio", {}, [](Cfg& c, Req&) { c.factor.gear_shaft_revolutions = 0; },
       "drive.eds: [6091]: units: (0x6091) a zero in the gear ratio"},
      {"a zero in the encoder resolution", {}, [](Cfg& c, Req&) { c.factor.encoder_revolutions = 0; },
       "drive.eds: [608F]: units: (0x608F) a zero in the encoder resolution"},
      {"an unknown velocity unit", {}, [](Cfg& c, Req&) { c.factor.si_unit_velocity = 0xFA110300; },
       "drive.eds: [60A9]: units: (0x60A9) not a velocity unit this master knows (rad, degree or revolution per s or "
       "min, 10^-9..10^3)"},
      {"0x606C too coarse", {}, [](Cfg& c, Req&) { c.factor.si_unit_velocity = 0x00100300; },
       "drive.eds: [60A9]: units: (0x60A9) 0x606C coarser than 1e-3 rad/s per increment"},
      {"a read-only factor value too coarse", {set("608Fsub1", "AccessType", "ro"), set("608Fsub1", "DefaultValue", "10")}, no_bus_change,
       "drive.eds: [608F]: units: (0x608F) position coarser than 1e-4 rad per increment"},
      // --- the device (check_device) ---
      {"a DCF for another node", {set("DeviceComissioning", "NodeID", "2")}, no_bus_change,
       "drive.eds: [DeviceComissioning] NodeID: 2: the bus file gives node 1"},
      {"a DCF at another bit rate", {set("DeviceComissioning", "Baudrate", "500")}, no_bus_change,
       "drive.eds: [DeviceComissioning] Baudrate: 500 kbit/s: the bus runs at 1000000 bit/s"},
      {"a bit rate the drive lacks", {set("DeviceInfo", "BaudRate_1000", "0")}, no_bus_change,
       "drive.eds: [DeviceInfo] BaudRate_1000: not 1: the drive does not declare the bus's 1000000 bit/s"},
      {"another vendor", {}, [](Cfg& c, Req&) { c.vendor_id = 0x000000FB; },
       "drive.eds: [DeviceInfo] VendorNumber: 0x49565046: the bus file's vendor_id is 0x000000FB"},
      {"another product", {}, [](Cfg& c, Req&) { c.product_code = 0x00000099; },
       "drive.eds: [DeviceInfo] ProductNumber: 0x00000402: the bus file's product_code is 0x00000099"},
      // --- a DCF's configured values (dcf_values) ---
      {"a configured value that is no number", {add_variable("2200", "0x0007", "rw", "12ab")}, no_bus_change,
       "drive.eds: [2200] ParameterValue: '12ab': not a number of 4 bytes (not a number)"},
      {"more than 16 configured values",
       [] {
         std::vector<Edit> e;
         for (int i = 0; i < 17; ++i) {
           char idx[8];
           std::snprintf(idx, sizeof idx, "%04X", 0x2200 + i);
           e.push_back(add_variable(idx, "0x0007", "rw", std::to_string(i)));
         }
         return e;
       }(),
       no_bus_change, "drive.eds: [2210] ParameterValue: more than 16 configured values for the master to write"},
      // --- the whole plan (plan_drive) ---
      {"no interpolation period for the SYNC period", {}, [](Cfg& c, Req&) { c.cycle_us = 3333; },
       "drive.eds: no 0x60C2 interpolation period (u8 mantissa x 10^index s) for the SYNC period of 3333 us "
       "(master.sync_period)"},
      {"a plan the master cannot make", {}, [](Cfg& c, Req&) { c.factor.gear_motor_revolutions = 0; },
       "drive.eds: the configuration does not fit the master's plan (units, PDOs or more than 80 steps)"},
      // --- every step against the file (check_plan_all) ---
      {"a written object absent", {drop("6060")}, no_bus_change,
       "drive.eds: [6060sub0] or [6060]: no such section: the master writes 0x6060:00 (the mode of operation)"},
      {"a read object absent", {drop("6061")}, no_bus_change,
       "drive.eds: [6061sub0] or [6061]: no such section: the master reads 0x6061:00 (the check of the mode)"},
      {"a written object read-only", {set("6060", "AccessType", "ro")}, no_bus_change,
       "drive.eds: [6060] AccessType: is ro: the master writes 0x6060:00 (the mode of operation)"},
      {"a written object const", {set("1017", "AccessType", "const")}, no_bus_change,
       "drive.eds: [1017] AccessType: is const: the master writes 0x1017:00 (the drive's heartbeat, which the master "
       "watches)"},
      {"a written object refusing downloads", {set("6060", "ObjFlags", "1")}, no_bus_change,
       "drive.eds: [6060] ObjFlags: refuses a write on download: the master writes 0x6060:00 (the mode of operation)"},
      {"a read object write-only", {set("6061", "AccessType", "wo")}, no_bus_change,
       "drive.eds: [6061] AccessType: is wo: the master reads 0x6061:00 (the check of the mode)"},
      {"a written object of another size", {set("6060", "DataType", "0x0006")}, no_bus_change,
       "drive.eds: [6060] DataType: is 0x0006 (2 bytes): the master writes 1 bytes to 0x6060:00 (the mode of "
       "operation)"},
      {"a mapped object absent", {drop("6064")}, no_bus_change,
       "drive.eds: [6064]: no such section: the master maps 0x6064:00 into 0x1A00:02 (the position feedback)"},
      {"a mapped object not mappable", {set("6041", "PDOMapping", "0")}, no_bus_change,
       "drive.eds: [6041] PDOMapping: is 0: the master maps 0x6041:00 into 0x1A00:01 (the statusword feedback)"},
      {"a mapped object of another length", {set("6064", "DataType", "0x0003")}, no_bus_change,
       "drive.eds: [6064] DataType: is 16 bits: the master maps 32 bits of 0x6064:00"},
  };
  const std::string base = shipped_text();
  int produced = 0;
  for (const Row& row : rows) {
    std::string text = base;
    for (const Edit& e : row.edits) e(text);
    std::string err;
    const can::config::DrivePlan p = plan_of(text, &row, "drive.eds", err);
    const std::string label = std::string{row.what} + (err.empty() ? "" : " (load: " + err + ")") + ": got\n" + all_problems(p);
    CHECK_TEXT(!p.accepted(), label.c_str());
    bool found = false;
    for (const hal::Error& e : p.problems) found = found || e.message() == row.message;
    CHECK_TEXT(found, (label + "  want\n  " + row.message).c_str());
    produced += found ? 1 : 0;
  }
  CHECK_EQUAL(static_cast<int>(rows.size()), produced);
  std::printf("\nplan refusals: %d of %d produced, each with its exact message\n", produced, static_cast<int>(rows.size()));
}
