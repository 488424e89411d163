// The master's SDO plan of one drive against the drive's EDS/DCF: every object written exists,
// is writable and has the size written; every object read is readable; every object mapped may be
// mapped with the mapped length. Each problem names the file, "[section] key", the object and
// what the master needs it for.
#include <cstdio>

#include "can/config/eds.hpp"
#include "eds_text.hpp"

namespace can::config {

using detail::at;
using detail::obj_name;
using detail::section_of;

namespace {

// What the master needs an object for, in the words of a refusal.
const char* purpose_of(std::uint16_t index) {
  if (index >= 0x1400 && index < 0x1600) return "a receive PDO's communication";
  if (index >= 0x1600 && index < 0x1800) return "a receive PDO's mapping";
  if (index >= 0x1800 && index < 0x1A00) return "a transmit PDO's communication";
  if (index >= 0x1A00 && index < 0x1C00) return "a transmit PDO's mapping";
  switch (index) {
    case 0x1000: return "the device type (profile 402)";
    case 0x1006: return "the SYNC period";
    case 0x1014: return "the EMCY COB-ID the master listens to";
    case 0x1016: return "the drive's watch on the master's heartbeat";
    case 0x1017: return "the drive's heartbeat, which the master watches";
    case 0x1018: return "the identity";
    case 0x1029: return "the reaction to a communication error";
    case 0x6007: return "the reaction to a lost connection";
    case 0x603F: return "the error code feedback";
    case 0x6040: return "the controlword";
    case 0x6041: return "the statusword feedback";
    case 0x605A: return "the quick stop reaction";
    case 0x6060: return "the mode of operation";
    case 0x6061: return "the check of the mode";
    case 0x6064: return "the position feedback";
    case 0x6065: return "the following error window";
    case 0x606C: return "the velocity feedback";
    case 0x607A: return "the target of cyclic synchronous position";
    case 0x608F: case 0x6091: case 0x60A9: return "the units (factor group)";
    case 0x60A8: return "the unit of the position feedback (SI unit position)";
    case 0x60C1: return "the target of interpolated position";
    case 0x60C2: return "the interpolation period";
    case 0x60FF: return "the target velocity";
    case 0x2100: return "the 16-bit velocity feedback the bus file asks for";
    case 0x6502: return "the supported modes";
    default: return "a DCF's configured value";
  }
}

std::string for_what(std::uint16_t index) { return std::string{" ("} + purpose_of(index) + ")"; }

}  // namespace

void check_plan_all(const EdsDictionary& d, const master::ConfigPlan& plan, std::vector<hal::Error>& problems) {
  for (int i = 0; i < plan.count; ++i) {
    const master::ConfigStep& st = plan.steps[static_cast<std::size_t>(i)];
    const EdsEntry* e = d.find(st.index, st.subindex);
    const std::string obj = obj_name(st.index, st.subindex);
    const bool write = st.kind == co::SdoKind::kDownloadRequest;
    if (e == nullptr) {
      // Sub-index 0 of a plain variable is the section without "sub".
      problems.push_back(hal::Error{d.file, "[" + section_of(st.index, st.subindex) + "] or [" + section_of(st.index, -1) + "]",
                                    std::string{"no such section: the master "} + (write ? "writes " : "reads ") + obj +
                                        for_what(st.index)});
      continue;
    }
    if (write && (e->access == co::Access::kRo || e->access == co::Access::kConst)) {
      problems.push_back(at(d, e->section, "AccessType",
                            std::string{"is "} + co::to_string(e->access) + ": the master writes " + obj + for_what(st.index)));
      continue;
    }
    if (write && (e->obj_flags & 1U) != 0) {
      problems.push_back(at(d, e->section, "ObjFlags", "refuses a write on download: the master writes " + obj + for_what(st.index)));
      continue;
    }
    if (!write && e->access == co::Access::kWo) {
      problems.push_back(at(d, e->section, "AccessType", "is wo: the master reads " + obj + for_what(st.index)));
      continue;
    }
    const int size = co::type_size(e->data_type);
    if (write && size != 0 && size != st.size) {
      char b[96];
      std::snprintf(b, sizeof b, "is 0x%04X (%d bytes): the master writes %d bytes to ", e->data_type, size, st.size);
      problems.push_back(at(d, e->section, "DataType", b + obj + for_what(st.index)));
      continue;
    }
    // A mapping entry: the mapped object must exist, be mappable, and have the mapped length.
    const bool mapping = (st.index >= 0x1600 && st.index < 0x1800) || (st.index >= 0x1A00 && st.index < 0x1C00);
    if (write && mapping && st.subindex != 0) {
      const auto mi = static_cast<std::uint16_t>(st.value >> 16);
      const auto ms = static_cast<std::uint8_t>((st.value >> 8) & 0xFFU);
      const int bits = static_cast<int>(st.value & 0xFFU);
      const EdsEntry* m = d.find(mi, ms);
      std::string maps = "the master maps " + obj_name(mi, ms);
      maps += " into ";
      maps += obj;
      maps += for_what(mi);
      if (m == nullptr) {
        problems.push_back(at(d, section_of(mi, ms == 0 ? -1 : ms), "", "no such section: " + maps));
      } else if (!m->pdo_mapping) {
        problems.push_back(at(d, m->section, "PDOMapping", "is 0: " + maps));
      } else if (co::type_size(m->data_type) * 8 != bits) {
        problems.push_back(at(d, m->section, "DataType",
                              "is " + std::to_string(co::type_size(m->data_type) * 8) + " bits: the master maps " +
                                  std::to_string(bits) + " bits of " + obj_name(mi, ms)));
      }
    }
  }
}

hal::Result<> check_plan(const EdsDictionary& d, const master::ConfigPlan& plan) {
  std::vector<hal::Error> problems;
  check_plan_all(d, plan, problems);
  if (!problems.empty()) return problems.front();
  return {};
}

}  // namespace can::config
