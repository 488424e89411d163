#pragma once
// The simulator's files written whole (CSV series, scenario files, replay pages): one way to write
// them and to say what went wrong.
#include <string>

namespace sim {

// Writes `text` to `path`, replacing it. False with "PATH: cannot write" when the file cannot be
// created, "PATH: write failed" when writing it fails.
bool write_text_file(const std::string& path, const std::string& text, std::string& error);

}  // namespace sim
