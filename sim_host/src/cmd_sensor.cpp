// ivpf-sim sensor: the obstacle-tracking sensor, publishing a scenario's obstacles as they move.
#include <ctime>

#include <cstdio>
#include <memory>
#include <string>

#include "can/mapping.hpp"
#include "can_io.hpp"
#include "commands.hpp"
#include "sim/obstacle_scenario.hpp"

namespace sim::cli {
namespace {

struct SensorOptions {
  std::string can = "vcan0";
  std::string scenario;
  double rate_hz = 0.0;     // 0: the scenario's (default 30)
  double duration_s = 0.0;  // 0: until stopped
  std::string log;
  bool once = false;
};

int run_sensor(const SensorOptions& o) {
  ObstacleScenario sc;
  std::string err;
  if (!load_obstacle_scenario(o.scenario, sc, err)) {
    std::fprintf(stderr, "ivpf-sim sensor: %s\n", err.c_str());
    return kExitUsage;
  }
  const double rate = o.rate_hz > 0.0 ? o.rate_hz : sc.rate_hz;
  can::Socket sock;
  can::SocketOptions opts;
  opts.filter_count = 0;  // send only
  opts.error_frames = false;
  if (!sock.open(o.can.c_str(), opts)) {
    std::fprintf(stderr, "ivpf-sim sensor: %s: %s\n", o.can.c_str(), sock.error());
    return kExitFailure;
  }
  std::FILE* logf = o.log.empty() ? nullptr : std::fopen(o.log.c_str(), "w");
  can::CandumpLog log{logf, o.can.c_str()};
  SocketSink sink{sock, log};
  install_stop_handlers();
  std::fprintf(stderr, "ivpf-sim sensor: %zu obstacles on %s at %.1f Hz\n", sc.obstacles.size(), o.can.c_str(), rate);
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const auto period_ns = static_cast<long>(1e9 / rate);
  std::uint8_t seq = 0;
  unsigned long published = 0;
  const double t_end = o.duration_s;
  for (double t = 0.0; g_stop == 0; t += 1.0 / rate) {
    if (t_end > 0.0 && t >= t_end) break;
    int count = 0;
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
      can::Frame frames[4];
      const int n = can::map::encode_obstacle(count, seq, obstacle_at(sc.obstacles[i], t), frames);
      if (n == 0) continue;  // out of the frame's range at this time: not published
      for (int k = 0; k < n; ++k) sink.send(frames[k]);
      ++count;
    }
    sink.send(can::map::encode_obstacle_end(seq, static_cast<std::uint8_t>(count),
                                            static_cast<std::uint32_t>(t * 1000.0)));
    ++seq;
    ++published;
    if (o.once) break;
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    sock.flush();
  }
  if (logf != nullptr) std::fclose(logf);
  std::fprintf(stderr, "ivpf-sim sensor: %lu lists published, %lu send failures\n", published, sink.failures);
  return kExitOk;
}

}  // namespace

void add_sensor_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<SensorOptions>();
  CLI::App* c = app.add_subcommand(
      "sensor",
      "The obstacle-tracking sensor: publishes the scenario's obstacles (moving at their constant\n"
      "velocities) in the frames of docs/can.md at the sensor's rate (default 30 Hz).");
  c->add_option("scenario", o->scenario, "Scenario YAML (obstacles: type, position, velocity, size)")->required();
  c->add_option("--can", o->can, "CAN interface")->capture_default_str();
  c->add_option("--rate", o->rate_hz, "Publication rate in Hz (default: the scenario's rate_hz, else 30)");
  c->add_option("--duration", o->duration_s, "Stop after this many seconds of scenario time");
  c->add_option("--log", o->log, "Write a candump log of every frame sent");
  c->add_flag("--once", o->once, "Publish one list and exit");
  c->callback([o, &exit_code]() { exit_code = run_sensor(*o); });
}

}  // namespace sim::cli
