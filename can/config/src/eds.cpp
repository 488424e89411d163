#include "can/config/eds.hpp"

#include <ini.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <utility>

#include "eds_text.hpp"

namespace can::config {

const EdsEntry* EdsDictionary::find(std::uint16_t index, std::uint8_t subindex) const noexcept {
  for (const EdsEntry& e : entries) {
    if (e.index == index && e.subindex == subindex) return &e;
  }
  return nullptr;
}

bool EdsDictionary::has(std::uint16_t index) const noexcept {
  for (const EdsEntry& e : entries) {
    if (e.index == index) return true;
  }
  return false;
}

bool EdsDictionary::supports_bitrate(std::uint32_t bit_s) const noexcept {
  if (bitrates == 0) return true;  // the file does not say
  for (std::size_t k = 0; k < std::size(kBitrates); ++k) {
    if (kBitrates[k] == bit_s) return (bitrates & (1U << k)) != 0;
  }
  return false;
}

using detail::at;
using detail::section_of;

namespace {

struct Raw {
  std::map<std::string, std::string> keys;  // upper-case key
};

struct Parse {
  std::map<std::string, Raw> sections;  // upper-case section name
};

std::string upper(const std::string& s) {
  std::string r{s};
  for (char& c : r) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  }
  return r;
}

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

int on_key(void* user, const char* section, const char* name, const char* value) {
  auto* p = static_cast<Parse*>(user);
  Raw& r = p->sections[upper(section)];
  if (name != nullptr) r.keys[upper(name)] = value != nullptr ? trim(value) : "";
  return 1;
}

bool hex4(const std::string& s) {
  if (s.size() < 4) return false;
  for (int i = 0; i < 4; ++i) {
    if (std::strchr("0123456789ABCDEF", s[static_cast<std::size_t>(i)]) == nullptr) return false;
  }
  return true;
}

// Section names of objects: "1018" or "1018SUB2" (hex).
bool object_section(const std::string& s, std::uint16_t& index, int& sub) {
  if (!hex4(s)) return false;
  index = static_cast<std::uint16_t>(std::strtoul(s.substr(0, 4).c_str(), nullptr, 16));
  if (s.size() == 4) {
    sub = -1;
    return true;
  }
  if (s.compare(4, 3, "SUB") != 0 || s.size() == 7) return false;
  for (std::size_t i = 7; i < s.size(); ++i) {
    if (std::strchr("0123456789ABCDEF", s[i]) == nullptr) return false;
  }
  const unsigned long v = std::strtoul(s.c_str() + 7, nullptr, 16);
  if (v > 255) return false;
  sub = static_cast<int>(v);
  return true;
}

// A plain CiA 306 unsigned number: decimal, 0x hex, 0 octal.
bool unsigned_number(const std::string& v, std::uint64_t& out) {
  if (v.empty() || v[0] == '-' || v[0] == '+' || v[0] == ' ') return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtoull(v.c_str(), &end, 0);  // base 0: 0x hex, leading 0 octal, else decimal
  return *end == '\0' && errno == 0;
}

bool small_number(const std::string& v, unsigned long& out) {
  std::uint64_t n = 0;
  if (!unsigned_number(v, n) || n > 0xFFFFFFFFULL) return false;
  out = static_cast<unsigned long>(n);
  return true;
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

const std::string* key_of(const Raw& raw, const char* k) {
  const auto it = raw.keys.find(k);
  return it == raw.keys.end() ? nullptr : &it->second;
}

hal::Result<> build(Parse& p, EdsDictionary& out);

// inih's answer: 0, or the first line it could not parse.
hal::Result<> parsed(int rc, Parse& p, EdsDictionary& out) {
  if (rc != 0) return hal::Error{out.file, "", "not an INI file (inih stopped at this line)", rc};
  return build(p, out);
}

// The keys of one entry (a VAR, a sub-object, or a CompactSubObj's main section).
hal::Result<> read_entry(const EdsDictionary& d, const Raw& raw, const std::string& sec, EdsEntry& e) {
  const std::string* dt = key_of(raw, "DATATYPE");
  unsigned long t = 0;
  if (dt == nullptr || !small_number(*dt, t) || t > 0xFFFF) {
    return at(d, sec, "DataType", dt == nullptr ? "missing" : "not a type index: '" + *dt + "'");
  }
  e.data_type = static_cast<std::uint16_t>(t);
  const std::string* ac = key_of(raw, "ACCESSTYPE");
  if (ac == nullptr || !access_of(*ac, e.access)) {
    return at(d, sec, "AccessType", ac == nullptr ? "missing" : "unknown: '" + *ac + "'");
  }
  if (const std::string* m = key_of(raw, "PDOMAPPING"); m != nullptr && !m->empty()) {
    unsigned long v = 0;
    if (!small_number(*m, v) || v > 1) return at(d, sec, "PDOMapping", "not 0 or 1: '" + *m + "'");
    e.pdo_mapping = v == 1;
  }
  if (const std::string* f = key_of(raw, "OBJFLAGS"); f != nullptr && !f->empty()) {
    unsigned long v = 0;
    if (!small_number(*f, v) || v > 0xFF) return at(d, sec, "ObjFlags", "not a number of 8 bits: '" + *f + "'");
    e.obj_flags = static_cast<std::uint8_t>(v);
  }
  if (const std::string* v = key_of(raw, "DEFAULTVALUE"); v != nullptr && !v->empty()) {
    e.default_value = *v;
    e.has_default = true;
  }
  if (const std::string* v = key_of(raw, "PARAMETERVALUE"); v != nullptr && !v->empty()) {
    e.parameter_value = *v;
    e.has_parameter = true;
  }
  if (const std::string* v = key_of(raw, "PARAMETERNAME"); v != nullptr) e.name = *v;
  return {};
}

// [DeviceInfo] and a DCF's [DeviceComissioning].
hal::Result<> device_info(Parse& p, EdsDictionary& out) {
  const auto number_key = [&](const Raw& raw, const char* section, const char* k, const char* key_name,
                              std::uint32_t& v, bool& given) -> hal::Result<> {
    const std::string* s = key_of(raw, k);
    if (s == nullptr || s->empty()) return {};
    unsigned long n = 0;
    if (!small_number(*s, n)) return at(out, section, key_name, "not a number: '" + *s + "'");
    v = static_cast<std::uint32_t>(n);
    given = true;
    return {};
  };
  if (const auto it = p.sections.find("DEVICEINFO"); it != p.sections.end()) {
    const Raw& raw = it->second;
    if (hal::Result<> r = number_key(raw, "DeviceInfo", "VENDORNUMBER", "VendorNumber", out.vendor, out.has_vendor); !r) return r;
    if (hal::Result<> r = number_key(raw, "DeviceInfo", "PRODUCTNUMBER", "ProductNumber", out.product, out.has_product); !r) return r;
    const char* const pdo_keys[2][2] = {{"NROFRXPDO", "NrOfRXPDO"}, {"NROFTXPDO", "NrOfTXPDO"}};
    int* const pdo_out[2] = {&out.rx_pdos, &out.tx_pdos};
    for (int i = 0; i < 2; ++i) {
      std::uint32_t n = 0;
      bool given = false;
      if (hal::Result<> r = number_key(raw, "DeviceInfo", pdo_keys[i][0], pdo_keys[i][1], n, given); !r) return r;
      if (given && n > 512) return at(out, "DeviceInfo", pdo_keys[i][1], "more than 512 PDOs: " + std::to_string(n));
      if (given) *pdo_out[i] = static_cast<int>(n);
    }
    for (std::size_t k = 0; k < std::size(kBitrates); ++k) {
      const std::string name = "BaudRate_" + std::to_string(kBitrates[k] / 1000);
      std::uint32_t v = 0;
      bool given = false;
      if (hal::Result<> r = number_key(raw, "DeviceInfo", upper(name).c_str(), name.c_str(), v, given); !r) return r;
      if (given && v > 1) return at(out, "DeviceInfo", name, "not 0 or 1: " + std::to_string(v));
      if (given && v == 1) out.bitrates |= 1U << k;
    }
  }
  if (const auto it = p.sections.find("DEVICECOMISSIONING"); it != p.sections.end()) {  // CiA 306's spelling
    out.dcf = true;
    std::uint32_t v = 0;
    bool given = false;
    if (hal::Result<> r = number_key(it->second, "DeviceComissioning", "NODEID", "NodeID", v, given); !r) return r;
    if (given && (v < 1 || v > 127)) return at(out, "DeviceComissioning", "NodeID", "not a node id 1..127: " + std::to_string(v));
    if (given) out.node_id = static_cast<std::uint8_t>(v);
    given = false;
    if (hal::Result<> r = number_key(it->second, "DeviceComissioning", "BAUDRATE", "Baudrate", v, given); !r) return r;
    if (given) {
      bool standard = false;
      for (const std::uint32_t b : kBitrates) standard = standard || b == v * 1000U;
      if (!standard) return at(out, "DeviceComissioning", "Baudrate", std::to_string(v) + " kbit/s: not a CiA 301 bit rate");
      out.bitrate = v * 1000U;
    }
  }
  return {};
}

hal::Result<> build(Parse& p, EdsDictionary& out) {
  if (hal::Result<> r = device_info(p, out); !r) return r;
  for (const auto& section : p.sections) {
    const std::string& name = section.first;
    const Raw& raw = section.second;
    std::uint16_t index = 0;
    int sub = -1;
    if (!object_section(name, index, sub)) continue;  // FileInfo, DeviceInfo, object lists, IIIIValue/IIIIName
    const std::string sec = section_of(index, sub);
    unsigned long object_type = 0x7;
    if (const std::string* v = key_of(raw, "OBJECTTYPE"); v != nullptr && !v->empty() && !small_number(*v, object_type)) {
      return at(out, sec, "ObjectType", "not a number: '" + *v + "'");
    }
    if (sub < 0 && (object_type == 0x8 || object_type == 0x9)) {
      unsigned long compact = 0;
      if (const std::string* c = key_of(raw, "COMPACTSUBOBJ"); c != nullptr && !c->empty()) {
        if (!small_number(*c, compact) || compact > 254) {
          return at(out, sec, "CompactSubObj", "not a number of sub-indices 0..254: '" + *c + "'");
        }
      }
      if (compact == 0) continue;  // its sub-objects have their own sections
      // CompactSubObj: sub 0 is the count, 1..n share the main section's keys.
      EdsEntry proto;
      proto.index = index;
      if (hal::Result<> r = read_entry(out, raw, sec, proto); !r) return r;
      EdsEntry count;
      count.index = index;
      count.data_type = 0x0005;
      count.access = co::Access::kRo;
      count.default_value = std::to_string(compact);
      count.has_default = true;
      count.section = sec;
      count.value_section = sec;
      count.value_key = "CompactSubObj";
      out.entries.push_back(count);
      const auto values = p.sections.find(name + "VALUE");
      const auto names = p.sections.find(name + "NAME");
      for (unsigned long s = 1; s <= compact; ++s) {
        EdsEntry e = proto;
        e.subindex = static_cast<std::uint8_t>(s);
        e.section = sec;
        const std::string k = upper(std::to_string(s));
        if (values != p.sections.end()) {
          if (const std::string* v = key_of(values->second, k.c_str()); v != nullptr && !v->empty()) {
            e.default_value = *v;
            e.has_default = true;
            e.value_section = sec + "Value";
            e.value_key = std::to_string(s);
          }
        }
        if (names != p.sections.end()) {
          if (const std::string* v = key_of(names->second, k.c_str()); v != nullptr) e.name = *v;
        }
        out.entries.push_back(std::move(e));
      }
      continue;
    }
    EdsEntry e;
    e.index = index;
    e.subindex = static_cast<std::uint8_t>(sub < 0 ? 0 : sub);
    e.section = sec;
    if (hal::Result<> r = read_entry(out, raw, sec, e); !r) return r;
    if (e.has_parameter) out.dcf = true;
    out.entries.push_back(std::move(e));
  }
  return {};
}

bool is_real(std::uint16_t t) { return t == 0x0008 || t == 0x0011; }
bool is_signed(std::uint16_t t) {
  return t == 0x0002 || t == 0x0003 || t == 0x0004 || t == 0x0010 || (t >= 0x0012 && t <= 0x0015);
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

bool parse_number(const std::string& text, std::uint16_t data_type, std::uint8_t node, std::uint64_t& out,
                  const char*& why) noexcept {
  const int size = co::type_size(data_type);
  if (size == 0) {
    why = "not a numeric type";
    return false;
  }
  if (is_real(data_type)) {
    char* end = nullptr;
    const double x = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !std::isfinite(x)) {
      why = "not a real number";
      return false;
    }
    if (size == 4) {
      const float f = static_cast<float>(x);
      std::uint32_t bits = 0;
      std::memcpy(&bits, &f, sizeof bits);
      out = bits;
    } else {
      std::memcpy(&out, &x, sizeof out);
    }
    return true;
  }
  // A sum of terms: numbers and at most one $NODEID (CiA 306: "$NODEID+0x180").
  std::uint64_t sum = 0;
  bool negative_seen = false;
  bool node_seen = false;
  std::size_t i = 0;
  int terms = 0;
  const std::size_t n = text.size();
  while (i <= n) {
    std::size_t j = text.find('+', i);
    if (j == std::string::npos) j = n;
    const std::string term = trim(text.substr(i, j - i));
    if (term.empty()) {
      why = "an empty term";
      return false;
    }
    ++terms;
    if (upper(term) == "$NODEID") {
      if (node_seen) {
        why = "$NODEID twice";
        return false;
      }
      node_seen = true;
      sum += node;
    } else if (term[0] == '-') {
      std::uint64_t mag = 0;
      if (!unsigned_number(term.substr(1), mag) || mag > (1ULL << (size * 8 - 1))) {
        why = "not a number";
        return false;
      }
      negative_seen = true;
      sum -= mag;
    } else {
      std::uint64_t v = 0;
      if (!unsigned_number(term, v)) {
        why = "not a number";
        return false;
      }
      sum += v;
    }
    i = j + 1;
  }
  if (negative_seen && (!is_signed(data_type) || terms > 1)) {
    why = "negative";
    return false;
  }
  if (size < 8) {
    const std::uint64_t mask = (1ULL << (size * 8)) - 1ULL;
    if (!negative_seen && sum > mask) {
      why = "too large";
      return false;
    }
    sum &= mask;  // two's complement in the object's size
  }
  out = sum;
  return true;
}

namespace {
hal::Result<std::uint64_t> number_at(const EdsDictionary& d, const EdsEntry& e, const std::string& text,
                                     const std::string& key, std::uint8_t node) {
  std::uint64_t v = 0;
  const char* why = nullptr;
  if (!parse_number(text, e.data_type, node, v, why)) {
    return at(d, key == e.value_key && !e.value_section.empty() ? e.value_section : e.section, key,
              "'" + text + "': not a number of " + std::to_string(co::type_size(e.data_type)) + " bytes (" + why + ")");
  }
  return v;
}
}  // namespace

hal::Result<std::uint64_t> default_value(const EdsDictionary& d, const EdsEntry& e, std::uint8_t node) {
  if (!e.has_default) return std::uint64_t{0};
  return number_at(d, e, e.default_value, e.value_key, node);
}

hal::Result<std::uint32_t> default_number(const EdsDictionary& d, const EdsEntry& e, std::uint8_t node) {
  hal::Result<std::uint64_t> v = default_value(d, e, node);
  if (!v) return v.error();
  if (co::type_size(e.data_type) > 4) {
    return at(d, e.value_section.empty() ? e.section : e.value_section, e.value_key, "'" + e.default_value + "': a 64-bit value where 32 bits are read");
  }
  return static_cast<std::uint32_t>(v.value());
}

hal::Result<std::uint64_t> configured_value(const EdsDictionary& d, const EdsEntry& e, std::uint8_t node) {
  if (e.has_parameter) return number_at(d, e, e.parameter_value, "ParameterValue", node);
  return default_value(d, e, node);
}

}  // namespace can::config
