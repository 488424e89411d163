#pragma once
// The priority prefix of the firmware's log lines: "<N>" (sd-daemon(3)) when stderr is a journal
// stream, which journald reads and a terminal should not see; "" otherwise. Set once at start-up,
// read by every thread. No heap, no exceptions.
namespace firmware::executive {

// Syslog priorities for journald's "<N>" line prefix.
enum class Priority : int { kCrit = 2, kErr = 3, kWarning = 4, kNotice = 5, kInfo = 6 };

// The prefix of a log line: "<N>" when set_journal_prefixes(true), else "".
void set_journal_prefixes(bool on) noexcept;
const char* prio(Priority p) noexcept;

}  // namespace firmware::executive
