#pragma once
// hal::Error and hal::Result: the one error idiom of start-up code (configuration, bus file, EDS,
// command line, scenario files) in firmware/, can/ and sim_host/, and of ivpf::make_model. An error
// says where (the file or flag, the line when known, the field) and why; message() is the one line
// ivpf-fw (or ivpf-sim) prints.
// Start-up only: it allocates. The cycle path keeps its noexcept status enums.
#include <optional>
#include <string>
#include <utility>

namespace hal {

struct Error {
  std::string file;    // the file read ("fw.yaml"), a flag ("--target"), or empty
  std::string field;   // the key or section ("watchdog.sensor_timeout_s", "[1A00sub3] PDOMapping"), or empty
  std::string reason;  // what is wrong ("expected a number")
  int line = 0;        // 1-based line in `file`; 0: not known

  // "file:line: field: reason", leaving out what is empty.
  [[nodiscard]] std::string message() const {
    std::string m = file;
    if (line > 0) m += ":" + std::to_string(line);
    for (const std::string* part : {&field, &reason}) {
      if (part->empty()) continue;
      if (!m.empty()) m += ": ";
      m += *part;
    }
    return m;
  }
  // The same error seen from further out: `outer` (a file, a flag) goes in front.
  [[nodiscard]] Error within(const std::string& outer) const {
    Error e = *this;
    if (e.file.empty()) {
      e.file = outer;
    } else {
      e.file = outer + ": " + e.file;
    }
    return e;
  }
};

// An Error that is its reason alone: where is already in the text, or the caller adds it
// (Error::within).
inline Error failure(std::string reason) {
  Error e;
  e.reason = std::move(reason);
  return e;
}

// A value or an Error. Result<> (void) is the usual return of a start-up step that fills an
// out-parameter or has an effect.
template <typename T = void>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_{std::move(value)} {}          // NOLINT(google-explicit-constructor)
  Result(Error error) : error_{std::move(error)} {}      // NOLINT(google-explicit-constructor)
  [[nodiscard]] bool ok() const noexcept { return value_.has_value(); }
  explicit operator bool() const noexcept { return ok(); }
  [[nodiscard]] const T& value() const& { return *value_; }
  [[nodiscard]] T&& value() && { return std::move(*value_); }
  [[nodiscard]] const Error& error() const& { return error_; }
  [[nodiscard]] std::string message() const { return error_.message(); }

 private:
  std::optional<T> value_;
  Error error_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_{std::move(error)}, failed_{true} {}  // NOLINT(google-explicit-constructor)
  [[nodiscard]] bool ok() const noexcept { return !failed_; }
  explicit operator bool() const noexcept { return ok(); }
  [[nodiscard]] const Error& error() const& { return error_; }
  [[nodiscard]] std::string message() const { return error_.message(); }

 private:
  Error error_;
  bool failed_ = false;
};

}  // namespace hal
