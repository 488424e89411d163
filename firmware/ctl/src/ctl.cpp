// ivpf-ctl (see ctl.hpp, docs/operate.md): CLI11 over a line-oriented client of the socket.
#include "firmware/ctl/ctl.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace firmware::ctl {

namespace {

using json = nlohmann::json;

constexpr const char* kDefaultSocket = "/run/ivpf/ivpf-fw.sock";
constexpr int kReplyTimeoutMs = 5000;

// One connection to the controller: lines out, lines in.
class Connection {
 public:
  Connection() = default;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool open(const std::string& path, std::string& why) {
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    if (path.empty() || path.size() >= sizeof a.sun_path) {
      why = "socket path too long";
      return false;
    }
    std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0 || ::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {  // NOLINT
      char buf[128];
      why = strerror_r(errno, buf, sizeof buf);  // GNU: the message, in buf or static
      return false;
    }
    return true;
  }
  bool send(const std::string& line) {
    const std::string s = line + "\n";
    std::size_t off = 0;
    while (off < s.size()) {
      const ssize_t n = ::send(fd_, s.data() + off, s.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return false;
      off += static_cast<std::size_t>(n);
    }
    return true;
  }
  // The next line; false on end of stream, an error or (timeout_ms >= 0) the timeout.
  bool read_line(std::string& line, int timeout_ms) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      const std::size_t nl = buf_.find('\n');
      if (nl != std::string::npos) {
        line = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        return true;
      }
      int wait = -1;
      if (timeout_ms >= 0) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) return false;
        wait = static_cast<int>(left.count());
      }
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, wait) <= 0) {
        if (errno == EINTR) continue;
        return false;
      }
      char chunk[4096];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n <= 0) return false;
      buf_.append(chunk, static_cast<std::size_t>(n));
    }
  }

 private:
  int fd_ = -1;
  std::string buf_;
};

struct Common {
  std::string socket;
  bool json_out = false;
};

struct GoalArgs {
  std::vector<double> pose;  // x y z [qw qx qy qz]
  double tolerance = 0.01;
  double dwell = 0.0;
  double speed_scale = 1.0;
  double timeout = 0.0;
  bool wait = false;
  double wait_s = 0.0;       // 0: no limit
};

class Tool {
 public:
  Tool(std::FILE* out, std::FILE* err, std::FILE* in) : out_(out), err_(err), in_(in) {}

  Common common;

  int connect() {
    std::string why;
    if (!conn_.open(common.socket, why)) {
      std::fprintf(err_, "ivpf-ctl: no controller at %s: %s\n", common.socket.c_str(), why.c_str());
      return kCtlNoController;
    }
    return -1;
  }

  // Sends a request, reads the reply to it (the messages of a subscription before it are kept).
  int request(const json& req, json& reply) {
    if (!conn_.send(req.dump())) return gone();
    std::string line;
    for (;;) {
      if (!conn_.read_line(line, kReplyTimeoutMs)) return gone();
      json j = json::parse(line, nullptr, false);
      if (j.is_object() && j.contains("ok")) {
        reply = std::move(j);
        break;
      }
      pending_.push_back(line);
    }
    if (reply.value("ok", false)) return -1;
    if (common.json_out) {
      std::fprintf(out_, "%s\n", reply.dump().c_str());
    } else {
      std::fprintf(err_, "ivpf-ctl: rejected: %s: %s\n", reply.value("error", std::string("?")).c_str(),
                   reply.value("message", std::string()).c_str());
    }
    return kCtlRejected;
  }

  int simple(const char* cmd, const json& extra = json::object()) {
    if (const int rc = connect(); rc >= 0) return rc;
    json req = extra;
    req["v"] = 1;
    req["cmd"] = cmd;
    json reply;
    if (const int rc = request(req, reply); rc >= 0) return rc;
    if (common.json_out) std::fprintf(out_, "%s\n", reply.dump().c_str());
    else std::fprintf(out_, "%s: ok\n", cmd);
    return kCtlArrived;
  }

