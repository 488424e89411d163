// The command socket's server (see server.hpp, docs/operate.md).
#include "firmware/command/server.hpp"

#include <fcntl.h>
#include <grp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "ivpf/geometry/shapes.hpp"
#include "ivpf/world/goal_check.hpp"

namespace firmware::command {

struct CommandServer::Client {
  int fd = -1;
  uid_t uid = 0;
  pid_t pid = 0;
  std::string in;
  std::string out;
  bool events = false;
  double telemetry_hz = 0.0;
  std::uint64_t next_telemetry_us = 0;
  bool closing = false;        // flush what is queued, then close
  bool dead = false;           // close now
  std::uint32_t stream_id = 0;
  std::uint64_t streamed = 0;  // stream lines (logged every kStreamLogEvery)
};

namespace {

constexpr std::uint64_t kStreamLogEvery = 1000;
constexpr std::size_t kReadChunk = 4096;

bool set_nonblocking(int fd) {
  const int flags = fcntl(fd, F_GETFL, 0);
  return flags >= 0 && fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

std::string errno_text() {
  char buf[128];
  return strerror_r(errno, buf, sizeof buf);  // GNU: the message, in buf or static
}

kinematics::Quat quat_of(const std::array<double, 4>& wxyz) {
  return kinematics::Quat(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
}

std::string vec_text(const kinematics::Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.4f,%.4f,%.4f]", v.x(), v.y(), v.z());
  return buf;
}

}  // namespace

CommandServer::CommandServer(cycle::ControlCycle& cc, executive::OperatorCommands& ops, const kinematics::Model& robot,
                             std::FILE* log, const ivpf::world::Cell* cell) noexcept
    : cc_{cc}, ops_{ops}, robot_{robot}, cell_{cell}, log_{log} {}

CommandServer::~CommandServer() {
  for (const auto& c : clients_) ::close(c->fd);
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    ::unlink(options_.path.c_str());
  }
}

hal::Result<> CommandServer::open(const ServerOptions& o) {
  options_ = o;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (o.path.empty() || o.path.size() >= sizeof addr.sun_path) {
    return hal::failure("command socket: path '" + o.path + "' is empty or longer than " +
                        std::to_string(sizeof addr.sun_path - 1) + " bytes");
  }
  std::memcpy(addr.sun_path, o.path.c_str(), o.path.size() + 1);
  const auto* sa = reinterpret_cast<const sockaddr*>(&addr);  // NOLINT(cppcoreguidelines-pro-type-reinterpret-cast)
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return hal::failure("command socket: socket(): " + errno_text());
  // A socket file left by a controller that is gone is replaced; a live one is not.
  struct stat st{};
  if (::lstat(o.path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      ::close(fd);
      return hal::failure("command socket: " + o.path + " exists and is not a socket");
    }
    if (::connect(fd, sa, sizeof addr) == 0) {
      ::close(fd);
      return hal::failure("command socket: " + o.path + " is in use by another controller");
    }
    ::unlink(o.path.c_str());
  }
  const mode_t old_mask = ::umask(0117);  // created 0660
  const int bound = ::bind(fd, sa, sizeof addr);
  ::umask(old_mask);
  if (bound != 0) {
    const std::string why = errno_text();
    ::close(fd);
    return hal::failure("command socket: bind " + o.path + ": " + why);
  }
  if (::chmod(o.path.c_str(), 0660) != 0 || ::listen(fd, 16) != 0 || !set_nonblocking(fd)) {
    const std::string why = errno_text();
    ::close(fd);
    ::unlink(o.path.c_str());
    return hal::failure("command socket: " + o.path + ": " + why);
  }
  if (!o.group.empty()) {
    std::array<char, 4096> buf{};
    group g{};
    group* found = nullptr;
    if (::getgrnam_r(o.group.c_str(), &g, buf.data(), buf.size(), &found) == 0 && found != nullptr) {
      if (::chown(o.path.c_str(), static_cast<uid_t>(-1), found->gr_gid) != 0 && log_ != nullptr) {
        std::fprintf(log_, "ivpf-fw: command socket: chown to group %s: %s\n", o.group.c_str(), errno_text().c_str());
      }
    } else if (log_ != nullptr) {
      std::fprintf(log_, "ivpf-fw: command socket: no group '%s': %s stays in the process's group\n", o.group.c_str(),
                   o.path.c_str());
    }
  }
  listen_fd_ = fd;
  return {};
}

void CommandServer::run(const std::atomic<bool>& run) {
  const auto now_us = [] {
    const auto now = std::chrono::steady_clock::now().time_since_epoch();
    return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(now).count());
  };
  while (run.load()) poll_once(now_us(), 20);
  finish(now_us());
}

