// The sensor loop of `ivpf-sim sensor` and `ivpf-sim e2e` (see sensor_loop.hpp).
#include "sim/standins/sensor_loop.hpp"

#include <poll.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "can/protocol/mapping.hpp"
#include "sim/standins/can_io.hpp"
#include "sim/sensor.hpp"

namespace sim::standins {
namespace {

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

// One obstacle list at scene time t: the obstacles the frames can carry, then the list's end.
void publish(const std::vector<ScenarioObstacle>& obstacles, double t, std::uint8_t seq, can::co::FrameSink& sink) {
  int count = 0;
  for (const ScenarioObstacle& o : obstacles) {
    can::co::Frame frames[4];
    // Velocities in scene time (m per scene second), as the controller uses them: the
    // firmware's tracker extrapolates over ages in its clock's scene time.
    const hal::Obstacle h = sensor_obstacle(o, t);
    const int n = can::co::encode_obstacle(count, seq, h, frames);
    if (n == 0) continue;  // out of the frame's range at this time: not published
    for (int k = 0; k < n; ++k) sink.send(frames[k]);
    ++count;
  }
  sink.send(can::co::encode_obstacle_end(seq, static_cast<std::uint8_t>(count), static_cast<std::uint32_t>(t * 1000.0)));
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

int run_sensor_loop(const std::vector<ScenarioObstacle>& obstacles, const SensorLoopOptions& o) {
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
  std::fprintf(stderr, "%s: %zu obstacles on %s at %.1f Hz\n", o.who, obstacles.size(), o.can.c_str(), o.rate_hz);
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
      publish(obstacles, t, seq, sink);
      ++seq;
      ++published;
      sock.flush();
      if (o.once) break;
      next_us += period_us;
      if (next_us < now) next_us = now + period_us;
    }
    if (t_start == 0) {
      pollfd p{sock.fd(), POLLIN, 0};
      ::poll(&p, 1, 1);  // notice the first command within a millisecond
    } else {
      clock.sleep_until_us(next_us);
    }
  }
  if (logf != nullptr) std::fclose(logf);
  std::fprintf(stderr, "%s: %lu lists published, %lu send failures\n", o.who, published, sink.failures);
  return EXIT_SUCCESS;
}

}  // namespace sim::standins