  int status() {
    if (const int rc = connect(); rc >= 0) return rc;
    json reply;
    if (const int rc = request(json{{"v", 1}, {"cmd", "status"}}, reply); rc >= 0) return rc;
    if (common.json_out) {
      std::fprintf(out_, "%s\n", reply["status"].dump().c_str());
      return kCtlArrived;
    }
    const json& s = reply["status"];
    std::fprintf(out_, "state    %s%s%s\n", s.value("state", "?").c_str(), s["fault"].is_string() ? ", fault: " : "",
                 s["fault"].is_string() ? s["fault"].get<std::string>().c_str() : "");
    const json& p = s["tool"]["position"];
    if (p.is_array() && p.size() == 3 && p[0].is_number()) {
      std::fprintf(out_, "tool     (%.4f, %.4f, %.4f) m\n", p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    }
    std::fprintf(out_, "phase    %s", s.value("phase", "?").c_str());
    if (s["goal"].is_object()) {
      const json& g = s["goal"]["position"];
      std::fprintf(out_, ", goal %d at (%.4f, %.4f, %.4f), d0 %.4f m", s["goal"].value("id", 0), g[0].get<double>(),
                   g[1].get<double>(), g[2].get<double>(), s["d0_m"].is_number() ? s["d0_m"].get<double>() : 0.0);
    }
    std::fprintf(out_, ", %d queued, speed %.2f\n", s.value("queued", 0), s.value("speed", 1.0));
    if (s["closest_obstacle"].is_number()) {
      std::fprintf(out_, "closest  obstacle %d at %.4f m\n", s["closest_obstacle"].get<int>(),
                   s["min_distance_m"].is_number() ? s["min_distance_m"].get<double>() : 0.0);
    } else {
      std::fprintf(out_, "closest  no obstacle\n");
    }
    return kCtlArrived;
  }

  static json goal_json(const GoalArgs& a) {
    json g{{"position", {a.pose[0], a.pose[1], a.pose[2]}}, {"tolerance", a.tolerance}};
    if (a.pose.size() == 7) g["orientation"] = {a.pose[3], a.pose[4], a.pose[5], a.pose[6]};
    if (a.dwell > 0.0) g["dwell_s"] = a.dwell;
    if (a.speed_scale != 1.0) g["speed_scale"] = a.speed_scale;
    if (a.timeout > 0.0) g["timeout_s"] = a.timeout;
    return g;
  }

  int go(const GoalArgs& a) {
    if (a.pose.size() != 3 && a.pose.size() != 7) {
      std::fprintf(err_, "ivpf-ctl goto: give X Y Z or X Y Z QW QX QY QZ\n");
      return kCtlUsage;
    }
    json req = goal_json(a);
    req["v"] = 1;
    req["cmd"] = "goto";
    return send_goals(req, a.wait, a.wait_s);
  }

  int queue(const std::string& file, bool wait, double wait_s) {
    json goals = json::array();
    try {
      const YAML::Node doc = YAML::LoadFile(file);
      const YAML::Node list = doc.IsMap() && doc["goals"] ? doc["goals"] : doc;
      if (!list.IsSequence()) throw YAML::Exception(list.Mark(), "expected a list of goals");
      for (const YAML::Node& n : list) {
        GoalArgs g;
        g.pose = n["position"].as<std::vector<double>>();
        if (g.pose.size() != 3) throw YAML::Exception(n.Mark(), "position: expected 3 numbers");
        if (n["orientation"]) {
          for (double v : n["orientation"].as<std::vector<double>>()) g.pose.push_back(v);
          if (g.pose.size() != 7) throw YAML::Exception(n.Mark(), "orientation: expected 4 numbers");
        }
        if (n["tolerance"]) g.tolerance = n["tolerance"].as<double>();
        if (n["dwell_s"]) g.dwell = n["dwell_s"].as<double>();
        if (n["speed_scale"]) g.speed_scale = n["speed_scale"].as<double>();
        if (n["timeout_s"]) g.timeout = n["timeout_s"].as<double>();
        goals.push_back(goal_json(g));
      }
    } catch (const YAML::Exception& e) {
      std::fprintf(err_, "ivpf-ctl queue: %s: %s\n", file.c_str(), e.what());
      return kCtlUsage;
    }
    return send_goals(json{{"v", 1}, {"cmd", "queue"}, {"goals", goals}}, wait, wait_s);
  }

  int stream(double timeout) {
    if (const int rc = connect(); rc >= 0) return rc;
    char line[512];
    int worst = kCtlArrived;
    while (std::fgets(line, sizeof line, in_) != nullptr) {
      std::istringstream is(line);
      std::vector<double> v;
      double x = 0.0;
      while (is >> x) v.push_back(x);
      if (v.empty()) continue;
      if (v.size() != 3 && v.size() != 7) {
        std::fprintf(err_, "ivpf-ctl stream: expected X Y Z [QW QX QY QZ], got: %s", line);
        worst = kCtlRejected;
        continue;
      }
      json req{{"v", 1}, {"cmd", "stream"}, {"position", {v[0], v[1], v[2]}}, {"timeout_s", timeout}};
      if (v.size() == 7) req["orientation"] = {v[3], v[4], v[5], v[6]};
      json reply;
      const int rc = request(req, reply);
      if (rc == kCtlNoController) return rc;
      if (rc >= 0) worst = rc;
      else if (common.json_out) std::fprintf(out_, "%s\n", reply.dump().c_str());
    }
    return worst;
  }

  int watch(double telemetry_hz) {
    if (const int rc = connect(); rc >= 0) return rc;
    json reply;
    if (const int rc = request(json{{"v", 1}, {"cmd", "subscribe"}, {"events", true}, {"telemetry_hz", telemetry_hz}}, reply);
        rc >= 0) {
      return rc;
    }
    for (const std::string& l : pending_) print_message(l);
    pending_.clear();
    std::string line;
    while (conn_.read_line(line, -1)) print_message(line);
    return kCtlNoController;
  }

 private:
  int gone() {
    std::fprintf(err_, "ivpf-ctl: the controller at %s went away\n", common.socket.c_str());
    return kCtlNoController;
  }

  void print_message(const std::string& line) {
    if (common.json_out) {
      std::fprintf(out_, "%s\n", line.c_str());
      std::fflush(out_);
      return;
    }
    const json j = json::parse(line, nullptr, false);
    if (!j.is_object()) return;
    if (j.contains("telemetry")) {
      const json& s = j["telemetry"];
      std::fprintf(out_, "telemetry  %s %s d0 %s m\n", s.value("state", "?").c_str(), s.value("phase", "?").c_str(),
                   s["d0_m"].dump().c_str());
    } else if (j.value("event", "") == "state") {
      std::fprintf(out_, "state      %s%s%s\n", j.value("state", "?").c_str(), j["fault"].is_string() ? ": " : "",
                   j["fault"].is_string() ? j["fault"].get<std::string>().c_str() : "");
    } else if (j.contains("event")) {
      std::fprintf(out_, "t %8.3f s  goal %d %s%s%s (d0 %s m)\n", j.value("t_s", 0.0), j.value("goal", 0),
                   j.value("event", "?").c_str(), j.contains("reason") ? ": " : "",
                   j.contains("reason") ? j["reason"].get<std::string>().c_str() : "", j["d0_m"].dump().c_str());
    }
    std::fflush(out_);
  }

  // goto and queue: the goals, and with --wait their end.
  int send_goals(const json& req, bool wait, double wait_s) {
    if (const int rc = connect(); rc >= 0) return rc;
    json reply;
    if (wait) {  // subscribed first: no event of these goals can be missed
      if (const int rc = request(json{{"v", 1}, {"cmd", "subscribe"}, {"events", true}}, reply); rc >= 0) return rc;
    }
    if (const int rc = request(req, reply); rc >= 0) return rc;
    std::vector<int> ids;
    if (reply.contains("goal")) ids.push_back(reply["goal"].get<int>());
    if (reply.contains("goals")) {
      for (const json& id : reply["goals"]) ids.push_back(id.get<int>());
    }
    if (common.json_out) {
      std::fprintf(out_, "%s\n", reply.dump().c_str());
    } else {
      for (int id : ids) std::fprintf(out_, "goal %d accepted\n", id);
    }
    if (!wait || ids.empty()) return kCtlArrived;
    std::fflush(out_);
    std::set<int> open(ids.begin(), ids.end());
    const auto started = std::chrono::steady_clock::now();
    std::vector<std::string> lines = std::move(pending_);
    pending_.clear();
    for (std::size_t k = 0;; ++k) {
      std::string line;
      if (k < lines.size()) {
        line = lines[k];
      } else {
        int timeout = -1;
        if (wait_s > 0.0) {
          const double left = wait_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
          if (left <= 0.0) {
            std::fprintf(err_, "ivpf-ctl: --wait: not arrived within %.1f s\n", wait_s);
            return kCtlRejected;
          }
          timeout = static_cast<int>(left * 1000.0) + 1;
        }
        if (!conn_.read_line(line, timeout)) {
          if (wait_s > 0.0) continue;  // the timeout check above
          return gone();
        }
      }
      const json j = json::parse(line, nullptr, false);
      if (!j.is_object() || !j.contains("event")) continue;
      const std::string ev = j.value("event", "");
      if (common.json_out) {  // as it happens: a script reading the lines, or killing the client, has them all
        std::fprintf(out_, "%s\n", line.c_str());
        std::fflush(out_);
      }
      if (ev == "state") {
        const std::string st = j.value("state", "");
        if (st == "stopping" || st == "stopped" || st == "start-failed") {
          if (!common.json_out) {
            std::fprintf(out_, "stopped: %s\n", j["fault"].is_string() ? j["fault"].get<std::string>().c_str() : st.c_str());
          }
          return kCtlStopped;
        }
        continue;
      }
      const int id = j.value("goal", -1);
      if (open.count(id) == 0) continue;
      if (ev == "arrived") {
        if (!common.json_out) std::fprintf(out_, "goal %d arrived (t %.3f s, d0 %s m)\n", id, j.value("t_s", 0.0), j["d0_m"].dump().c_str());
        open.erase(id);
        if (open.empty()) return kCtlArrived;
      } else if (ev == "abandoned") {
        if (!common.json_out) std::fprintf(out_, "goal %d abandoned: %s\n", id, j.value("reason", "?").c_str());
        return kCtlRejected;
      }
    }
  }

  std::FILE* out_;
  std::FILE* err_;
  std::FILE* in_;
  Connection conn_;
  std::vector<std::string> pending_;  // messages read while waiting for a reply
};

}  // namespace