void CommandServer::finish(std::uint64_t now_us) {
  if (listen_fd_ < 0) return;
  broadcast_news(now_us);
  for (const auto& c : clients_) flush(*c);  // what the socket takes now; the rest is lost with it
}

void CommandServer::send(Client& c, const std::string& line, bool droppable) {
  // Replies are never dropped (the client stops being read from instead, read_client); events
  // and telemetry beyond the client's buffer are.
  if (droppable && c.out.size() + line.size() > options_.max_output) {
    ++counters_.dropped_messages;
    return;
  }
  c.out += line;
}

void CommandServer::flush(Client& c) {
  while (!c.out.empty()) {
    const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      c.out.erase(0, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return;
    c.dead = true;
    return;
  }
  if (c.closing) c.dead = true;
}

void CommandServer::accept_clients() {
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    ucred cred{};
    socklen_t len = sizeof cred;
    if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0) cred = ucred{};
    if (static_cast<int>(clients_.size()) >= options_.max_clients) {
      const std::string line = error_reply(false, 0, "too-many-clients",
                                           "at most " + std::to_string(options_.max_clients) + " clients");
      (void)::send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      ::close(fd);
      ++counters_.refused;
      continue;
    }
    auto c = std::make_unique<Client>();
    c->fd = fd;
    c->uid = cred.uid;
    c->pid = cred.pid;
    clients_.push_back(std::move(c));
    ++counters_.accepted;
  }
}

void CommandServer::read_client(Client& c) {
  // A client that does not read its replies is not read from until it does (its kernel buffer
  // then fills and its writes wait: backpressure on that client alone).
  if (c.out.size() > options_.max_output / 2 || c.closing) return;
  std::array<char, kReadChunk> buf{};
  const ssize_t n = ::recv(c.fd, buf.data(), buf.size(), MSG_DONTWAIT);
  if (n == 0) {
    c.closing = true;  // end of input: answer what came, then close
    return;
  }
  if (n < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) c.dead = true;
    return;
  }
  c.in.append(buf.data(), static_cast<std::size_t>(n));
  std::size_t start = 0;
  for (std::size_t nl = c.in.find('\n'); nl != std::string::npos; nl = c.in.find('\n', start)) {
    handle(c, std::string_view(c.in).substr(start, nl - start));
    start = nl + 1;
    if (c.closing) break;
  }
  c.in.erase(0, start);
  if (!c.closing && c.in.size() >= kMaxLine) {
    ++counters_.commands;
    ++counters_.errors;
    ++counters_.dropped_clients;
    send(c, error_reply(false, 0, "line-too-long",
                        "a request is at most " + std::to_string(kMaxLine - 1) + " bytes; connection closed"),
         false);
    c.in.clear();
    c.closing = true;
  }
}

void CommandServer::log_command(const Client& c, const Request& r, const char* detail) {
  if (log_ == nullptr) return;
  std::fprintf(log_, "ivpf-fw: command from uid %u (pid %d): %s%s%s\n", static_cast<unsigned>(c.uid),
               static_cast<int>(c.pid), to_string(r.kind), detail[0] != '\0' ? " " : "", detail);
}

void CommandServer::handle(Client& c, std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.empty()) return;
  ++counters_.commands;
  Request r;
  RequestError err;
  if (!parse_request(line, r, err)) {
    ++counters_.errors;
    if (log_ != nullptr) {
      std::fprintf(log_, "ivpf-fw: command from uid %u (pid %d) refused: %s: %s\n", static_cast<unsigned>(c.uid),
                   static_cast<int>(c.pid), err.code.c_str(), err.message.c_str());
    }
    send(c, error_reply(err.has_req, err.req, err.code, err.message), false);
    return;
  }
  if (r.kind != CommandKind::kStream) log_command(c, r, "");
  switch (r.kind) {
    case CommandKind::kStop:
      ops_.stop = 1;  // the executive's operator stop, whoever else commands
      send(c, ok_reply(r), false);
      return;
    case CommandKind::kRecover:
      ops_.recover = 1;
      send(c, ok_reply(r), false);
      return;
    case CommandKind::kStatus:
      if (!have_status_) {
        ++counters_.errors;
        send(c, error_reply(r.has_req, r.req, "not-ready", "the control cycle has not run yet"), false);
        return;
      }
      send(c, ok_reply(r, "\"protocol\":" + std::to_string(kProtocolVersion) + ",\"status\":" + status_json(status_)),
           false);
      return;
    case CommandKind::kSubscribe:
      c.events = r.events;
      c.telemetry_hz = r.telemetry_hz;
      c.next_telemetry_us = 0;
      send(c, ok_reply(r), false);
      return;
    case CommandKind::kCancel:
    case CommandKind::kSpeed: {
      cycle::GoalCommand gc;
      gc.kind = r.kind == CommandKind::kCancel ? cycle::GoalCommandKind::kCancel : cycle::GoalCommandKind::kSpeed;
      gc.value = r.value;
      if (!cc_.submit(gc)) {
        ++counters_.errors;
        send(c, error_reply(r.has_req, r.req, "busy", "the cycle's command ring is full; try again"), false);
        return;
      }
      send(c, ok_reply(r), false);
      return;
    }
    case CommandKind::kGoto:
    case CommandKind::kQueue:
    case CommandKind::kStream:
      goals(c, r);
      return;
  }
}

