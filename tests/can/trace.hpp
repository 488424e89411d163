#pragma once
// Candump traces for the golden tests: what the master sent and received, timestamps normalised to
// zero, periodic heartbeats (not boot-ups) left out because their timing is the wall clock's.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "can/protocol/candump.hpp"

namespace cantest {

inline bool golden_relevant(const can::co::Frame& f) {
  const bool heartbeat = f.id > 0x700 && f.id <= 0x77F && !f.is_extended();
  return !heartbeat || (f.len == 1 && f.data[0] == 0x00);
}

struct Trace {
  std::vector<std::string> lines;
  bool on = true;
  void add(const can::co::Frame& f) {
    if (!on || !golden_relevant(f)) return;
    char buf[200];
    if (can::co::format_candump(f, 0, "vcan0", buf, sizeof buf) != 0) lines.emplace_back(buf);
  }
  std::string text() const {
    std::string s;
    for (const auto& l : lines) s += l;
    return s;
  }
};

inline std::string golden_dir() {
  const char* d = std::getenv("IVPF_GOLDEN_DIR");
  return d != nullptr ? d : IVPF_GOLDEN_DEFAULT_DIR;
}

// Compares `got` with golden file `name`; with IVPF_GOLDEN_RECORD=1 writes it instead.
// Returns an empty string when equal, else a description of the first difference.
inline std::string check_golden(const std::string& name, const std::string& got) {
  const std::string path = golden_dir() + "/" + name;
  if (const char* rec = std::getenv("IVPF_GOLDEN_RECORD"); rec != nullptr && rec[0] == '1') {
    std::ofstream(path) << got;
    return "";
  }
  std::ifstream in(path);
  if (!in) return "cannot read golden file " + path;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string want = ss.str();
  if (want == got) return "";
  std::istringstream a(want), b(got);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ea = !std::getline(a, la);
    const bool eb = !std::getline(b, lb);
    if (ea && eb) break;
    if (ea || eb || la != lb) {
      return name + " differs at line " + std::to_string(line) + ": want '" + (ea ? "<end>" : la) + "' got '" +
             (eb ? "<end>" : lb) + "'";
    }
  }
  return name + " differs";
}

}  // namespace cantest
