#pragma once
// can::eds: the object dictionary of a drive as its EDS/DCF file (CiA 306, INI format, parsed with
// inih) describes it, and the check that every object the master writes or reads exists there
// with the right size and access, and that every object it maps into a PDO may be mapped. Runs
// before start-up (it allocates); errors name the file, the section and the key.
#include <cstdint>
#include <string>
#include <vector>

#include "can/master.hpp"
#include "hal/result.hpp"

namespace can::eds {

enum class Access : std::uint8_t { kRo, kWo, kRw, kRwr, kRww, kConst };
const char* to_string(Access a) noexcept;

struct Entry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint16_t data_type = 0;  // CiA 301 type index: 0x0005 UNSIGNED8, 0x0007 UNSIGNED32, ...
  Access access = Access::kRo;
  bool pdo_mapping = false;
  std::string default_value;
  std::string section;          // "1A00sub3", "6060": where it came from
};

struct Dictionary {
  std::string file;
  std::vector<Entry> entries;
  [[nodiscard]] const Entry* find(std::uint16_t index, std::uint8_t subindex) const noexcept;
};

// Size in bytes of a basic CiA 301 data type (0: not a fixed-size basic type).
int type_size(std::uint16_t data_type) noexcept;

// Reads `path`. On a malformed file the error names the file, the field "[SECTION] KEY" and what
// is wrong, or the file and the line when inih cannot parse one.
hal::Result<> load(const std::string& path, Dictionary& out);

// The same from text (e.g. an EDS compiled in); `name` stands for the file in errors.
hal::Result<> load_text(const std::string& name, const char* text, Dictionary& out);

// The DefaultValue of a numeric object (decimal, 0x hex, negative, "$NODEID+n" with `node`), in the
// object's size; an error at "[SECTION] DefaultValue" when it is none.
hal::Result<std::uint32_t> default_number(const Dictionary& d, const Entry& e, std::uint8_t node);

// Checks the master's configuration of one drive against its dictionary: the error names the
// section and key that disagree and what the master does with the object.
hal::Result<> check_plan(const Dictionary& d, const ConfigPlan& plan);

}  // namespace can::eds
