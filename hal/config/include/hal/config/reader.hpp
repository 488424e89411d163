#pragma once
// hal::config: the one reader under every configuration file of the project (the firmware's
// config, the bus file, the controller's parameter sections, the scenario files). Typed reads of
// YAML nodes that return hal::Result; every error names the file, the node's line, the field and
// the reason ("fw.yaml:7: watchdog.sensor_timeout_s: expected a number").
//
// Contract: start-up code only. It allocates (strings, yaml-cpp's nodes) and never throws: a YAML
// syntax error or a conversion that yaml-cpp reports by an exception comes back as a hal::Error.
// No clock, no I/O but load_file's one read.
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <initializer_list>
#include <string>

#include "hal/base/result.hpp"

namespace hal::config {

// A YAML document from text (`file` names it in errors) or from a file on disk.
Result<YAML::Node> load_text(const std::string& text, const std::string& file);
Result<YAML::Node> load_file(const std::string& path);

// "a.b" from the parent's field and a key ("" + key is the key alone).
std::string field_of(const std::string& parent, const std::string& key);

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[nodiscard]] const std::string& file() const noexcept { return file_; }

  // The error at node `at` (its line, when it has one) of this file.
  [[nodiscard]] Error error(const YAML::Node& at, const std::string& field, std::string reason) const;

  // A finite number.
  [[nodiscard]] Result<double> number(const YAML::Node& n, const std::string& field) const;
  // A finite number > 0.
  [[nodiscard]] Result<double> positive(const YAML::Node& n, const std::string& field) const;
  // A finite number in [lo, hi]; the error gives the value and the range in `unit`.
  [[nodiscard]] Result<double> number_in(const YAML::Node& n, const std::string& field, double lo, double hi,
                                         const char* unit) const;
  // An integer (decimal or 0x hex, as YAML writes them).
  [[nodiscard]] Result<long long> integer(const YAML::Node& n, const std::string& field) const;
  // An integer in [lo, hi].
  [[nodiscard]] Result<long long> integer_in(const YAML::Node& n, const std::string& field, long long lo,
                                             long long hi) const;
  // true or false.
  [[nodiscard]] Result<bool> boolean(const YAML::Node& n, const std::string& field) const;
  // A scalar, as written.
  [[nodiscard]] Result<std::string> text(const YAML::Node& n, const std::string& field) const;
  // A list of exactly N finite numbers; an element's error names field[i].
  template <std::size_t N>
  [[nodiscard]] Result<std::array<double, N>> numbers(const YAML::Node& n, const std::string& field) const {
    if (!n.IsDefined() || !n.IsSequence() || n.size() != N) {
      return error(n, field, "expected a list of " + std::to_string(N) + " numbers");
    }
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      Result<double> v = number(n[i], field + "[" + std::to_string(i) + "]");
      if (!v) return v.error();
      out[i] = v.value();
    }
    return out;
  }
  // A mapping.
  [[nodiscard]] Result<> mapping(const YAML::Node& n, const std::string& field) const;
  // A mapping whose every key is one of `keys`; the error lists them.
  [[nodiscard]] Result<> only_keys(const YAML::Node& n, const std::string& field,
                                   std::initializer_list<const char*> keys) const;

 private:
  std::string file_;
};

}  // namespace hal::config
