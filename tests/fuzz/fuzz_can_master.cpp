// The CiA 402 bus master (six drives, SYNC, heartbeats, SDO client, obstacle assembly) fed
// arbitrary frame sequences interleaved with cycles, commands and requests, time moving forward.
// It must never crash, never send a malformed frame, and what it reports through the hal
// interfaces must stay finite and in range.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "can/protocol/frame.hpp"
#include "can/master/master.hpp"
#include "fuzz_input.hpp"

namespace {

class CheckingSink final : public can::co::FrameSink {
 public:
  bool refuse = false;
  bool send(const can::co::Frame& f) noexcept override {
    ivpf::fuzz::check(f.len <= 8 && !f.is_fd() && f.id <= 0x7FFU, "master sends classic 11-bit frames");
    return !refuse;
  }
};

can::co::Frame next_frame(ivpf::fuzz::Input& in) {
  can::co::Frame f;
  // Mostly the ids the master listens to: node 1..6 (and a few others) of every function code.
  const std::uint8_t pick = in.u8();
  if ((pick & 0x80U) != 0) {
    f.id = in.u16() & 0x7FFU;
  } else {
    static constexpr std::uint32_t kBases[] = {0x000, 0x080, 0x180, 0x580, 0x700, 0x680, 0x690, 0x6A0,
                                               0x6B0, 0x6B8};
    f.id = kBases[(pick >> 3) % 10] + (pick & 7U);
  }
  f.flags = (pick & 0x40U) != 0 ? static_cast<std::uint8_t>(in.u8() & 0x1FU) : 0;
  const std::uint8_t max_len = f.is_fd() ? 64 : 8;
  f.len = static_cast<std::uint8_t>(in.u8() % (max_len + 1U));
  for (std::size_t i = 0; i < f.len; ++i) {
    f.data[i] = in.u8();
  }
  return f;
}

void check_feedback(can::master::BusMaster& m) {
  hal::JointBusFeedback fb;
  (void)m.read(fb);
  for (const auto& j : fb.joints) {
    ivpf::fuzz::check(std::isfinite(j.position_rad) && std::isfinite(j.velocity_rad_s), "finite feedback");
    ivpf::fuzz::check(static_cast<int>(j.state) <= static_cast<int>(hal::DriveState::kLost),
                      "drive state in range");
  }
  hal::ObstacleList obstacles;
  (void)m.read(obstacles);
  ivpf::fuzz::check(obstacles.count >= 0 && obstacles.count <= hal::kMaxObstacles, "obstacle count in range");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ivpf::fuzz::Input in(data, size);
  can::master::BusMaster master;
  CheckingSink sink;
  std::uint64_t now_us = in.u32();
  master.start(now_us);
  int ops = 0;
  while (!in.empty() && ops++ < 4096) {
    const std::uint8_t op = in.u8();
    switch (op % 8) {
      case 0:
      case 1:
      case 2:
        master.on_frame(next_frame(in), now_us);
        break;
      case 3:
        now_us += in.u16();
        master.cycle(now_us, sink);
        break;
      case 4: {
        hal::JointCommand cmd;
        for (double& v : cmd.velocity_rad_s) {
          v = in.number(10.0);
        }
        master.write(cmd);
        break;
      }
      case 5:
        master.request(static_cast<hal::DriveRequest>(in.u8() % 4), static_cast<int>(in.u8() % 9) - 2);
        break;
      case 6:
        sink.refuse = (in.u8() & 1U) != 0;
        break;
      default:
        now_us += static_cast<std::uint64_t>(in.u16()) * 1000U;  // long gaps: timeouts
        master.cycle(now_us, sink);
        check_feedback(master);
        break;
    }
  }
  check_feedback(master);
  return 0;
}
