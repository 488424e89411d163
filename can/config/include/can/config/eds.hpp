#pragma once
// can::config's EDS reader: the object dictionary of a drive as its EDS/DCF file (CiA 306, INI
// format, parsed with inih) describes it; the check that every object the master writes or reads
// exists there with the right size and access, and that every object it maps into a PDO may be
// mapped; and the dictionary a can::device slave serves from it. Start-up only: it allocates and
// returns hal::Result (no exceptions); errors name the file, the section and the key.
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
  std::string default_value;
  std::string section;          // "1A00sub3", "6060": where it came from
};

struct EdsDictionary {
  std::string file;
  std::vector<EdsEntry> entries;
  [[nodiscard]] const EdsEntry* find(std::uint16_t index, std::uint8_t subindex) const noexcept;
};

// Reads `path`. On a malformed file the error names the file, the field "[SECTION] KEY" and what
// is wrong, or the file and the line when inih cannot parse one.
hal::Result<> load_eds(const std::string& path, EdsDictionary& out);

// The same from text (e.g. an EDS compiled in); `name` stands for the file in errors.
hal::Result<> load_eds_text(const std::string& name, const char* text, EdsDictionary& out);

// The DefaultValue of a numeric object (decimal, 0x hex, negative, "$NODEID+n" with `node`), in the
// object's size; an error at "[SECTION] DefaultValue" when it is none.
hal::Result<std::uint32_t> default_number(const EdsDictionary& d, const EdsEntry& e, std::uint8_t node);

// Checks the master's configuration of one drive against its dictionary: the error names the
// section and key that disagree and what the master does with the object.
hal::Result<> check_plan(const EdsDictionary& d, const master::ConfigPlan& plan);

// The dictionary node `node` serves (can::device::Cia402Slave::set_dictionary): every object with
// its default ($NODEID resolved); the error of the first DefaultValue that is no value.
hal::Result<> device_dictionary(const EdsDictionary& eds, std::uint8_t node, std::vector<device::OdEntry>& out);

}  // namespace can::config
