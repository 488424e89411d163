#include "can/config/eds.hpp"

#include <ini.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <utility>

#include "hal/base/enum_names.hpp"

namespace can::config {

const EdsEntry* EdsDictionary::find(std::uint16_t index, std::uint8_t subindex) const noexcept {
  for (const EdsEntry& e : entries) {
    if (e.index == index && e.subindex == subindex) return &e;
  }
  return nullptr;
}

namespace {

struct Raw {
  std::map<std::string, std::string> keys;
};

struct Parse {
  std::map<std::string, Raw> sections;  // upper-case section name
  std::string current;
};

std::string upper(const char* s) {
  std::string r{s};
  for (char& c : r) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  }
  return r;
}

int on_key(void* user, const char* section, const char* name, const char* value) {
  auto* p = static_cast<Parse*>(user);
  Raw& r = p->sections[upper(section)];
  if (name != nullptr) r.keys[upper(name)] = value != nullptr ? value : "";
  return 1;
}

// Section names of objects: "1018" or "1018SUB2" (hex).
bool object_section(const std::string& s, std::uint16_t& index, int& sub) {
  if (s.size() < 4) return false;
  for (int i = 0; i < 4; ++i) {
    if (std::strchr("0123456789ABCDEF", s[static_cast<std::size_t>(i)]) == nullptr) return false;
  }
  index = static_cast<std::uint16_t>(std::strtoul(s.substr(0, 4).c_str(), nullptr, 16));
  if (s.size() == 4) {
    sub = -1;
    return true;
  }
  if (s.compare(4, 3, "SUB") != 0 || s.size() == 7) return false;
  char* end = nullptr;
  const unsigned long v = std::strtoul(s.c_str() + 7, &end, 16);
  if (*end != '\0' || v > 255) return false;
  sub = static_cast<int>(v);
  return true;
}

bool number(const std::string& v, unsigned long& out) {
  if (v.empty()) return false;
  char* end = nullptr;
  out = std::strtoul(v.c_str(), &end, 0);
  return *end == '\0';
}

bool access_of(std::string v, co::Access& out) {
  for (char& c : v) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  const std::pair<const char*, co::Access> table[] = {{"ro", co::Access::kRo},   {"wo", co::Access::kWo},   {"rw", co::Access::kRw},
                                                  {"rwr", co::Access::kRwr}, {"rww", co::Access::kRww}, {"const", co::Access::kConst}};
  for (const auto& [name, a] : table) {
    if (v == name) {
      out = a;
      return true;
    }
  }
  return false;
}

// An error at `[section] key` of the dictionary's file.
hal::Error at(const EdsDictionary& d, const std::string& section, const char* key, std::string reason) {
  std::string field = "[" + section + "]";
  if (key != nullptr) field += std::string{" "} + key;
  return {d.file, std::move(field), std::move(reason)};
}

std::string obj_name(std::uint16_t index, std::uint8_t sub) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04X:%02X", index, sub);
  return b;
}

std::string section_of(std::uint16_t index, int sub) {
  char b[16];
  if (sub < 0) {
    std::snprintf(b, sizeof b, "%04X", index);
  } else {
    std::snprintf(b, sizeof b, "%04Xsub%X", index, static_cast<unsigned>(sub));
  }
  return b;
}

}  // namespace

namespace {
hal::Result<> build(Parse& p, EdsDictionary& out);

// inih's answer: 0, or the first line it could not parse.
hal::Result<> parsed(int rc, Parse& p, EdsDictionary& out) {
  if (rc != 0) return hal::Error{out.file, "", "not an INI file (inih stopped at this line)", rc};
  return build(p, out);
}
}  // namespace

hal::Result<> load_eds(const std::string& path, EdsDictionary& out) {
  Parse p;
  out = {};
  out.file = path;
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (f == nullptr) return hal::Error{path, "", "cannot open"};
  const int rc = ini_parse_file(f, on_key, &p);  // inih: one call per key; > 0: first bad line
  std::fclose(f);
  return parsed(rc, p, out);
}

hal::Result<> load_eds_text(const std::string& name, const char* text, EdsDictionary& out) {
  Parse p;
  out = {};
  out.file = name;
  return parsed(ini_parse_string(text, on_key, &p), p, out);
}

