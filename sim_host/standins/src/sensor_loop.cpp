// The sensor loop of `ivpf-sim sensor` and `ivpf-sim e2e` (see sensor_loop.hpp).
#include "sim/standins/sensor_loop.hpp"

#include <poll.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "can/protocol/mapping.hpp"
#include "sim/standins/can_io.hpp"
#include "firmware/cycle/config.hpp"
#include "sim/sensor_model.hpp"

namespace sim::standins {
namespace {

// An obstacle farther from the base than the firmware accepts is not reported (its default).
double cycle_watchdog_workspace_radius() { return firmware::cycle::WatchdogConfig{}.workspace_radius; }

// True when a received frame is a non-zero RPDO1 velocity command (the firmware's first running
// cycle).
bool motion_command_seen(can::socketcan::Socket& sock) {
  can::co::Frame f;
  std::uint64_t stamp = 0;
  while (sock.receive(f, stamp, 0) == can::socketcan::RecvResult::kFrame) {
    std::uint8_t node = 0;
    can::co::Rpdo1 r{};
    if (can::co::decode_rpdo1(f, node, r) == can::co::Status::kOk && r.target_velocity != 0) return true;
  }
  return false;
}

// One obstacle list as captured: the obstacles the frames can carry, then the list's end with the
// sensor's clock at capture (ms) and its age now, at sending.
void publish(const hal::ObstacleList& l, std::uint64_t now_us, std::uint8_t seq, can::co::FrameSink& sink) {
  int count = 0;
  for (int i = 0; i < l.count; ++i) {
    can::co::Frame frames[4];
    // Velocities in scene time (m per scene second), as the controller uses them: the
    // firmware's tracker extrapolates over ages in its clock's scene time.
    const int n = can::co::encode_obstacle(count, seq, l.items[static_cast<std::size_t>(i)], frames);
    if (n == 0) continue;  // out of the frame's range at this time: not published
    for (int k = 0; k < n; ++k) sink.send(frames[k]);
    ++count;
  }
  const std::uint64_t age = now_us > l.capture_us ? now_us - l.capture_us : 0;
  sink.send(can::co::encode_obstacle_end(seq, static_cast<std::uint8_t>(count),
                                         static_cast<std::uint32_t>(l.capture_us / 1000U), age));
}

}  // namespace

bool load_sensor_scenario(const char* who, const std::string& path, Scenario& s) {
  if (const hal::Result<> loaded = load_scenario(path, s); !loaded) {
    std::fprintf(stderr, "%s: %s\n", who, loaded.message().c_str());
    return false;
  }
  if (s.obstacles.size() > static_cast<std::size_t>(hal::kMaxObstacles)) {
    std::fprintf(stderr, "%s: %s: at most %d obstacles fit the sensor frames\n", who, path.c_str(), hal::kMaxObstacles);
    return false;
  }
  return true;
}

int run_sensor_loop(const Scenario& s, const SensorLoopOptions& o) {
  can::socketcan::Socket sock;
  can::socketcan::SocketOptions opts;
  if (o.wait_for_motion) {
    opts.filters[0] = {can::co::kRpdo1Base, 0x7F8};  // 0x200-0x207: the drives' RPDO1
    opts.filter_count = 1;
  } else {
    opts.filter_count = 0;  // send only
  }
  opts.error_frames = false;
  if (const hal::Result<> r = sock.open(o.can.c_str(), opts); !r) {
    std::fprintf(stderr, "%s: %s\n", o.who, r.message().c_str());
    return EXIT_FAILURE;
  }
  std::FILE* logf = o.log.empty() ? nullptr : std::fopen(o.log.c_str(), "w");
  can::co::CandumpLog log{logf, o.can.c_str()};
  SocketSink sink{sock, log};
  install_stop_handlers();
  std::fprintf(stderr, "%s: %zu obstacles on %s at %.1f Hz, latency %.3f s +- %.3f s, noise %.4f m / %.4f m/s, "
               "dropout %.3f, misses %.3f (bursts of %.1f), seed %llu\n",
               o.who, s.obstacles.size(), o.can.c_str(), o.rate_hz, s.sensor_latency, s.sensor_latency_jitter,
               s.sensor_noise, s.sensor_velocity_noise, s.sensor_dropout, s.sensor_miss, s.sensor_miss_burst,
               static_cast<unsigned long long>(s.sensor_seed));
  SensorModel model(s, cycle_watchdog_workspace_radius());
  hal::SteadyClock wall;
  const hal::ScaledClock clock{wall, o.time_scale};  // scene time, as the firmware's
  const auto period_us = static_cast<std::uint64_t>(1e6 / o.rate_hz);
  std::uint64_t next_us = clock.now_us();
  std::uint64_t t_start = o.wait_for_motion ? 0 : next_us;  // 0: the scene waits at t = 0
  std::uint8_t seq = 0;
  unsigned long published = 0;
  while (g_stop == 0) {
    if (t_start == 0 && motion_command_seen(sock)) {
      t_start = clock.now_us();
      std::fprintf(stderr, "%s: first motion command seen: obstacles start moving\n", o.who);
    }
    const std::uint64_t now = clock.now_us();
    const double t = t_start == 0 ? 0.0 : static_cast<double>(now - t_start) * 1e-6;
    if (o.duration_s > 0.0 && clock.wall_s(t) >= o.duration_s) break;  // the duration in wall time
    if (now >= next_us) {
      model.capture(t, now);
      next_us += period_us;
      if (next_us < now) next_us = now + period_us;
    }
    hal::ObstacleList l;
    bool sent = false;
    while (model.deliver(now, l)) {
      publish(l, now, seq, sink);
      ++seq;
      ++published;
      sent = true;
    }
    if (sent) sock.flush();
    if (sent && o.once) break;
    if (t_start == 0) {
      pollfd p{sock.fd(), POLLIN, 0};
      ::poll(&p, 1, 1);  // notice the first command within a millisecond
    } else {
      clock.sleep_until_us(std::min(next_us, model.next_arrival_us()));
    }
  }
  if (logf != nullptr) std::fclose(logf);
  std::fprintf(stderr, "%s: %lu lists published, %u lost (sensor_dropout), %u obstacle reports missed (sensor_miss), "
               "%lu send failures\n",
               o.who, published, model.dropped(), model.missed(), sink.failures);
  return EXIT_SUCCESS;
}

}  // namespace sim::standins
