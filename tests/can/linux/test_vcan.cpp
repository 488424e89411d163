// Integration on a real SocketCAN interface (vcan0, or $IVPF_VCAN): the CiA 402 master over
// can::socketcan::Socket against six emulated drives (sim::standins::DriveBank on its own socket and
// thread) and an obstacle sensor.
// Run by tests/can/vcan_runner.sh: natively where the kernel has CAN, else inside a qemu VM.
#include <ctime>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "can/config/drive_plan.hpp"
#include "can/protocol/candump.hpp"
#include "can/linux/socket.hpp"
#include "can/linux/socket_bus.hpp"
#include "device_rig.hpp"
#include "hal/clock.hpp"
#include "sim/standins/drive_emulator.hpp"
#include "trace.hpp"

#include <CppUTest/TestHarness.h>

using can::co::Frame;
using hal::DriveState;
namespace co = can::co;

namespace {

const char* ifname() {
  const char* n = std::getenv("IVPF_VCAN");
  return n != nullptr ? n : "vcan0";
}

struct PlainSink final : can::co::FrameSink {
  explicit PlainSink(can::socketcan::Socket& s) : sock{s} {}
  bool send(const Frame& f) noexcept override {
    const auto r = sock.send(f);
    return r == can::socketcan::SendResult::kSent || r == can::socketcan::SendResult::kQueued;
  }
  can::socketcan::Socket& sock;
};

// Six emulated drives on their own socket and thread: the shipped EDS's, or those of `eds` with
// `fixed` as the units of the factor-group objects it lacks.
class EmulatorThread {
 public:
  explicit EmulatorThread(const can::config::EdsDictionary* eds = nullptr, const co::FactorGroup* fixed = nullptr) {
    can::socketcan::SocketOptions o;
    o.error_frames = false;
    if (const hal::Result<> r = sock_.open(ifname(), o); !r) {
      FAIL(r.message().c_str());
    }
    for (int j = 0; eds != nullptr && j < 6; ++j) {
      const hal::Result<> r = bank_.drive(j).load_dictionary(*eds);
      CHECK_TEXT(r.ok(), r.message().c_str());
      if (fixed != nullptr) bank_.drive(j).set_factor_defaults(*fixed);
    }
    PlainSink sink{sock_};
    bank_.power_on(clock_.now_us(), sink);
    thread_ = std::thread([this] { run(); });
  }
  ~EmulatorThread() {
    stop_ = true;
    thread_.join();
  }
  // Plant position and the mode the drive runs, of joint j.
  double position(int j) {
    std::lock_guard<std::mutex> lk(mu_);
    return bank_.drive(j).plant().position();
  }
  int mode(int j) {
    std::lock_guard<std::mutex> lk(mu_);
    return bank_.drive(j).mode();
  }
  void inject(int node, can::device::DriveFault f) {
    std::lock_guard<std::mutex> lk(mu_);
    PlainSink sink{sock_};
    bank_.inject(node, f, clock_.now_us(), sink);
  }

 private:
  void run() {
    PlainSink sink{sock_};
    while (!stop_) {
      Frame f;
      std::uint64_t stamp = 0;
      const auto r = sock_.receive(f, stamp, 1);
      std::lock_guard<std::mutex> lk(mu_);
      if (r == can::socketcan::RecvResult::kFrame) bank_.on_frame(f, clock_.now_us(), sink);
      bank_.process(clock_.now_us(), sink);
      sock_.flush();
    }
  }
  can::socketcan::Socket sock_;
  hal::SteadyClock clock_;
  sim::standins::DriveBank bank_;
  std::mutex mu_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

can::master::BusConfig test_config() {
  can::master::BusConfig c = can::master::default_bus_config();
  for (auto& d : c.drives) {
    d.feedback_timeout_us = 100000;  // generous: the VM runs on an emulated CPU
  }
  return c;
}

struct Rig {
  EmulatorThread emu;
  can::socketcan::Socket sock;
  can::master::BusMaster master;
  hal::SteadyClock clock;
  char* log_buf = nullptr;
  std::size_t log_len = 0;
  std::FILE* log_file = nullptr;
  can::co::CandumpLog log{nullptr, ifname()};
  can::socketcan::SocketBus* bus = nullptr;
  timespec next{};

