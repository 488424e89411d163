// firmware::app's service side: the systemd notification protocol against a datagram socket
// bound here, the watchdog interval systemd asks for, the journal stream test and the log
// prefixes, the CAN interface check.
#include <fcntl.h>
#include <net/if.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "alloc_counter.hpp"
#include "firmware/app/service.hpp"
#include "firmware/executive/log.hpp"

#include <CppUTest/TestHarness.h>

namespace {

// A service manager's end of the protocol: a SOCK_DGRAM socket bound to a path (or an abstract
// name), as systemd binds the one it names in $NOTIFY_SOCKET.
class ManagerSocket {
 public:
  explicit ManagerSocket(bool abstract) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un sa{};
    sa.sun_family = AF_UNIX;
    std::snprintf(name_, sizeof name_, "%s/ivpf-notify-%ld-%d", abstract ? "@" : "/tmp", static_cast<long>(getpid()),
                  counter_++);
    const std::size_t n = std::strlen(name_);
    std::memcpy(sa.sun_path, name_, n);
    if (abstract) sa.sun_path[0] = '\0';
    const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + n + (abstract ? 0 : 1));
    if (!abstract) ::unlink(name_);
    bound_ = ::bind(fd_, reinterpret_cast<const sockaddr*>(&sa), len) == 0;
    abstract_ = abstract;
  }
  ~ManagerSocket() {
    if (fd_ >= 0) ::close(fd_);
    if (!abstract_) ::unlink(name_);
  }
  ManagerSocket(const ManagerSocket&) = delete;
  ManagerSocket& operator=(const ManagerSocket&) = delete;
  [[nodiscard]] const char* name() const { return name_; }
  [[nodiscard]] bool bound() const { return bound_; }
  // The next datagram, or "<none>" when nothing is queued.
  std::string receive() {
    char buf[1024];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (n < 0) return "<none>";
    return {buf, static_cast<std::size_t>(n)};
  }

 private:
  static inline int counter_ = 0;
  int fd_ = -1;
  char name_[100] = "";
  bool bound_ = false;
  bool abstract_ = false;
};

}  // namespace

TEST_GROUP(Notify){};

TEST(Notify, GivenAPathSocket_WhenReadyAndStatusSent_ThenTheManagerReceivesThemAsOneDatagramEach) {
  ManagerSocket manager(false);
  CHECK(manager.bound());
  firmware::app::Notifier n;
  CHECK(n.open(manager.name()));
  CHECK(n.enabled());
  CHECK(n.send("READY=1\nSTATUS=running"));
  CHECK(n.send("STATUS=STOPPED: feedback missing, detail 0x2A"));
  STRCMP_EQUAL("READY=1\nSTATUS=running", manager.receive().c_str());
  STRCMP_EQUAL("STATUS=STOPPED: feedback missing, detail 0x2A", manager.receive().c_str());
  STRCMP_EQUAL("<none>", manager.receive().c_str());
  CHECK_EQUAL(std::uint64_t{2}, n.sent());
  CHECK_EQUAL(std::uint64_t{0}, n.failed());
}

TEST(Notify, GivenAnAbstractSocket_WhenWatchdogSent_ThenReceived) {
  ManagerSocket manager(true);
  CHECK(manager.bound());
  firmware::app::Notifier n;
  CHECK(n.open(manager.name()));
  CHECK(n.send("WATCHDOG=1", 10));
  STRCMP_EQUAL("WATCHDOG=1", manager.receive().c_str());
}

TEST(Notify, GivenNoNotifySocket_ThenDisabledAndNotAnError) {
  firmware::app::Notifier n;
  CHECK(n.open(nullptr));
  CHECK_FALSE(n.enabled());
  CHECK(n.open(""));
  CHECK_FALSE(n.send("READY=1"));
  CHECK_EQUAL(std::uint64_t{0}, n.sent());
}

TEST(Notify, GivenBadAddresses_ThenOpenFailsWithAReason) {
  firmware::app::Notifier n;
  CHECK_FALSE(n.open("relative/path"));
  STRCMP_CONTAINS("neither a path nor '@'", n.error());
  const std::string long_path = "/tmp/" + std::string(200, 'x');
  CHECK_FALSE(n.open(long_path.c_str()));
  STRCMP_CONTAINS("longer than", n.error());
  CHECK_FALSE(n.open("/nonexistent-dir/notify"));
  STRCMP_CONTAINS("connect", n.error());
  CHECK_FALSE(n.enabled());
}

TEST(Notify, GivenTheManagerWentAway_WhenSending_ThenCountedAsFailedNotFatal) {
  firmware::app::Notifier n;
  {
    ManagerSocket manager(false);
    CHECK(n.open(manager.name()));
  }
  CHECK_FALSE(n.send("WATCHDOG=1"));
  CHECK_EQUAL(std::uint64_t{1}, n.failed());
}

TEST(Notify, WatchdogPingAllocatesNothing) {
  ManagerSocket manager(false);
  firmware::app::Notifier n;
  CHECK(n.open(manager.name()));
  firmware::executive::WatchdogSchedule w(1000000);
  ivpf::test::AllocScope scope;
  int sent = 0;
  for (std::uint64_t t = 1000; t < 3000000; t += 4000) {
    if (w.due(t) && n.send("WATCHDOG=1", 10)) ++sent;
  }
  const ivpf::test::AllocStats s = scope.stats();
  if (ivpf::test::alloc_counting_available()) CHECK_EQUAL(std::uint64_t{0}, s.allocations);
  LONGS_EQUAL(6, sent);  // every 0.5 s over 3 s
}

