#pragma once
// The EDS reader's words for its errors: "[SECTION] KEY" of a file, section and object names.
#include <cstdio>
#include <string>
#include <utility>

#include "can/config/eds.hpp"

namespace can::config::detail {

// An error at `[section] key` of the dictionary's file.
inline hal::Error at(const EdsDictionary& d, const std::string& section, const std::string& key, std::string reason) {
  std::string field = "[" + section + "]";
  if (!key.empty()) field += " " + key;
  return {d.file, std::move(field), std::move(reason)};
}

// "1018" (sub < 0) or "1018sub2".
inline std::string section_of(std::uint16_t index, int sub) {
  char b[16];
  if (sub < 0) {
    std::snprintf(b, sizeof b, "%04X", index);
  } else {
    std::snprintf(b, sizeof b, "%04Xsub%X", index, static_cast<unsigned>(sub));
  }
  return b;
}

// "0x1A00:03".
inline std::string obj_name(std::uint16_t index, std::uint8_t sub) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04X:%02X", index, sub);
  return b;
}

}  // namespace can::config::detail
