// The log lines' priority prefixes (firmware/executive/log.hpp).
#include "firmware/executive/log.hpp"

#include <atomic>

namespace firmware::executive {
namespace {

std::atomic<bool> g_journal_prefixes{false};

}  // namespace

void set_journal_prefixes(bool on) noexcept { g_journal_prefixes = on; }

const char* prio(Priority p) noexcept {
  if (!g_journal_prefixes.load(std::memory_order_relaxed)) return "";
  switch (p) {
    case Priority::kCrit: return "<2>";
    case Priority::kErr: return "<3>";
    case Priority::kWarning: return "<4>";
    case Priority::kNotice: return "<5>";
    case Priority::kInfo: return "<6>";
  }
  return "";
}

}  // namespace firmware::executive
