// The command socket's server (firmware/command/server.hpp) over a temporary socket path, the
// cycle on hal's in-memory bus and feed. The test's thread plays both sides in turn: a client's
// line, a poll round of the server, cycles of the arm. Every check is a reply's content, a
// counter, a flag or a cycle's state; none a time.
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "firmware/command/server.hpp"
#include "kinematics/forward_kinematics.hpp"
#include "rig.hpp"

#include <CppUTest/TestHarness.h>

namespace {

struct ServerRig : fwtest::Rig {
  firmware::executive::OperatorCommands ops;
  std::unique_ptr<firmware::command::CommandServer> server;
  std::string dir;
  std::string path;
  std::uint64_t server_now = 1;

  explicit ServerRig(std::size_t max_output = 64 * 1024) {
    cfg.has_target = false;
    char tmpl[] = "/tmp/ivpf-cmd-XXXXXX";
    const char* d = mkdtemp(tmpl);
    CHECK(d != nullptr);
    dir = d;
    path = dir + "/fw.sock";
    make();
    server = std::make_unique<firmware::command::CommandServer>(*cc, ops, model.robot, nullptr, &model.cell);
    firmware::command::ServerOptions o;
    o.path = path;
    o.group = "";
    o.max_output = max_output;
    const hal::Result<> opened = server->open(o);
    CHECK_TEXT(opened.ok(), opened.ok() ? "" : opened.message().c_str());
  }
  ~ServerRig() {
    server.reset();
    ::rmdir(dir.c_str());
  }
  int connect_client() const {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
    CHECK_EQUAL(0, ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a));
    return fd;
  }
  void poll(int rounds = 1) {
    for (int i = 0; i < rounds; ++i) {
      server->poll_once(server_now, 0);
      server_now += 20000;
    }
  }
  // The drives follow the command for one cycle.
  void follow() {
    for (int j = 0; j < 6; ++j) {
      auto& f = bus.feedback.joints[static_cast<std::size_t>(j)];
      f.velocity_rad_s = bus.command.velocity_rad_s[static_cast<std::size_t>(j)];
      f.position_rad += f.velocity_rad_s * 0.004;
    }
    step();
  }
  ivpf::Vec3 tool() const {
    kinematics::JointVector q;
    for (int j = 0; j < 6; ++j) q[j] = bus.feedback.joints[static_cast<std::size_t>(j)].position_rad;
    kinematics::Data kin;
    kinematics::forward_kinematics(model.robot, q, kin);
    return kinematics::tool_pose(kin).translation();
  }
};

void write_all(int fd, const std::string& s) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL);
    CHECK(n > 0);
    off += static_cast<std::size_t>(n);
  }
}

// Every complete line the client has received so far (non-blocking).
std::vector<std::string> lines(int fd, std::string& pending) {
  char buf[8192];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n <= 0) break;
    pending.append(buf, static_cast<std::size_t>(n));
  }
  std::vector<std::string> out;
  for (std::size_t nl = pending.find('\n'); nl != std::string::npos; nl = pending.find('\n')) {
    out.push_back(pending.substr(0, nl));
    pending.erase(0, nl + 1);
  }
  return out;
}

// Sends a request and polls until its one reply line.
std::string ask(ServerRig& rig, int fd, const std::string& request) {
  write_all(fd, request + "\n");
  std::string pending;
  for (int i = 0; i < 20; ++i) {
    rig.poll();
    const std::vector<std::string> got = lines(fd, pending);
    if (!got.empty()) return got.front();
  }
  return "";
}

std::string vec(const ivpf::Vec3& p) {
  return "[" + std::to_string(p.x()) + "," + std::to_string(p.y()) + "," + std::to_string(p.z()) + "]";
}

}  // namespace

TEST_GROUP(CommandServer){};

