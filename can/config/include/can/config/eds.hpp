#pragma once
// can::config's EDS/DCF reader (CiA 306): the object dictionary of a drive as its electronic data
// sheet describes it, parsed with inih; the check that the master's configuration of a drive fits
// it; and the dictionary a can::device slave serves from it. Start-up only: it allocates and
// returns hal::Result (no exceptions); errors name the file, the section and the key.
//
// What is read, after CiA 306:
//   - object sections [IIII] and [IIIIsubS] (hex, any case); ObjectType 0x7 VAR, 0x8 ARRAY, 0x9 RECORD
//     (the sub-objects follow), DataType, AccessType (ro wo rw rwr rww const), PDOMapping (a number),
//     DefaultValue, ParameterValue (a DCF's configured value), ObjFlags (bit 0: refuse write on
//     download, bit 1: refuse read on scan), ParameterName;
//   - CompactSubObj=n on an ARRAY/RECORD: sub-indices 1..n with the main section's DataType,
//     AccessType and PDOMapping, sub-index 0 UNSIGNED8 ro = n, values from [IIIIValue], names from
//     [IIIIName];
//   - numbers in decimal, 0x hexadecimal or 0 octal, negative for signed types, up to 64 bits, and
//     $NODEID terms added to them ("$NODEID+0x180", "0x180 + $NodeID"); REAL32/REAL64 as decimals;
//   - [DeviceInfo] VendorNumber, ProductNumber, NrOfRXPDO, NrOfTXPDO, BaudRate_*; a DCF's
//     [DeviceComissioning] NodeID and Baudrate (kbit/s).
#include <cstdint>
#include <string>
#include <vector>

#include "can/device/cia402_slave.hpp"
#include "can/master/master.hpp"
#include "hal/base/result.hpp"

namespace can::config {

struct EdsEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint16_t data_type = 0;  // CiA 301 type index: 0x0005 UNSIGNED8, 0x0007 UNSIGNED32, ...
  co::Access access = co::Access::kRo;
  bool pdo_mapping = false;
  std::uint8_t obj_flags = 0;   // CiA 306 ObjFlags: bit 0 refuse write on download, bit 1 refuse read on scan
  bool has_default = false;     // a non-empty DefaultValue (without one a number is 0, a string empty)
  bool has_parameter = false;   // a non-empty ParameterValue (DCF)
  std::string default_value;
  std::string parameter_value;
  std::string name;             // ParameterName
  std::string section;          // "1A00sub3", "6060": where it came from
  std::string value_key = "DefaultValue";  // the key default_value came from ("1" of [1003Value]: CompactSubObj)
  std::string value_section;               // its section when not `section` ("1003Value")
};

struct EdsDictionary {
  std::string file;
  std::vector<EdsEntry> entries;
  bool dcf = false;               // a [DeviceComissioning] section or a ParameterValue
  std::uint8_t node_id = 0;       // [DeviceComissioning] NodeID; 0: not given
  std::uint32_t bitrate = 0;      // [DeviceComissioning] Baudrate in bit/s; 0: not given
  std::uint32_t vendor = 0;       // [DeviceInfo] VendorNumber (has_vendor)
  std::uint32_t product = 0;      // [DeviceInfo] ProductNumber (has_product)
  bool has_vendor = false;
  bool has_product = false;
  int rx_pdos = -1;               // [DeviceInfo] NrOfRXPDO; -1: not given
  int tx_pdos = -1;               // [DeviceInfo] NrOfTXPDO
  std::uint32_t bitrates = 0;     // [DeviceInfo] BaudRate_* = 1, bit k for kBitrates[k]; 0: none given
  [[nodiscard]] const EdsEntry* find(std::uint16_t index, std::uint8_t subindex) const noexcept;
  [[nodiscard]] bool has(std::uint16_t index) const noexcept;  // any sub-index of it
  [[nodiscard]] bool supports_bitrate(std::uint32_t bit_s) const noexcept;
};
// The bit rates of [DeviceInfo] BaudRate_10 .. BaudRate_1000, in bit/s.
inline constexpr std::uint32_t kBitrates[] = {10000, 20000, 50000, 125000, 250000, 500000, 800000, 1000000};

// Reads `path`. On a malformed file the error names the file, the field "[SECTION] KEY" and what
// is wrong, or the file and the line when inih cannot parse one.
hal::Result<> load_eds(const std::string& path, EdsDictionary& out);

// The same from text (e.g. an EDS compiled in); `name` stands for the file in errors.
hal::Result<> load_eds_text(const std::string& name, const char* text, EdsDictionary& out);

// The shipped EDS (can/eds/ivpf_cia402_drive.eds) as compiled in, and its name in errors.
const char* shipped_eds_text() noexcept;
inline constexpr const char* kShippedEdsName = "ivpf_cia402_drive.eds (compiled in)";

// A CiA 306 number as the object of `data_type` holds it (two's complement in its size), $NODEID
// terms resolved with `node`. False with `why` (static text) when it is none.
bool parse_number(const std::string& text, std::uint16_t data_type, std::uint8_t node, std::uint64_t& out,
                  const char*& why) noexcept;

// The DefaultValue of a numeric object (0 when there is none), in the object's size; an error at
// "[SECTION] DefaultValue" when it is no value. default_number: the same for objects of up to
// 32 bits (an error for a 64-bit one).
hal::Result<std::uint64_t> default_value(const EdsDictionary& d, const EdsEntry& e, std::uint8_t node);
hal::Result<std::uint32_t> default_number(const EdsDictionary& d, const EdsEntry& e, std::uint8_t node);
// The value a DCF configures (ParameterValue), else the DefaultValue.
hal::Result<std::uint64_t> configured_value(const EdsDictionary& d, const EdsEntry& e, std::uint8_t node);

// Checks the master's configuration of one drive against its dictionary: the error names the
// section and key that disagree and what the master does with the object. check_plan_all collects
// every problem (one line each), check_plan returns the first.
hal::Result<> check_plan(const EdsDictionary& d, const master::ConfigPlan& plan);
void check_plan_all(const EdsDictionary& d, const master::ConfigPlan& plan, std::vector<hal::Error>& problems);

// The dictionary node `node` serves (can::device::Cia402Slave::set_dictionary): every object with
// its default ($NODEID resolved); the error of the first DefaultValue that is no value.
hal::Result<> device_dictionary(const EdsDictionary& eds, std::uint8_t node, std::vector<device::OdEntry>& out);

}  // namespace can::config