TEST_GROUP(Watchdog){};

TEST(Watchdog, IntervalFromTheEnvironment) {
  CHECK_EQUAL(std::uint64_t{2000000}, firmware::app::watchdog_interval_us("2000000", nullptr, 42));
  CHECK_EQUAL(std::uint64_t{2000000}, firmware::app::watchdog_interval_us("2000000", "42", 42));
  CHECK_EQUAL(std::uint64_t{0}, firmware::app::watchdog_interval_us("2000000", "43", 42));  // meant for another process
  CHECK_EQUAL(std::uint64_t{0}, firmware::app::watchdog_interval_us(nullptr, nullptr, 42));
  CHECK_EQUAL(std::uint64_t{0}, firmware::app::watchdog_interval_us("0", nullptr, 42));
  CHECK_EQUAL(std::uint64_t{0}, firmware::app::watchdog_interval_us("2s", nullptr, 42));
  CHECK_EQUAL(std::uint64_t{0}, firmware::app::watchdog_interval_us("-5", nullptr, 42));
}

TEST_GROUP(Journal) {
  void teardown() override { firmware::executive::set_journal_prefixes(false); }
};

TEST(Journal, GivenTheStreamOfThisFd_ThenJournal_OtherwiseNot) {
  int fds[2];
  CHECK(::pipe(fds) == 0);
  struct stat st {};
  CHECK(::fstat(fds[1], &st) == 0);
  char env[64];
  std::snprintf(env, sizeof env, "%llu:%llu", static_cast<unsigned long long>(st.st_dev),
                static_cast<unsigned long long>(st.st_ino));
  CHECK(firmware::app::journal_stream(env, fds[1]));
  std::snprintf(env, sizeof env, "%llu:%llu", static_cast<unsigned long long>(st.st_dev),
                static_cast<unsigned long long>(st.st_ino + 1));
  CHECK_FALSE(firmware::app::journal_stream(env, fds[1]));
  CHECK_FALSE(firmware::app::journal_stream(nullptr, fds[1]));
  CHECK_FALSE(firmware::app::journal_stream("", fds[1]));
  CHECK_FALSE(firmware::app::journal_stream("12", fds[1]));
  CHECK_FALSE(firmware::app::journal_stream(":12", fds[1]));
  CHECK_FALSE(firmware::app::journal_stream("1:x", fds[1]));
  ::close(fds[0]);
  ::close(fds[1]);
}

TEST(Journal, PrefixesOnlyWhenSwitchedOn) {
  STRCMP_EQUAL("", firmware::executive::prio(firmware::executive::Priority::kErr));
  firmware::executive::set_journal_prefixes(true);
  STRCMP_EQUAL("<3>", firmware::executive::prio(firmware::executive::Priority::kErr));
  STRCMP_EQUAL("<4>", firmware::executive::prio(firmware::executive::Priority::kWarning));
  STRCMP_EQUAL("<5>", firmware::executive::prio(firmware::executive::Priority::kNotice));
  STRCMP_EQUAL("<6>", firmware::executive::prio(firmware::executive::Priority::kInfo));
}

TEST_GROUP(CanInterface){};

TEST(CanInterface, GivenAMissingInterface_ThenTheReasonNamesIt) {
  const hal::Result<> r = firmware::app::check_can_interface("ivpfnone7");
  CHECK_FALSE(r.ok());
  STRCMP_CONTAINS("CAN interface ivpfnone7 does not exist", r.message().c_str());
}

TEST(CanInterface, GivenLoopback_ThenNotACanInterface) {
  if (::if_nametoindex("lo") == 0) {
    UT_PRINT("no loopback interface in this network namespace: not checked");
    return;
  }
  const hal::Result<> r = firmware::app::check_can_interface("lo");
  CHECK_FALSE(r.ok());
  STRCMP_CONTAINS("interface lo is not a CAN interface", r.message().c_str());
}

TEST(CanInterface, GivenBadNames_ThenRefused) {
  const hal::Result<> empty = firmware::app::check_can_interface("");
  CHECK_FALSE(empty.ok());
  STRCMP_CONTAINS("not a valid interface name", empty.message().c_str());
  const hal::Result<> long_name = firmware::app::check_can_interface("a-name-that-is-too-long");
  CHECK_FALSE(long_name.ok());
  STRCMP_CONTAINS("not a valid interface name", long_name.message().c_str());
}

TEST(CanInterface, GivenAnUpCanInterface_ThenAccepted) {
  // vcan0 where the kernel has it (the vcan runner's native mode); elsewhere nothing to check.
  if (::if_nametoindex("vcan0") == 0) {
    UT_PRINT("no vcan0 here: the positive case runs where SocketCAN is available");
    return;
  }
  const hal::Result<> r = firmware::app::check_can_interface("vcan0");
  if (!r) STRCMP_CONTAINS("is down", r.message().c_str());  // present but down is the only other answer
}