TEST(CommandServer, GivenNoCycleYet_ThenStatusIsNotReady_AndAfterOneItIs) {
  ServerRig rig;
  const int fd = rig.connect_client();
  STRCMP_CONTAINS("\"error\":\"not-ready\"", ask(rig, fd, R"({"cmd":"status"})").c_str());
  rig.step();
  rig.step();
  const std::string s = ask(rig, fd, R"({"cmd":"status","req":5})");
  STRCMP_CONTAINS("\"req\":5,\"ok\":true", s.c_str());
  STRCMP_CONTAINS("\"state\":\"running\"", s.c_str());
  STRCMP_CONTAINS("\"phase\":\"idle\"", s.c_str());
  STRCMP_CONTAINS("\"protocol\":1", s.c_str());
  ::close(fd);
}

TEST(CommandServer, GivenAReachableGoto_ThenTheCycleTakesItAndTheSubscriberSeesItArrive) {
  ServerRig rig;
  rig.feed.list.items[0].position_m = {-0.6, -0.6, 0.9};  // the sphere out of the way
  rig.step();
  const int fd = rig.connect_client();
  const int watcher = rig.connect_client();
  STRCMP_CONTAINS("\"ok\":true", ask(rig, watcher, R"({"cmd":"subscribe","events":true})").c_str());
  const ivpf::Vec3 goal = rig.tool() + ivpf::Vec3(0.05, 0.0, 0.0);
  const std::string reply = ask(rig, fd, std::string(R"({"cmd":"goto","position":)") + vec(goal) + "}");
  STRCMP_CONTAINS("\"ok\":true,\"cmd\":\"goto\",\"goal\":1", reply.c_str());
  std::string pending;
  std::vector<std::string> events;
  for (int i = 0; i < 1500; ++i) {
    rig.follow();
    rig.poll();
    for (const std::string& l : lines(watcher, pending)) events.push_back(l);
  }
  bool started = false;
  bool arrived = false;
  for (const std::string& e : events) {
    started = started || e.find("\"event\":\"started\",\"goal\":1") != std::string::npos;
    arrived = arrived || e.find("\"event\":\"arrived\",\"goal\":1") != std::string::npos;
  }
  CHECK(started);
  CHECK(arrived);
  CHECK((rig.tool() - goal).norm() < 0.01);
  CHECK_EQUAL(1U, rig.cc->counters().goal_commands);
  ::close(fd);
  ::close(watcher);
}

TEST(CommandServer, GivenAnArrivalAfterTheLastPoll_WhenTheServerFinishes_ThenTheSubscriberStillSeesIt) {
  // ivpf-fw under exit_on_arrival: the cycle ends in the cycle of the last arrival, before the
  // server's next round; its last round (finish) must still tell the subscriber.
  ServerRig rig;
  rig.feed.list.items[0].position_m = {-0.6, -0.6, 0.9};
  rig.step();
  const int watcher = rig.connect_client();
  STRCMP_CONTAINS("\"ok\":true", ask(rig, watcher, R"({"cmd":"subscribe","events":true})").c_str());
  const ivpf::Vec3 goal = rig.tool() + ivpf::Vec3(0.05, 0.0, 0.0);
  STRCMP_CONTAINS("\"ok\":true", ask(rig, watcher, std::string(R"({"cmd":"goto","position":)") + vec(goal) + "}").c_str());
  for (int i = 0; i < 1500; ++i) rig.follow();  // no poll: the arrival waits in the event ring
  CHECK_EQUAL(1U, rig.cc->counters().goals_arrived);
  std::string pending;
  for (const std::string& e : lines(watcher, pending)) CHECK(e.find("\"arrived\"") == std::string::npos);
  rig.server->finish(rig.server_now);
  bool arrived = false;
  for (const std::string& e : lines(watcher, pending)) {
    arrived = arrived || e.find("\"event\":\"arrived\",\"goal\":1") != std::string::npos;
  }
  CHECK(arrived);
  ::close(watcher);
}

