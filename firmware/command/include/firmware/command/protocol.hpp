#pragma once
// The command socket's protocol, version 1 (docs/operate.md): one JSON object per line in each
// direction. parse_request() reads a client's line into a Request or a named error; the reply
// and message writers make the lines the server sends. Off the cycle (the command thread):
// these allocate; they never throw and never crash on any input (a libFuzzer target runs them).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "firmware/cycle/goal_queue.hpp"
#include "firmware/cycle/status.hpp"
#include "kinematics/types.hpp"

namespace firmware::command {

inline constexpr int kProtocolVersion = 1;
inline constexpr std::size_t kMaxLine = 4096;       // bytes of a request, its newline included
inline constexpr double kDefaultStreamTimeout = 0.2;  // s
inline constexpr double kMaxStreamTimeout = 5.0;      // s
inline constexpr double kMaxTelemetryHz = 50.0;

enum class CommandKind : std::uint8_t { kGoto, kQueue, kStream, kCancel, kStop, kRecover, kSpeed, kStatus, kSubscribe };
const char* to_string(CommandKind k) noexcept;

// One goal as a client gives it (checked by the server before the cycle sees it).
struct GoalSpec {
  kinematics::Vec3 position = kinematics::Vec3::Zero();
  kinematics::Quat orientation = kinematics::Quat::Identity();
  bool has_orientation = false;
  double tolerance = 0.01;
  double dwell_s = 0.0;
  double speed_scale = 1.0;
  double timeout_s = 0.0;
};

struct Request {
  CommandKind kind = CommandKind::kStatus;
  bool has_req = false;
  std::int64_t req = 0;           // the client's request id, echoed in the reply
  std::vector<GoalSpec> goals;    // goto, stream: one; queue: 1..kGoalQueueCapacity
  double value = 0.0;             // speed: the override in [0, 1]; stream: the timeout [s]
  bool events = true;             // subscribe
  double telemetry_hz = 0.0;      // subscribe: 0 none, else (0, kMaxTelemetryHz]
};

// A request that could not be read: a code from the table of docs/operate.md and a message.
struct RequestError {
  std::string code;     // e.g. "malformed-json", "unknown-command", "wrong-type"
  std::string message;  // e.g. "position: expected 3 numbers"
  bool has_req = false;
  std::int64_t req = 0;
};

// Reads one line (without its newline). True and `out` filled, or false and `error`.
bool parse_request(std::string_view line, Request& out, RequestError& error);

// The lines the server writes (each ends in '\n').
std::string ok_reply(const Request& r, const std::string& fields_json = "");  // fields: `"k":v,...` or empty
std::string error_reply(bool has_req, std::int64_t req, const std::string& code, const std::string& message);
std::string status_json(const cycle::CycleStatus& s);  // the object of `status` and of telemetry
std::string event_message(const cycle::GoalEvent& e, std::uint64_t t0_us);
std::string state_message(const cycle::CycleStatus& s);
std::string telemetry_message(const cycle::CycleStatus& s);

}  // namespace firmware::command