int run_ctl(int argc, const char* const* argv, std::FILE* out, std::FILE* err, std::FILE* in) {
  Tool tool(out, err, in);
  CLI::App app{"ivpf-ctl: the operator's client of ivpf-fw's command socket (docs/operate.md).\n"
               "Exit codes: 0 done/arrived, 1 rejected or abandoned, 2 usage, 3 stopped, 4 no controller."};
  app.require_subcommand(1);
  // NOLINTNEXTLINE(concurrency-mt-unsafe): read once, before any thread
  const char* env = std::getenv("IVPF_SOCKET");
  tool.common.socket = env != nullptr ? env : kDefaultSocket;
  app.add_option("--socket", tool.common.socket, "the controller's command socket (env IVPF_SOCKET)")->capture_default_str();
  app.add_flag("--json", tool.common.json_out, "print the protocol's JSON lines (for scripts)");
  int rc = kCtlArrived;

  app.add_subcommand("status", "state, tool pose, current goal, d0, closest obstacle")->callback([&] { rc = tool.status(); });

  auto go = std::make_shared<GoalArgs>();
  CLI::App* go_cmd = app.add_subcommand("goto", "send the arm to X Y Z [QW QX QY QZ] (replaces the queue)");
  go_cmd->add_option("pose", go->pose, "X Y Z [QW QX QY QZ] (m, unit quaternion)")->required()->expected(3, 7);
  go_cmd->add_option("--tolerance", go->tolerance, "arrived within this (m)")->capture_default_str();
  go_cmd->add_option("--dwell", go->dwell, "stay this long after the arrival (s)");
  go_cmd->add_option("--speed-scale", go->speed_scale, "(0, 1]");
  go_cmd->add_option("--timeout", go->timeout, "abandoned when not arrived this long after it started (s)");
  go_cmd->add_flag("--wait", go->wait, "wait for the arrival (exit 0), an abandonment (1) or a stop (3)");
  go_cmd->add_option("--wait-limit", go->wait_s, "with --wait: give up after this long (s; exit 1)");
  go_cmd->callback([&] { rc = tool.go(*go); });

  auto qfile = std::make_shared<std::string>();
  auto qwait = std::make_shared<bool>(false);
  auto qlimit = std::make_shared<double>(0.0);
  CLI::App* q_cmd = app.add_subcommand("queue", "append the goals of a YAML list (position, orientation, tolerance, dwell_s, speed_scale, timeout_s)");
  q_cmd->add_option("file", *qfile, "YAML file: a list of goals")->required();
  q_cmd->add_flag("--wait", *qwait, "wait until every goal arrived (0), one is abandoned (1) or the arm stops (3)");
  q_cmd->add_option("--wait-limit", *qlimit, "with --wait: give up after this long (s; exit 1)");
  q_cmd->callback([&] { rc = tool.queue(*qfile, *qwait, *qlimit); });

  auto stimeout = std::make_shared<double>(0.2);
  CLI::App* s_cmd = app.add_subcommand("stream", "stream poses from stdin, one 'X Y Z [QW QX QY QZ]' a line");
  s_cmd->add_option("--timeout", *stimeout, "the arm holds when no pose came for this long (s)")->capture_default_str();
  s_cmd->callback([&] { rc = tool.stream(*stimeout); });

  app.add_subcommand("cancel", "abandon the current goal and the queue; the arm holds")->callback([&] { rc = tool.simple("cancel"); });
  app.add_subcommand("stop", "controlled stop (always wins)")->callback([&] { rc = tool.simple("stop"); });
  app.add_subcommand("recover", "fault reset and start-up after a stop")->callback([&] { rc = tool.simple("recover"); });
  auto speed = std::make_shared<double>(1.0);
  CLI::App* sp_cmd = app.add_subcommand("speed", "the speed override S in [0, 1]");
  sp_cmd->add_option("S", *speed, "override")->required();
  sp_cmd->callback([&] { rc = tool.simple("speed", json{{"value", *speed}}); });

  auto hz = std::make_shared<double>(0.0);
  CLI::App* w_cmd = app.add_subcommand("watch", "print events (and telemetry) as they happen");
  w_cmd->add_option("--telemetry-hz", *hz, "also the status at this rate (0-50)");
  w_cmd->callback([&] { rc = tool.watch(*hz); });

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fprintf(out, "%s", app.help().c_str());
    return kCtlArrived;
  } catch (const CLI::ParseError& e) {
    std::fprintf(err, "ivpf-ctl: error: %s\nRun with --help for usage.\n", e.what());
    return kCtlUsage;
  }
  return rc;
}

}  // namespace firmware::ctl