TEST(CommandServer, GivenAnUnreachableOrBlockedGoal_ThenRejectedByNameAndNothingHandedIn) {
  ServerRig rig;  // the sphere (r 8 cm) at (0.45, 0.1, 0.4)
  rig.step();
  const int fd = rig.connect_client();
  const std::string far = ask(rig, fd, R"({"cmd":"goto","position":[1.1,0,0.3]})");
  STRCMP_CONTAINS("\"error\":\"unreachable\"", far.c_str());
  STRCMP_CONTAINS("\"closest\":{\"position\":[", far.c_str());
  STRCMP_CONTAINS("the closest reachable tool point is", far.c_str());
  const std::string in = ask(rig, fd, R"({"cmd":"goto","position":[0.45,0.1,0.4]})");
  STRCMP_CONTAINS("\"error\":\"in-obstacle\"", in.c_str());
  STRCMP_CONTAINS("obstacle 1", in.c_str());
  STRCMP_CONTAINS("\"error\":\"orientation-not-unit\"",
                  ask(rig, fd, R"({"cmd":"goto","position":[0.3,-0.2,0.4],"orientation":[2,0,0,0]})").c_str());
  // A queue with one bad goal hands in none.
  const std::string q = ask(rig, fd, R"({"cmd":"queue","goals":[{"position":[0.3,-0.2,0.4]},{"position":[1.2,0,0.2]}]})");
  STRCMP_CONTAINS("\"error\":\"unreachable\"", q.c_str());
  STRCMP_CONTAINS("goals[1]", q.c_str());
  rig.step();
  CHECK_EQUAL(0U, rig.cc->counters().goal_commands);
  CHECK_EQUAL(4U, rig.server->counters().goals_rejected);
  ::close(fd);
}

TEST(CommandServer, GivenAGoalUnderTheMountingPlaneOrInAZoneOfTheCell_ThenRejectedNamingTheElement) {
  ServerRig rig;  // the configuration's cell: the mounting plane at z = 0
  ivpf::world::set_name(rig.model.cell.zones[0].name, "operator");
  rig.model.cell.zones[0].box = ivpf::geometry::Box{ivpf::Vec3(0.0, -0.55, 0.4), kinematics::Mat3::Identity(),
                                                    ivpf::Vec3(0.3, 0.1, 0.4)};
  rig.model.cell.num_zones = 1;
  rig.step();
  const int fd = rig.connect_client();
  const std::string low = ask(rig, fd, R"({"cmd":"goto","position":[0.4,0,-0.05]})");
  STRCMP_CONTAINS("\"error\":\"in-cell\"", low.c_str());
  STRCMP_CONTAINS("-0.0500 m from the cell's mounting plane", low.c_str());
  const std::string zone = ask(rig, fd, R"({"cmd":"goto","position":[0.0,-0.5,0.4],"tolerance":0.02})");
  STRCMP_CONTAINS("\"error\":\"in-keep-out\"", zone.c_str());
  STRCMP_CONTAINS("from the cell's operator (tolerance 0.0200 m)", zone.c_str());
  rig.step();
  CHECK_EQUAL(0U, rig.cc->counters().goal_commands);
  CHECK_EQUAL(2U, rig.server->counters().goals_rejected);
  ::close(fd);
}

TEST(CommandServer, GivenStopAndRecover_ThenTheOperatorFlagsAreSet) {
  ServerRig rig;
  rig.step();
  const int fd = rig.connect_client();
  CHECK_EQUAL(0, rig.ops.stop.load());
  STRCMP_CONTAINS("\"ok\":true,\"cmd\":\"stop\"", ask(rig, fd, R"({"cmd":"stop"})").c_str());
  CHECK_EQUAL(1, rig.ops.stop.load());
  STRCMP_CONTAINS("\"ok\":true,\"cmd\":\"recover\"", ask(rig, fd, R"({"cmd":"recover"})").c_str());
  CHECK_EQUAL(1, rig.ops.recover.load());
  ::close(fd);
}

TEST(CommandServer, GivenBadInput_ThenErrorRepliesAndTheConnectionStays) {
  ServerRig rig;
  rig.step();
  const int fd = rig.connect_client();
  STRCMP_CONTAINS("\"error\":\"malformed-json\"", ask(rig, fd, "{{{").c_str());
  STRCMP_CONTAINS("\"error\":\"unknown-command\"", ask(rig, fd, R"({"cmd":"dance"})").c_str());
  STRCMP_CONTAINS("\"error\":\"wrong-type\"", ask(rig, fd, R"({"cmd":"speed","value":"fast"})").c_str());
  STRCMP_CONTAINS("\"ok\":true", ask(rig, fd, R"({"cmd":"status"})").c_str());
  CHECK_EQUAL(1, rig.server->clients());
  ::close(fd);
}