  explicit Rig(const can::master::BusConfig& cfg = test_config(), const can::config::EdsDictionary* eds = nullptr,
               const co::FactorGroup* fixed = nullptr)
      : emu{eds, fixed}, master{cfg} {
    if (const hal::Result<> r = sock.open(ifname(), can::socketcan::master_socket_options()); !r) {
      FAIL(r.message().c_str());
    }
    log_file = open_memstream(&log_buf, &log_len);
    log = can::co::CandumpLog{log_file, ifname()};
    bus = new can::socketcan::SocketBus(sock, master, clock, &log);
    clock_gettime(CLOCK_MONOTONIC, &next);
  }
  ~Rig() {
    delete bus;
    std::fclose(log_file);
    std::free(log_buf);
  }
  // The candump log since the last call, as golden-relevant normalised lines.
  std::string take_trace() {
    std::fflush(log_file);
    cantest::Trace t;
    std::string all(log_buf, log_len);
    std::size_t pos = 0;
    while (pos < all.size()) {
      const std::size_t nl = all.find('\n', pos);
      const std::string line = all.substr(pos, nl - pos);
      pos = nl == std::string::npos ? all.size() : nl + 1;
      Frame f;
      std::uint64_t ts = 0;
      if (can::co::parse_candump(line.c_str(), f, ts)) t.add(f);
    }
    std::fseek(log_file, 0, SEEK_SET);  // restart the memstream
    log_len = 0;
    return t.text();
  }
  // One cycle: RPDOs + SYNC (+ heartbeat), wait for the replies, then wait for the next 4 ms tick.
  void cycle() {
    bus->cycle();
    bus->poll(50);
    next.tv_nsec += 4000000;
    if (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  template <typename Pred>
  bool cycle_until(Pred p, int max_cycles) {
    for (int i = 0; i < max_cycles; ++i) {
      cycle();
      if (p()) return true;
    }
    return false;
  }
  void drain() {
    bus->poll(0);
    take_trace();
  }
  void bring_up() {
    drain();
    bus->start();
    master.request(hal::DriveRequest::kEnable);
    CHECK_TRUE(cycle_until([&] { return master.all_in(DriveState::kOperationEnabled); }, 200));
  }
};

}  // namespace

TEST_GROUP(Vcan){};

TEST(Vcan, GivenSixDrivesWhenBroughtUpThenEnableSequenceAndSyncCycleMatchGoldenTraces) {
  Rig rig;
  rig.bring_up();
  std::string diff = cantest::check_golden("enable_sequence.log", rig.take_trace());
  CHECK_TEXT(diff.empty(), diff.c_str());
  // Comparing the 490-line start-up took wall time: one cycle at rest makes the feedback fresh again
  // (its frames equal the golden cycle's but for the targets, and are not compared).
  rig.cycle();
  rig.take_trace();
  hal::JointCommand cmd;
  cmd.velocity_rad_s = {0.1, -0.1, 0.2, -0.2, 0.3, -0.3};
  rig.master.write(cmd);
  rig.cycle();
  diff = cantest::check_golden("sync_cycle.log", rig.take_trace());
  CHECK_TEXT(diff.empty(), diff.c_str());
  CHECK_EQUAL(0U, rig.sock.counters().kernel_drops);
}

TEST(Vcan, GivenOperationEnabledWhenCommandedThenFeedbackFollows) {
  Rig rig;
  rig.bring_up();
  hal::JointBusFeedback fb0, fb;
  rig.bus->read(fb0);
  hal::JointCommand cmd;
  cmd.velocity_rad_s = {0.3, 0.3, -0.3, 0.3, -0.3, 0.3};
  for (int i = 0; i < 75; ++i) {
    rig.bus->write(cmd);
    rig.bus->poll(50);
  }
  CHECK_TRUE(rig.bus->read(fb));
  for (std::size_t j = 0; j < 6; ++j) {
    CHECK_TRUE(fb.joints[j].fresh);
    DOUBLES_EQUAL(cmd.velocity_rad_s[j], fb.joints[j].velocity_rad_s, 2e-3);
    const double moved = fb.joints[j].position_rad - fb0.joints[j].position_rad;
    CHECK_TEXT(moved * cmd.velocity_rad_s[j] > 0.0 && std::abs(moved) > 0.05, "joint did not move as commanded");
  }
}

TEST(Vcan, GivenInjectedFaultThenMasterSeesFaultAndEmcyAndResetRecovers) {
  Rig rig;
  rig.bring_up();
  rig.emu.inject(2, can::device::DriveFault::kFault);
  CHECK_TRUE(rig.cycle_until([&] { return rig.master.drive(1).state() == DriveState::kFault; }, 100));
  CHECK_EQUAL(co::emcy::kTemperature, rig.master.drive(1).last_emcy());
  CHECK_TRUE(rig.master.drive(0).state() == DriveState::kOperationEnabled);  // the others carry on
  rig.master.request(hal::DriveRequest::kFaultReset, 1);
  CHECK_TRUE(rig.cycle_until([&] { return rig.master.all_in(DriveState::kOperationEnabled); }, 50));
}

TEST(Vcan, GivenSilentDriveThenHeartbeatTimeoutMarksItLostUntilItAnswersAgain) {
  Rig rig;
  rig.bring_up();
  rig.emu.inject(4, can::device::DriveFault::kSilent);
  CHECK_TRUE(rig.cycle_until([&] { return rig.master.drive(3).lost(); }, 250));
  CHECK_TRUE(rig.master.drive(3).state() == DriveState::kLost);
  hal::JointBusFeedback fb;
  rig.bus->read(fb);
  CHECK_FALSE(fb.joints[3].fresh);
  CHECK_EQUAL(1U, rig.master.drive(3).counters().heartbeat_timeouts);
  rig.emu.inject(4, can::device::DriveFault::kNone);
  CHECK_TRUE(rig.cycle_until([&] { return !rig.master.drive(3).lost() && rig.master.drive(3).feedback(rig.clock.now_us()).fresh; }, 100));
}

TEST(Vcan, GivenCorruptPdoThenCountedAndFeedbackGoesStale) {
  Rig rig;
  rig.bring_up();
  rig.emu.inject(5, can::device::DriveFault::kCorruptPdo);
  CHECK_TRUE(rig.cycle_until([&] { return !rig.master.drive(4).feedback(rig.clock.now_us()).fresh; }, 100));
  rig.cycle();  // the master's own monitor counts the fresh -> stale transition in its cycle
  CHECK(rig.master.drive(4).counters().bad_frames > 0U);
  CHECK(rig.master.drive(4).counters().feedback_timeouts > 0U);
  rig.emu.inject(5, can::device::DriveFault::kNone);
  CHECK_TRUE(rig.cycle_until([&] { return rig.master.drive(4).feedback(rig.clock.now_us()).fresh; }, 50));
}

TEST(Vcan, GivenFrozenPositionWhileMovingThenFeedbackIsFlaggedFrozen) {
  Rig rig;
  rig.bring_up();
  hal::JointCommand cmd;
  cmd.velocity_rad_s = {0, 0, 0, 0, 0, 0.2};
  rig.master.write(cmd);
  rig.emu.inject(6, can::device::DriveFault::kFreezePosition);
  CHECK_TRUE(rig.cycle_until([&] { return rig.master.drive(5).feedback_frozen(); }, 150));
  hal::JointBusFeedback fb;
  rig.bus->read(fb);
  CHECK_FALSE(fb.joints[5].fresh);
  CHECK_EQUAL(1U, rig.master.drive(5).counters().frozen_feedback);
  rig.emu.inject(6, can::device::DriveFault::kNone);
  CHECK_TRUE(rig.cycle_until([&] { return !rig.master.drive(5).feedback_frozen(); }, 50));
}

TEST(Vcan, GivenSilentMasterThenDrivesSendHeartbeatEmcyAndFault) {
  Rig rig;
  rig.bring_up();
  // The master stops cycling (no SYNC, no heartbeat) but keeps listening.
  const std::uint64_t t0 = rig.clock.now_us();
  while (rig.clock.now_us() - t0 < 400000) {
    rig.bus->poll(0);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  rig.bus->poll(0);
  for (int j = 0; j < 6; ++j) CHECK_EQUAL(co::emcy::kHeartbeat, rig.master.drive(j).last_emcy());
  // The master wrote 0x6007 = 1 (fault) and 0x1029:1 = 0 (pre-operational): each drive faults and
  // announces pre-operational, so the master marks it lost with that cause.
  for (int j = 0; j < 6; ++j) {
    CHECK_TRUE(rig.master.drive(j).link_fault() == can::master::LinkFault::kPreOperational);
    CHECK_TRUE(rig.master.drive(j).state() == DriveState::kLost);
  }
  // The explicit recovery is a new bring-up: reset communication, configuration, start, fault reset.
  rig.master.request(hal::DriveRequest::kFaultReset);
  CHECK_TRUE(rig.cycle_until([&] { return rig.master.all_in(DriveState::kOperationEnabled); }, 150));
  for (int j = 0; j < 6; ++j) CHECK_EQUAL(2U, rig.master.drive(j).counters().bring_ups);
}

TEST(Vcan, GivenJointDrivenIntoItsLimitThenEmcyAndFault) {
  Rig rig;
  rig.bring_up();
  hal::JointCommand cmd;
  cmd.velocity_rad_s = {0, 0, -0.7, 0, 0, 0};  // joint 3: 57 deg toward its 19 deg limit, above max speed
  CHECK_TRUE(rig.cycle_until([&] {
    rig.master.write(cmd);
    return rig.master.drive(2).state() == DriveState::kFault;
  }, 600));
  CHECK_EQUAL(co::emcy::kPositionLimit, rig.master.drive(2).last_emcy());
  hal::JointBusFeedback fb;
  rig.bus->read(fb);
  DOUBLES_EQUAL(19.0 * M_PI / 180.0, fb.joints[2].position_rad, 1e-5);
}

TEST(Vcan, GivenObstacleSensorFramesThenMasterAssemblesTheList) {
  Rig rig;
  can::socketcan::Socket s;
  can::socketcan::SocketOptions o;
  o.filter_count = 0;
  CHECK_TRUE(s.open(ifname(), o).ok());
  hal::Obstacle a;
  a.id = 3;
  a.position_m = {0.4, 0.1, 0.5};
  a.size_m = {0.05, 0, 0};
  hal::Obstacle b = a;
  b.id = 4;
  b.shape = hal::ObstacleShape::kCapsule;
  b.size_m = {0.04, 0.2, 0};
  b.orientation_wxyz = {0.7071068, 0.7071068, 0, 0};
  for (std::uint8_t seq = 0; seq < 3; ++seq) {
    Frame f[4];
    int n = can::co::encode_obstacle(0, seq, a, f);
    for (int k = 0; k < n; ++k) s.send(f[k]);
    n = can::co::encode_obstacle(1, seq, b, f);
    for (int k = 0; k < n; ++k) s.send(f[k]);
    s.send(can::co::encode_obstacle_end(seq, 2, seq * 33U));
  }
  hal::ObstacleList list;
  for (int i = 0; i < 50 && !(rig.bus->read(list) && list.sequence == 3); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  CHECK_EQUAL(3U, list.sequence);
  CHECK_EQUAL(2, list.count);
  CHECK_EQUAL(4, list.items[1].id);
  DOUBLES_EQUAL(0.7071068, list.items[1].orientation_wxyz[1], 1e-4);
  CHECK_EQUAL(0U, list.error_count);
}

TEST(Vcan, GivenCanFdRequestedThenItOpensOnlyWithMtu72) {
  can::socketcan::SocketOptions o;
  o.fd = true;
  can::socketcan::Socket s;
  const hal::Result<> r = s.open(ifname(), o);
  if (r.ok()) {
    Frame f;
    f.id = 0x123;
    f.flags = Frame::kFd;
    f.len = 12;
    CHECK_TRUE(s.send(f) == can::socketcan::SendResult::kSent);
  } else {
    STRCMP_EQUAL("mtu", r.error().field.c_str());
  }
}

// ivpf-fw's way through the one binding: drain, SYNC, collect up to a deadline, commands.
TEST(Vcan, GivenThePhaseApiThenCollectReturnsWhenEveryTpdoIsInOrAtTheDeadline) {
  Rig rig;
  rig.drain();
  rig.master.start(rig.clock.now_us());
  rig.master.request(hal::DriveRequest::kEnable);
  int complete = 0, cycles = 0;
  auto phase_cycle = [&](std::uint64_t collect_us) {
    const std::uint64_t wake = rig.clock.now_us();
    rig.bus->drain(wake);
    bool all = true;
    if (rig.bus->send_sync(wake)) all = rig.bus->collect(wake + collect_us);
    rig.bus->send_commands(rig.clock.now_us());
    rig.next.tv_nsec += 4000000;
    if (rig.next.tv_nsec >= 1000000000L) {
      rig.next.tv_nsec -= 1000000000L;
      ++rig.next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &rig.next, nullptr);
    return all;
  };
  while (!rig.master.all_in(DriveState::kOperationEnabled) && cycles < 200) {
    phase_cycle(50000);
    ++cycles;
  }
  CHECK_TRUE(rig.master.all_in(DriveState::kOperationEnabled));
  for (int i = 0; i < 20; ++i) complete += phase_cycle(50000) ? 1 : 0;
  CHECK_EQUAL(20, complete);  // every drive answered every SYNC before the deadline
  const std::uint64_t t_fb = rig.bus->last_feedback_us();
  CHECK(t_fb != 0);
  // A silent drive: collect gives up at the deadline, not before, and says so.
  rig.emu.inject(4, can::device::DriveFault::kSilent);
  phase_cycle(20000);  // the SYNC in flight when it fell silent
  const std::uint64_t t0 = rig.clock.now_us();
  rig.bus->drain(t0);
  CHECK_TRUE(rig.bus->send_sync(t0));
  CHECK_FALSE(rig.bus->collect(t0 + 20000));
  CHECK(rig.clock.now_us() >= t0 + 20000);
  CHECK(rig.bus->last_feedback_us() > t_fb);  // the other five kept answering
  rig.bus->send_commands(rig.clock.now_us());
  CHECK_EQUAL(0U, rig.sock.counters().kernel_drops);
}

// The real drives' files (../shared/eds; in the VM the copies vcan_runner.sh put in /tests): six
// emulated drives of each, the master planned from the same file, to Operation enabled in the
// file's mode and 2 s at 0.1 rad/s, read back in SI units. The fixed units of the drives without a
// factor group are declared (2^17 increments per turn, 160:1, 10^-4 degree/s), as a bus file would.
namespace {
std::string real_eds(const std::string& name) { return cantest::real_eds_path(IVPF_REAL_EDS_DIR, name); }

// `forced`: the bus file's `mode:` (only that one), else the default `auto`.
void real_drive_on_vcan(const char* name, can::master::OperatingMode want, bool forced = false) {
  const std::string path = real_eds(name);
  if (path.empty()) {
    std::printf("\n*** SKIPPED: %s absent (the real drives' EDS files, ../shared/eds)\n", name);
    return;
  }
  can::config::EdsDictionary eds;
  const hal::Result<> loaded = can::config::load_eds(path, eds);
  CHECK_TEXT(loaded.ok(), loaded.message().c_str());
  const co::FactorGroup& declared = cantest::kDeclaredUnits;
  can::master::BusConfig cfg = test_config();
  for (auto& d : cfg.drives) {
    d.factor = declared;
    // Heartbeat watches both ways with room for a VM stalled on a loaded host (the golden-compared
    // tests keep the defaults).
    d.consumer_heartbeat_ms = 1000;
    d.heartbeat_timeout_us = 2000000;
    d.following_error_rad = 0.3;  // CSP/IP: a stalled emulator thread lags its set-point (supervision: test_can_master_modes)
    can::config::PlanRequest req;
    req.bitrate = 1000000;
    if (forced) req.modes = {want};
    const can::config::DrivePlan p = can::config::plan_drive(eds, d, req);
    CHECK_TEXT(p.accepted(), p.accepted() ? "" : p.problems.front().message().c_str());
    CHECK_TRUE(p.cfg.mode == want);
    d = p.cfg;
  }
  Rig rig{cfg, &eds, &declared};
  rig.bring_up();
  hal::JointBusFeedback fb;
  double q0[6];
  for (int j = 0; j < 6; ++j) {
    q0[j] = rig.emu.position(j);
    CHECK_EQUAL(static_cast<int>(want), rig.emu.mode(j));
  }
  hal::JointCommand cmd;
  cmd.velocity_rad_s = {0.1, 0.1, 0.1, -0.1, -0.1, -0.1};
  int cycles = 0;
  for (; cycles < 500; ++cycles) {  // 2 s of 4 ms cycles
    rig.master.write(cmd);
    rig.cycle();
  }
  // Every joint's feedback fresh (a VM on a loaded host may stall past the 100 ms freshness for a
  // cycle: a few more cycles, still moving, are allowed and counted in the distance).
  while (!rig.bus->read(fb) && cycles < 525) {
    rig.master.write(cmd);
    rig.cycle();
    ++cycles;
  }
  CHECK_TRUE(rig.bus->read(fb));
  const double moved = (can::master::position_mode(want) ? 0.2 : 0.1975) + 0.1 * 0.004 * (cycles - 500);
  for (std::size_t j = 0; j < 6; ++j) {
    const double sign = j < 3 ? 1.0 : -1.0;
    CHECK_TEXT(fb.joints[j].fresh, name);
    DOUBLES_EQUAL(sign * 0.1, fb.joints[j].velocity_rad_s, 2e-3);
    const double q = rig.emu.position(static_cast<int>(j));
    DOUBLES_EQUAL(q, fb.joints[j].position_rad, 5e-3);  // the feedback is one cycle old
    DOUBLES_EQUAL(sign * moved, q - q0[j], 1e-2);
  }
  std::printf("\nvcan: %s: six drives in %s, 2 s at 0.1 rad/s, feedback %.4f rad/s, moved %.4f rad\n", name,
              can::master::to_string(want), fb.joints[0].velocity_rad_s, rig.emu.position(0) - q0[0]);
}
}  // namespace

TEST(Vcan, GivenSixEmulatedMaxonEpos4ThenCsvOperationEnabledAndTwoSecondsOfMotionInSi) {
  real_drive_on_vcan("maxon_epos4_module_50-5.eds", can::master::OperatingMode::kCyclicSyncVelocity);
}

TEST(Vcan, GivenSixEmulatedZeroErrEDriversThenCsvOperationEnabledAndTwoSecondsOfMotionInSi) {
  real_drive_on_vcan("zeroerr_driver_v1.5.eds", can::master::OperatingMode::kCyclicSyncVelocity);
}

TEST(Vcan, GivenSixEmulatedRos2CanopenSlavesThenCspOperationEnabledAndTwoSecondsOfMotionInSi) {
  real_drive_on_vcan("ros2_canopen_cia402_slave.eds", can::master::OperatingMode::kCyclicSyncPosition);
}

TEST(Vcan, GivenSixEmulatedPilzPrbtsThenIpOperationEnabledAndTwoSecondsOfMotionInSi) {
  real_drive_on_vcan("pilz_prbt_0_1.dcf", can::master::OperatingMode::kInterpolatedPosition);
}

// No file of the four chooses profile velocity by itself: the EPOS4 (0x6502 without a DefaultValue,
// its bit 2 checked at bring-up) with the bus file's `mode: pv`.
TEST(Vcan, GivenSixEmulatedMaxonEpos4WithModePvThenPvOperationEnabledAndTwoSecondsOfMotionInSi) {
  real_drive_on_vcan("maxon_epos4_module_50-5.eds", can::master::OperatingMode::kProfileVelocity, true);
}
