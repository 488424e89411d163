#pragma once
// The simulator's files written whole (CSV series, scenario files, replay pages): one way to write
// them and to say what went wrong.
#include <string>

#include "hal/base/result.hpp"

namespace sim {

// Writes `text` to `path`, replacing it. The error is "PATH: cannot write" when the file cannot be
// created, "PATH: write failed" when writing it fails.
hal::Result<> write_text_file(const std::string& path, const std::string& text);

}  // namespace sim