namespace {
hal::Result<> build(Parse& p, EdsDictionary& out) {
  for (const auto& section : p.sections) {
    const std::string& name = section.first;
    const auto& raw = section.second;  // a plain reference: lambdas may capture it (not a binding)
    std::uint16_t index = 0;
    int sub = -1;
    if (!object_section(name, index, sub)) continue;  // FileInfo, DeviceInfo, object lists
    const auto key = [&](const char* k) -> const std::string* {
      const auto it = raw.keys.find(k);
      return it == raw.keys.end() ? nullptr : &it->second;
    };
    const std::string sec = section_of(index, sub);
    unsigned long object_type = 0x7;
    if (const std::string* v = key("OBJECTTYPE"); v != nullptr && !number(*v, object_type)) {
      return at(out, sec, "ObjectType", "not a number: '" + *v + "'");
    }
    if (sub < 0 && (object_type == 0x8 || object_type == 0x9)) continue;  // ARRAY/RECORD: its subs follow
    EdsEntry e;
    e.index = index;
    e.subindex = static_cast<std::uint8_t>(sub < 0 ? 0 : sub);
    e.section = sec;
    const std::string* dt = key("DATATYPE");
    unsigned long t = 0;
    if (dt == nullptr || !number(*dt, t) || t > 0xFFFF) {
      return at(out, sec, "DataType", dt == nullptr ? "missing" : "not a type index: '" + *dt + "'");
    }
    e.data_type = static_cast<std::uint16_t>(t);
    const std::string* ac = key("ACCESSTYPE");
    if (ac == nullptr || !access_of(*ac, e.access)) {
      return at(out, sec, "AccessType", ac == nullptr ? "missing" : "unknown: '" + *ac + "'");
    }
    if (const std::string* m = key("PDOMAPPING"); m != nullptr) {
      e.pdo_mapping = *m == "1";
    }
    if (const std::string* d = key("DEFAULTVALUE"); d != nullptr) e.default_value = *d;
    out.entries.push_back(e);
  }
  return {};
}
}  // namespace

hal::Result<std::uint32_t> default_number(const EdsDictionary& d, const EdsEntry& e, std::uint8_t node) {
  std::string v = e.default_value;
  std::uint32_t base = 0;
  std::string upper_v = upper(v.c_str());
  if (upper_v.rfind("$NODEID", 0) == 0) {  // "$NODEID+0x180" (CiA 306)
    base = node;
    v = v.substr(7);
    while (!v.empty() && v[0] == ' ') v.erase(0, 1);
    if (v.empty()) return base;
    if (v[0] != '+') return at(d, e.section, "DefaultValue", "'" + e.default_value + "': only $NODEID+n");
    v.erase(0, 1);
  }
  if (v.empty()) return base;
  const bool negative = v[0] == '-';
  char* end = nullptr;
  const long long n = std::strtoll(v.c_str(), &end, 0);
  const int size = co::type_size(e.data_type);
  const long long lo = negative ? -(1LL << (size * 8 - 1)) : 0;
  const long long hi = size >= 4 ? 0xFFFFFFFFLL : (1LL << (size * 8)) - 1;
  if (end == v.c_str() || *end != '\0' || size == 0 || size > 4 || n < lo || n > hi) {
    return at(d, e.section, "DefaultValue",
              "'" + e.default_value + "': not a number of " + std::to_string(size) + " bytes");
  }
  std::uint32_t out = static_cast<std::uint32_t>(n) + base;
  if (size < 4) out &= (1U << (size * 8)) - 1U;  // two's complement in the object's size
  return out;
}

hal::Result<> check_plan(const EdsDictionary& d, const master::ConfigPlan& plan) {
  for (int i = 0; i < plan.count; ++i) {
    const master::ConfigStep& st = plan.steps[static_cast<std::size_t>(i)];
    const EdsEntry* e = d.find(st.index, st.subindex);
    const std::string obj = obj_name(st.index, st.subindex);
    if (e == nullptr) {
      // Sub-index 0 of a plain variable is the section without "sub".
      return hal::Error{d.file, "[" + section_of(st.index, st.subindex) + "] or [" + section_of(st.index, -1) + "]",
                        std::string{"no such section: the master "} +
                            (st.kind == co::SdoKind::kUploadRequest ? "reads " : "writes ") + obj};
    }
    const bool write = st.kind == co::SdoKind::kDownloadRequest;
    if (write && (e->access == co::Access::kRo || e->access == co::Access::kConst)) {
      return at(d, e->section, "AccessType", std::string{"is "} + co::to_string(e->access) + ": the master writes " + obj);
    }
    if (!write && e->access == co::Access::kWo) {
      return at(d, e->section, "AccessType", "is wo: the master reads " + obj);
    }
    const int size = co::type_size(e->data_type);
    if (write && size != 0 && size != st.size) {
      char b[96];
      std::snprintf(b, sizeof b, "is 0x%04X (%d bytes): the master writes %d bytes to ", e->data_type, size, st.size);
      return at(d, e->section, "DataType", b + obj);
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
      if (m == nullptr) return at(d, section_of(mi, -1), nullptr, "no such section: " + maps);
      if (!m->pdo_mapping) return at(d, m->section, "PDOMapping", "is 0: " + maps);
      if (co::type_size(m->data_type) * 8 != bits) {
        return at(d, m->section, "DataType",
                  "is " + std::to_string(co::type_size(m->data_type) * 8) + " bits: the master maps " +
                      std::to_string(bits) + " bits of " + obj_name(mi, ms));
      }
    }
  }
  return {};
}

}  // namespace can::config
