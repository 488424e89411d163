#include "hal/config/reader.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace hal::config {

namespace {

int line_of(const YAML::Mark& m) { return m.line >= 0 ? m.line + 1 : 0; }

}  // namespace

Result<YAML::Node> load_text(const std::string& text, const std::string& file) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    Error err;
    err.file = file;
    err.line = line_of(e.mark);
    err.reason = "not valid YAML: " + e.msg;
    return err;
  }
}

Result<YAML::Node> load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    Error err;
    err.file = path;
    err.reason = "cannot open";
    return err;
  }
  std::ostringstream s;
  s << in.rdbuf();
  return load_text(s.str(), path);
}

std::string field_of(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

Error Reader::error(const YAML::Node& at, const std::string& field, std::string reason) const {
  Error e;
  e.file = file_;
  e.line = at.IsDefined() ? line_of(at.Mark()) : 0;
  e.field = field;
  e.reason = std::move(reason);
  return e;
}

Result<double> Reader::number(const YAML::Node& n, const std::string& field) const {
  if (!n.IsDefined() || !n.IsScalar()) return error(n, field, "expected a number");
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
    return error(n, field, "expected a finite number, got '" + n.Scalar() + "'");
  }
  return v;
}

Result<double> Reader::positive(const YAML::Node& n, const std::string& field) const {
  Result<double> v = number(n, field);
  if (v && !(v.value() > 0.0)) return error(n, field, "must be > 0");
  return v;
}

Result<double> Reader::number_in(const YAML::Node& n, const std::string& field, double lo, double hi,
                                 const char* unit) const {
  Result<double> v = number(n, field);
  if (v && (v.value() < lo || v.value() > hi)) {
    char b[128];
    std::snprintf(b, sizeof b, "%g %s outside %g..%g %s", v.value(), unit, lo, hi, unit);
    return error(n, field, b);
  }
  return v;
}

Result<long long> Reader::integer(const YAML::Node& n, const std::string& field) const {
  long long v = 0;
  if (!n.IsDefined() || !n.IsScalar() || !YAML::convert<long long>::decode(n, v)) {
    return error(n, field, "expected an integer");
  }
  return v;
}

Result<long long> Reader::integer_in(const YAML::Node& n, const std::string& field, long long lo,
                                     long long hi) const {
  Result<long long> v = integer(n, field);
  if (v && (v.value() < lo || v.value() > hi)) {
    return error(n, field,
                 "out of range " + std::to_string(lo) + ".." + std::to_string(hi) + ": " + std::to_string(v.value()));
  }
  return v;
}

Result<bool> Reader::boolean(const YAML::Node& n, const std::string& field) const {
  bool v = false;
  if (!n.IsDefined() || !n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
    return error(n, field, "expected true or false");
  }
  return v;
}

Result<std::string> Reader::text(const YAML::Node& n, const std::string& field) const {
  if (!n.IsDefined() || !n.IsScalar()) return error(n, field, "expected a string");
  return n.Scalar();
}

Result<> Reader::mapping(const YAML::Node& n, const std::string& field) const {
  if (!n.IsDefined() || !n.IsMap()) return error(n, field, "expected a mapping");
  return {};
}

Result<> Reader::only_keys(const YAML::Node& n, const std::string& field,
                           std::initializer_list<const char*> keys) const {
  if (Result<> m = mapping(n, field); !m) return m;
  for (const auto& kv : n) {
    const std::string k = kv.first.Scalar();
    bool known = false;
    for (const char* allowed : keys) known = known || k == allowed;
    if (known) continue;
    std::string list;
    for (const char* allowed : keys) list += list.empty() ? allowed : std::string(", ") + allowed;
    return error(kv.first, field_of(field, k), "unknown key (expected one of: " + list + ")");
  }
  return {};
}

}  // namespace hal::config