// goto, queue, stream: every goal checked against the newest status, then all handed in or none.
void CommandServer::goals(Client& c, const Request& r) {
  if (!have_status_) {
    ++counters_.errors;
    send(c, error_reply(r.has_req, r.req, "not-ready", "the control cycle has not run yet"), false);
    return;
  }
  kinematics::JointVector q;
  for (int j = 0; j < kinematics::kDof; ++j) q[j] = status_.q[static_cast<std::size_t>(j)];
  std::array<ivpf::geometry::Shape, hal::kMaxObstacles> shapes{};
  std::size_t n = 0;
  for (int i = 0; i < status_.obstacles.count && i < hal::kMaxObstacles; ++i) {
    const hal::Obstacle& o = status_.obstacles.items[static_cast<std::size_t>(i)];
    shapes[n++] = ivpf::geometry::shape_of(o.shape, kinematics::Vec3(o.position_m[0], o.position_m[1], o.position_m[2]),
                                           quat_of(o.orientation_wxyz).normalized(),
                                           kinematics::Vec3(o.size_m[0], o.size_m[1], o.size_m[2]));
  }
  const ivpf::world::GoalScene scene{std::span<const ivpf::geometry::Shape>(shapes.data(), n), {}, cell_};
  for (std::size_t i = 0; i < r.goals.size(); ++i) {
    const GoalSpec& g = r.goals[i];
    ivpf::world::GoalPose pose;
    pose.position = g.position;
    pose.orientation = g.orientation;
    pose.has_orientation = g.has_orientation;
    pose.tolerance = g.tolerance;
    const ivpf::world::GoalCheck check = ivpf::world::check_goal(robot_, q, pose, scene);
    if (check.accepted()) continue;
    ++counters_.errors;
    ++counters_.goals_rejected;
    std::string where = r.kind == CommandKind::kQueue ? "goals[" + std::to_string(i) + "]: " : "";
    std::string msg = where + "goal " + vec_text(g.position) + ": " + ivpf::world::to_string(check.rejection);
    if (check.rejection == ivpf::world::GoalRejection::kUnreachable) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "; the closest reachable tool point is %s, %.3f m from it",
                    vec_text(check.closest_position).c_str(), check.closest_error_m);
      msg += buf;
    } else if (check.index < 0 && cell_ != nullptr &&
               (check.rejection == ivpf::world::GoalRejection::kInCell ||
                check.rejection == ivpf::world::GoalRejection::kInKeepOut)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, ": %.4f m from the cell's %s (tolerance %.4f m)", check.distance_m,
                    ivpf::world::cell_element_name(*cell_, check.element), g.tolerance);
      msg += buf;
    } else if (check.rejection == ivpf::world::GoalRejection::kInObstacle) {
      char buf[128];
      std::snprintf(buf, sizeof buf, ": %.4f m from obstacle %d (tolerance %.4f m)", check.distance_m,
                    status_.obstacles.items[static_cast<std::size_t>(check.index)].id, g.tolerance);
      msg += buf;
    }
    if (log_ != nullptr) {
      std::fprintf(log_, "ivpf-fw: command from uid %u (pid %d) rejected: %s\n", static_cast<unsigned>(c.uid),
                   static_cast<int>(c.pid), msg.c_str());
    }
    std::string line = error_reply(r.has_req, r.req, ivpf::world::to_string(check.rejection), msg);
    if (check.rejection == ivpf::world::GoalRejection::kUnreachable) {
      // The closest reachable pose, for a client to offer instead.
      const kinematics::Vec3& p = check.closest_position;
      const kinematics::Quat& o = check.closest_orientation;
      char buf[200];
      std::snprintf(buf, sizeof buf, ",\"closest\":{\"position\":[%.6f,%.6f,%.6f],\"orientation\":[%.6f,%.6f,%.6f,%.6f]}}",
                    p.x(), p.y(), p.z(), o.w(), o.x(), o.y(), o.z());
      line.erase(line.size() - 2);  // "}\n"
      line += buf;
      line += "\n";
    }
    send(c, line, false);
    return;
  }
  // All of them fit in the ring, or none is handed in (one producer: the free space only grows).
  if (cc_.pending_goal_commands() + r.goals.size() > cycle::ControlCycle::kGoalCommandRing) {
    ++counters_.errors;
    send(c, error_reply(r.has_req, r.req, "busy", "the cycle's command ring is full; try again"), false);
    return;
  }
  std::string ids;
  for (std::size_t i = 0; i < r.goals.size(); ++i) {
    const GoalSpec& g = r.goals[i];
    cycle::GoalCommand gc;
    gc.kind = r.kind == CommandKind::kGoto    ? cycle::GoalCommandKind::kGoto
              : r.kind == CommandKind::kQueue ? cycle::GoalCommandKind::kQueue
                                              : cycle::GoalCommandKind::kStream;
    if (r.kind == CommandKind::kStream) {
      if (c.stream_id == 0) c.stream_id = next_goal_id_++;
      gc.goal.id = c.stream_id;
      gc.value = r.value;
    } else {
      gc.goal.id = next_goal_id_++;
    }
    gc.goal.target.position = g.position;
    gc.goal.target.has_orientation = g.has_orientation;
    if (g.has_orientation) gc.goal.target.orientation = g.orientation.normalized();
    gc.goal.tolerance = g.tolerance;
    gc.goal.dwell_s = g.dwell_s;
    gc.goal.speed_scale = g.speed_scale;
    gc.goal.timeout_s = g.timeout_s;
    cc_.submit(gc);
    ids += (i ? "," : "") + std::to_string(gc.goal.id);
    ++counters_.goals_accepted;
  }
  if (r.kind == CommandKind::kStream) {
    if (c.streamed++ % kStreamLogEvery == 0) {
      log_command(c, r, ("goal " + ids + " (logged every " + std::to_string(kStreamLogEvery) + " updates)").c_str());
    }
  } else {
    log_command(c, r, ("goal " + ids).c_str());
  }
  send(c, ok_reply(r, r.kind == CommandKind::kQueue ? "\"goals\":[" + ids + "]" : "\"goal\":" + ids), false);
}

