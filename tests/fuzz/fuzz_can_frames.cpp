// Every CAN frame decoder fed arbitrary frames: the CiA 301 codecs (NMT, SYNC, heartbeat, EMCY,
// SDO both ways), the PDO mapping and the obstacle-list assembler. A frame is what SocketCAN can
// deliver (len 0..64, any id and flags). Decoders must never read past len or crash, and what
// decodes must re-encode to a frame that decodes the same.
#include <cstddef>
#include <cstdint>

#include "can/protocol/canopen.hpp"
#include "can/protocol/frame.hpp"
#include "can/protocol/mapping.hpp"
#include "fuzz_input.hpp"

namespace {

can::co::Frame next_frame(ivpf::fuzz::Input& in) {
  can::co::Frame f;
  const std::uint8_t shape = in.u8();
  f.flags = (shape & 0x80U) != 0 ? in.u8() : 0;
  f.id = (f.flags & can::co::Frame::kExtended) != 0 ? (in.u32() & 0x1FFFFFFFU) : (in.u16() & 0x7FFU);
  const std::uint8_t max_len = f.is_fd() ? 64 : 8;
  f.len = static_cast<std::uint8_t>(in.u8() % (max_len + 1U));
  for (std::size_t i = 0; i < f.len; ++i) {
    f.data[i] = in.u8();
  }
  return f;
}

void decode_all(const can::co::Frame& f, can::co::ObstacleAssembler& obstacles, std::uint64_t now_us) {
  using can::co::Status;
  can::co::Nmt nmt{};
  if (can::co::decode_nmt(f, nmt) == Status::kOk) {
    can::co::Nmt again{};
    ivpf::fuzz::check(can::co::decode_nmt(can::co::encode_nmt(nmt.command, nmt.node), again) == Status::kOk &&
                          again.command == nmt.command && again.node == nmt.node,
                      "NMT round trip");
  }
  int counter = 0;
  (void)can::co::decode_sync(f, counter);
  can::co::Heartbeat hb{};
  if (can::co::decode_heartbeat(f, hb) == Status::kOk) {
    can::co::Heartbeat again{};
    ivpf::fuzz::check(can::co::decode_heartbeat(can::co::encode_heartbeat(hb.node, hb.state), again) ==
                              Status::kOk &&
                          again.node == hb.node && again.state == hb.state,
                      "heartbeat round trip");
  }
  can::co::Emcy emcy{};
  if (can::co::decode_emcy(f, emcy) == Status::kOk) {
    can::co::Emcy again{};
    ivpf::fuzz::check(can::co::decode_emcy(can::co::encode_emcy(emcy), again) == Status::kOk &&
                          again.code == emcy.code && again.node == emcy.node,
                      "EMCY round trip");
  }
  std::uint8_t node = 0;
  can::co::Sdo sdo{};
  if (can::co::decode_sdo_request(f, node, sdo) == Status::kOk) {
    std::uint8_t n2 = 0;
    can::co::Sdo again{};
    ivpf::fuzz::check(can::co::decode_sdo_request(can::co::encode_sdo_request(node, sdo), n2, again) ==
                              Status::kOk &&
                          n2 == node && again.kind == sdo.kind && again.index == sdo.index &&
                          again.subindex == sdo.subindex,
                      "SDO request round trip");
  }
  if (can::co::decode_sdo_response(f, node, sdo) == Status::kOk) {
    std::uint8_t n2 = 0;
    can::co::Sdo again{};
    ivpf::fuzz::check(can::co::decode_sdo_response(can::co::encode_sdo_response(node, sdo), n2, again) ==
                              Status::kOk &&
                          n2 == node && again.kind == sdo.kind && again.index == sdo.index,
                      "SDO response round trip");
  }
  can::co::Rpdo1 rpdo{};
  if (can::co::decode_rpdo1(f, node, rpdo) == Status::kOk) {
    std::uint8_t n2 = 0;
    can::co::Rpdo1 again{};
    ivpf::fuzz::check(can::co::decode_rpdo1(can::co::encode_rpdo1(node, rpdo), n2, again) == Status::kOk &&
                          again.controlword == rpdo.controlword &&
                          again.target_velocity == rpdo.target_velocity,
                      "RPDO1 round trip");
  }
  can::co::Tpdo1 tpdo{};
  if (can::co::decode_tpdo1(f, node, tpdo) == Status::kOk) {
    std::uint8_t n2 = 0;
    can::co::Tpdo1 again{};
    ivpf::fuzz::check(can::co::decode_tpdo1(can::co::encode_tpdo1(node, tpdo), n2, again) == Status::kOk &&
                          again.statusword == tpdo.statusword && again.position == tpdo.position &&
                          again.velocity == tpdo.velocity,
                      "TPDO1 round trip");
  }
  (void)obstacles.on_frame(f, now_us);
  const hal::ObstacleList& list = obstacles.latest();
  ivpf::fuzz::check(list.count >= 0 && list.count <= hal::kMaxObstacles, "obstacle count in range");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ivpf::fuzz::Input in(data, size);
  can::co::ObstacleAssembler obstacles;
  std::uint64_t now_us = 0;
  while (!in.empty()) {
    now_us += in.u8() * 100U;
    decode_all(next_frame(in), obstacles, now_us);
  }
  return 0;
}
