// The command socket's protocol (see protocol.hpp, docs/operate.md).
#include "firmware/command/protocol.hpp"

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "firmware/cycle/control_cycle.hpp"
#include "hal/base/enum_names.hpp"

namespace firmware::command {

namespace {

using json = nlohmann::json;

constexpr hal::EnumNames<CommandKind::kSubscribe> kCommandNames{"goto",    "queue", "stream", "cancel",   "stop",
                                                                "recover", "speed", "status", "subscribe"};

// A field of a request: typed reads that fill `error` naming the field on the first problem.
class Fields {
 public:
  Fields(const json& j, std::string prefix, RequestError& error) : j_(j), prefix_(std::move(prefix)), error_(error) {}
  [[nodiscard]] bool ok() const { return error_.code.empty(); }
  [[nodiscard]] bool has(const char* key) const { return j_.contains(key); }
  void fail(const char* code, const std::string& key, const std::string& what) {
    if (ok()) {
      error_.code = code;
      error_.message = prefix_ + key + ": " + what;
    }
  }
  double number(const char* key, double def) {
    if (!ok() || !has(key)) return def;
    const json& v = j_.at(key);
    if (!v.is_number()) {
      fail("wrong-type", key, "expected a number");
      return def;
    }
    return v.get<double>();
  }
  // A number in [lo, hi] (NaN never is).
  double ranged(const char* key, double def, double lo, double hi) {
    const double v = number(key, def);
    if (ok() && !(v >= lo && v <= hi)) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "must be in [%g, %g]", lo, hi);
      fail("bad-value", key, buf);
    }
    return v;
  }
  bool boolean(const char* key, bool def) {
    if (!ok() || !has(key)) return def;
    const json& v = j_.at(key);
    if (!v.is_boolean()) {
      fail("wrong-type", key, "expected true or false");
      return def;
    }
    return v.get<bool>();
  }
  // An array of exactly N numbers.
  template <std::size_t N>
  bool numbers(const char* key, double (&out)[N]) {
    if (!ok()) return false;
    if (!has(key)) {
      fail("missing-field", key, "missing");
      return false;
    }
    const json& v = j_.at(key);
    const std::string want = "expected " + std::to_string(N) + " numbers";
    if (!v.is_array() || v.size() != N) {
      fail("wrong-type", key, want);
      return false;
    }
    for (std::size_t i = 0; i < N; ++i) {
      if (!v[i].is_number()) {
        fail("wrong-type", key, want);
        return false;
      }
      out[i] = v[i].get<double>();
    }
    return true;
  }
  void only(std::initializer_list<const char*> keys) {
    if (!ok()) return;
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      bool known = false;
      for (const char* k : keys) known = known || it.key() == k;
      if (!known) {
        fail("unknown-field", it.key(), "not a field of this command");
        return;
      }
    }
  }

 private:
  const json& j_;
  std::string prefix_;
  RequestError& error_;
};

// A goal's fields (goto, stream, each of queue's goals).
GoalSpec read_goal(Fields& f) {
  GoalSpec g;
  double p[3] = {0.0, 0.0, 0.0};
  if (f.numbers("position", p)) g.position = kinematics::Vec3(p[0], p[1], p[2]);
  if (f.has("orientation")) {
    double q[4] = {1.0, 0.0, 0.0, 0.0};
    if (f.numbers("orientation", q)) {
      g.orientation = kinematics::Quat(q[0], q[1], q[2], q[3]);  // its norm is the goal check's
      g.has_orientation = true;
    }
  }
  g.tolerance = f.number("tolerance", g.tolerance);    // range: the goal check (bad-tolerance)
  g.dwell_s = f.ranged("dwell_s", 0.0, 0.0, 3600.0);
  g.speed_scale = f.ranged("speed_scale", 1.0, 0.0, 1.0);
  if (f.ok() && !(g.speed_scale > 0.0)) f.fail("bad-value", "speed_scale", "must be in (0, 1]");
  g.timeout_s = f.ranged("timeout_s", 0.0, 0.0, 86400.0);
  return g;
}