TEST(CommandServer, GivenAHugeLine_ThenLineTooLongAndTheConnectionIsClosed) {
  ServerRig rig;
  rig.step();
  const int fd = rig.connect_client();
  write_all(fd, std::string(10000, 'x'));
  std::string pending;
  std::vector<std::string> got;
  for (int i = 0; i < 20 && got.empty(); ++i) {
    rig.poll();
    got = lines(fd, pending);
  }
  CHECK_EQUAL(1U, got.size());
  STRCMP_CONTAINS("\"error\":\"line-too-long\"", got[0].c_str());
  rig.poll(3);
  CHECK_EQUAL(0, rig.server->clients());
  char c = 0;
  CHECK_EQUAL(0, ::recv(fd, &c, 1, MSG_DONTWAIT));  // end of stream: the server closed it
  ::close(fd);
}

TEST(CommandServer, GivenASubscriberThatNeverReads_ThenItLosesMessagesAndOthersAreServed) {
  ServerRig rig(4096);
  rig.step();
  const int slow = rig.connect_client();
  int small = 4096;
  ::setsockopt(slow, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  write_all(slow, "{\"cmd\":\"subscribe\",\"telemetry_hz\":50}\n");
  for (int i = 0; i < 400; ++i) {  // 8 s of telemetry at 50 Hz, never read
    rig.step();
    rig.poll();
  }
  CHECK(rig.server->counters().dropped_messages > 0);
  const int other = rig.connect_client();
  STRCMP_CONTAINS("\"ok\":true", ask(rig, other, R"({"cmd":"status"})").c_str());
  CHECK_EQUAL(static_cast<int>(firmware::cycle::State::kRunning), static_cast<int>(rig.cc->state()));
  ::close(slow);
  ::close(other);
}

TEST(CommandServer, GivenAFloodOfCommands_ThenEachGetsAReplyAndTheRingIsNeverOverrun) {
  ServerRig rig;
  rig.step();
  const int fd = rig.connect_client();
  std::string flood;
  for (int i = 0; i < 200; ++i) flood += R"({"cmd":"speed","value":0.5})" "\n";
  write_all(fd, flood);
  std::string pending;
  int ok = 0;
  int busy = 0;
  for (int i = 0; i < 200 && ok + busy < 200; ++i) {
    rig.poll();
    for (const std::string& l : lines(fd, pending)) {
      ok += l.find("\"ok\":true") != std::string::npos ? 1 : 0;
      busy += l.find("\"error\":\"busy\"") != std::string::npos ? 1 : 0;
    }
  }
  CHECK_EQUAL(200, ok + busy);
  CHECK_EQUAL(static_cast<int>(firmware::cycle::ControlCycle::kGoalCommandRing), ok);  // no cycle ran: the ring filled
  rig.step();
  CHECK_EQUAL(static_cast<unsigned>(ok), rig.cc->counters().goal_commands);  // every accepted one taken
  ::close(fd);
}

TEST(CommandServer, GivenTheSocketFile_ThenItIsMode0660_AndAnotherUidCannotConnect) {
  ServerRig rig;
  struct stat st{};
  CHECK_EQUAL(0, ::stat(rig.path.c_str(), &st));
  CHECK_EQUAL(0660U, static_cast<unsigned>(st.st_mode & 0777U));
  if (::geteuid() != 0) {
    std::printf("\n  (not root: the second uid's connect is not tried)");
    return;
  }
  // A child as nobody (65534), outside the socket's group: its connect is refused.
  ::chmod(rig.dir.c_str(), 0755);
  const pid_t child = ::fork();
  if (child == 0) {
    if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(3);
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, rig.path.c_str(), sizeof a.sun_path - 1);
    const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    ::_exit(rc != 0 && errno == EACCES ? 0 : 1);
  }
  int status = 0;
  CHECK_EQUAL(child, ::waitpid(child, &status, 0));
  CHECK(WIFEXITED(status));
  CHECK_EQUAL(0, WEXITSTATUS(status));
}