void CommandServer::broadcast_news(std::uint64_t now_us) {
  if (cc_.read_status(status_)) {
    have_status_ = true;
    if (t0_us_ == 0 && status_.state == static_cast<std::uint8_t>(cycle::State::kRunning)) t0_us_ = status_.t_us;
    if (status_.state != last_state_ || status_.cause != last_cause_) {
      last_state_ = status_.state;
      last_cause_ = status_.cause;
      const std::string m = state_message(status_);
      for (const auto& c : clients_) {
        if (c->events) send(*c, m, true);
      }
    }
  }
  cycle::GoalEvent e;
  while (cc_.pop_goal_event(e)) {
    const std::string m = event_message(e, t0_us_);
    for (const auto& c : clients_) {
      if (c->events) send(*c, m, true);
    }
  }
  if (!have_status_) return;
  for (const auto& c : clients_) {
    if (!(c->telemetry_hz > 0.0) || now_us < c->next_telemetry_us) continue;
    send(*c, telemetry_message(status_), true);
    c->next_telemetry_us = now_us + static_cast<std::uint64_t>(std::llround(1e6 / c->telemetry_hz));
  }
}

void CommandServer::poll_once(std::uint64_t now_us, int timeout_ms) {
  if (listen_fd_ < 0) return;
  broadcast_news(now_us);
  for (const auto& c : clients_) flush(*c);
  std::vector<pollfd> fds;
  fds.reserve(clients_.size() + 1);
  fds.push_back(pollfd{listen_fd_, POLLIN, 0});
  for (const auto& c : clients_) {
    short ev = 0;
    if (c->out.size() <= options_.max_output / 2 && !c->closing) ev = static_cast<short>(ev | POLLIN);
    if (!c->out.empty()) ev = static_cast<short>(ev | POLLOUT);
    fds.push_back(pollfd{c->fd, ev, 0});
  }
  if (::poll(fds.data(), fds.size(), timeout_ms) > 0) {
    for (std::size_t i = 1; i < fds.size(); ++i) {
      Client& c = *clients_[i - 1];
      if ((fds[i].revents & (POLLERR | POLLNVAL)) != 0) c.dead = true;
      if ((fds[i].revents & (POLLIN | POLLHUP)) != 0) read_client(c);
      if ((fds[i].revents & POLLOUT) != 0) flush(c);
    }
    if ((fds[0].revents & POLLIN) != 0) accept_clients();
  }
  for (const auto& c : clients_) flush(*c);
  for (std::size_t i = 0; i < clients_.size();) {
    if (clients_[i]->dead) {
      ::close(clients_[i]->fd);
      clients_.erase(clients_.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  }
}

}  // namespace firmware::command