std::string number_text(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

const char* to_string(CommandKind k) noexcept { return kCommandNames.name(k); }

bool parse_request(std::string_view line, Request& out, RequestError& error) {
  error = RequestError{};
  out = Request{};
  if (line.size() >= kMaxLine) {
    error.code = "line-too-long";
    error.message = "a request is at most " + std::to_string(kMaxLine - 1) + " bytes";
    return false;
  }
  const json j = json::parse(line.begin(), line.end(), nullptr, false);
  if (j.is_discarded()) {
    error.code = "malformed-json";
    error.message = "not a JSON object on one line";
    return false;
  }
  if (!j.is_object()) {
    error.code = "not-an-object";
    error.message = "a request is a JSON object";
    return false;
  }
  Fields f(j, "", error);
  if (j.contains("req")) {
    const json& r = j.at("req");
    if (!r.is_number_integer()) {
      f.fail("wrong-type", "req", "expected an integer");
      return false;
    }
    out.has_req = error.has_req = true;
    out.req = error.req = r.get<std::int64_t>();
  }
  if (j.contains("v")) {
    const json& v = j.at("v");
    if (!v.is_number_integer() || v.get<std::int64_t>() != kProtocolVersion) {
      error.code = "unsupported-version";
      error.message = "this controller speaks protocol version " + std::to_string(kProtocolVersion);
      return false;
    }
  }
  if (!j.contains("cmd")) {
    f.fail("missing-field", "cmd", "missing");
    return false;
  }
  if (!j.at("cmd").is_string()) {
    f.fail("wrong-type", "cmd", "expected a string");
    return false;
  }
  const std::string cmd = j.at("cmd").get<std::string>();
  if (!kCommandNames.parse(cmd, out.kind)) {
    error.code = "unknown-command";
    error.message = "'" + cmd.substr(0, 64) + "' (goto, queue, stream, cancel, stop, recover, speed, status, subscribe)";
    return false;
  }
  switch (out.kind) {
    case CommandKind::kGoto:
      f.only({"v", "req", "cmd", "position", "orientation", "tolerance", "dwell_s", "speed_scale", "timeout_s"});
      out.goals.push_back(read_goal(f));
      break;
    case CommandKind::kStream:
      f.only({"v", "req", "cmd", "position", "orientation", "tolerance", "timeout_s"});
      if (f.ok()) {
        out.goals.push_back(read_goal(f));
        out.value = f.ranged("timeout_s", kDefaultStreamTimeout, 0.0, kMaxStreamTimeout);
        if (f.ok() && !(out.value > 0.0)) f.fail("bad-value", "timeout_s", "must be > 0");
        out.goals.back().timeout_s = 0.0;
      }
      break;
    case CommandKind::kQueue: {
      f.only({"v", "req", "cmd", "goals"});
      if (!f.ok()) break;
      if (!j.contains("goals")) {
        f.fail("missing-field", "goals", "missing");
        break;
      }
      const json& goals = j.at("goals");
      if (!goals.is_array() || goals.empty()) {
        f.fail("wrong-type", "goals", "expected a list of goals");
        break;
      }
      if (goals.size() > static_cast<std::size_t>(cycle::kGoalQueueCapacity)) {
        error.code = "too-many-goals";
        error.message = "goals: at most " + std::to_string(cycle::kGoalQueueCapacity);
        break;
      }
      for (std::size_t i = 0; i < goals.size() && f.ok(); ++i) {
        const std::string prefix = "goals[" + std::to_string(i) + "].";
        if (!goals[i].is_object()) {
          f.fail("wrong-type", "goals[" + std::to_string(i) + "]", "expected an object");
          break;
        }
        Fields g(goals[i], prefix, error);
        g.only({"position", "orientation", "tolerance", "dwell_s", "speed_scale", "timeout_s"});
        out.goals.push_back(read_goal(g));
      }
      break;
    }
    case CommandKind::kSpeed:
      f.only({"v", "req", "cmd", "value"});
      if (f.ok() && !j.contains("value")) f.fail("missing-field", "value", "missing");
      out.value = f.ranged("value", 1.0, 0.0, 1.0);
      break;
    case CommandKind::kSubscribe:
      f.only({"v", "req", "cmd", "events", "telemetry_hz"});
      out.events = f.boolean("events", true);
      out.telemetry_hz = f.ranged("telemetry_hz", 0.0, 0.0, kMaxTelemetryHz);
      break;
    case CommandKind::kCancel:
    case CommandKind::kStop:
    case CommandKind::kRecover:
    case CommandKind::kStatus:
      f.only({"v", "req", "cmd"});
      break;
  }
  return error.code.empty();
}

std::string ok_reply(const Request& r, const std::string& fields_json) {
  std::string s = "{\"v\":" + std::to_string(kProtocolVersion);
  if (r.has_req) s += ",\"req\":" + std::to_string(r.req);
  s += std::string(",\"ok\":true,\"cmd\":\"") + to_string(r.kind) + "\"";
  if (!fields_json.empty()) s += "," + fields_json;
  return s + "}\n";
}

std::string error_reply(bool has_req, std::int64_t req, const std::string& code, const std::string& message) {
  json j;
  j["v"] = kProtocolVersion;
  if (has_req) j["req"] = req;
  j["ok"] = false;
  j["error"] = code;
  // Messages quote the client's own text: dump() escapes it, invalid UTF-8 replaced.
  j["message"] = message;
  return j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

std::string status_json(const cycle::CycleStatus& s) {
  const auto arr = [](const auto& a) {
    std::string o = "[";
    for (std::size_t i = 0; i < a.size(); ++i) o += (i ? "," : "") + number_text(a[i]);
    return o + "]";
  };
  std::string o = "{";
  o += std::string("\"state\":\"") + cycle::to_string(static_cast<cycle::State>(s.state)) + "\"";
  o += std::string(",\"fault\":") +
       (s.cause == 0 ? std::string("null") : "\"" + std::string(cycle::to_string(static_cast<cycle::FaultCause>(s.cause))) + "\"");
  o += ",\"cycle\":" + std::to_string(s.cycle);
  o += ",\"q\":" + arr(s.q);
  o += ",\"tool\":{\"position\":" + arr(s.tool_position) + ",\"orientation\":" + arr(s.tool_orientation) + "}";
  o += std::string(",\"phase\":\"") + cycle::to_string(s.phase) + "\"";
  if (s.phase == cycle::GoalPhase::kIdle) {
    o += ",\"goal\":null";
  } else {
    const kinematics::Vec3& p = s.goal.target.position;
    o += ",\"goal\":{\"id\":" + std::to_string(s.goal.id) + ",\"position\":[" + number_text(p.x()) + "," +
         number_text(p.y()) + "," + number_text(p.z()) + "],\"tolerance\":" + number_text(s.goal.tolerance) + "}";
  }
  o += ",\"queued\":" + std::to_string(s.queued);
  o += ",\"speed\":" + number_text(s.speed_override);
  o += ",\"d0_m\":" + number_text(s.d0_m);
  o += ",\"closest_obstacle\":" + (s.closest_obstacle < 0 ? std::string("null") : std::to_string(s.closest_obstacle));
  o += ",\"min_distance_m\":" + number_text(s.min_distance_m);
  o += ",\"layers\":{\"safety\":" + std::to_string(s.safety) + ",\"route\":" + std::to_string(s.route) +
       ",\"envelope_scale\":" + number_text(s.envelope_scale) + "}";
  o += ",\"obstacles\":" + std::to_string(s.obstacles.count);
  return o + "}";
}

std::string event_message(const cycle::GoalEvent& e, std::uint64_t t0_us) {
  std::string s = "{\"v\":" + std::to_string(kProtocolVersion) + ",\"event\":\"" + cycle::to_string(e.kind) + "\"";
  s += ",\"goal\":" + std::to_string(e.goal);
  if (e.kind == cycle::GoalEventKind::kAbandoned) s += std::string(",\"reason\":\"") + cycle::to_string(e.reason) + "\"";
  s += ",\"cycle\":" + std::to_string(e.cycle);
  s += ",\"t_s\":" + number_text(e.t_us >= t0_us ? static_cast<double>(e.t_us - t0_us) * 1e-6 : 0.0);
  s += ",\"d0_m\":" + number_text(e.d0_m);
  return s + "}\n";
}

std::string state_message(const cycle::CycleStatus& s) {
  std::string m = "{\"v\":" + std::to_string(kProtocolVersion) + ",\"event\":\"state\",\"state\":\"" +
                  cycle::to_string(static_cast<cycle::State>(s.state)) + "\"";
  m += std::string(",\"fault\":") +
       (s.cause == 0 ? std::string("null") : "\"" + std::string(cycle::to_string(static_cast<cycle::FaultCause>(s.cause))) + "\"");
  return m + ",\"cycle\":" + std::to_string(s.cycle) + "}\n";
}

std::string telemetry_message(const cycle::CycleStatus& s) {
  return "{\"v\":" + std::to_string(kProtocolVersion) + ",\"telemetry\":" + status_json(s) + "}\n";
}

}  // namespace firmware::command
