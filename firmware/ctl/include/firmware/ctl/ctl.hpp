#pragma once
// ivpf-ctl, the operator's client of ivpf-fw's command socket (docs/operate.md): status, goto,
// queue FILE, stream, cancel, stop, recover, speed, watch. The whole tool is run_ctl() (main()
// only calls it), so the tests run it in process against a server on a temporary socket path.
//
// Exit codes a script can use:
inline constexpr int kCtlArrived = 0;       // done: the command was accepted (with --wait: arrived)
inline constexpr int kCtlRejected = 1;      // refused (a goal check, a bad request), or abandoned
inline constexpr int kCtlUsage = 2;         // the command line
inline constexpr int kCtlStopped = 3;       // --wait: the arm stopped (a fault, an operator stop)
inline constexpr int kCtlNoController = 4;  // no controller at the socket, or it went away
#include <cstdio>

namespace firmware::ctl {

int run_ctl(int argc, const char* const* argv, std::FILE* out, std::FILE* err, std::FILE* in);

}  // namespace firmware::ctl
