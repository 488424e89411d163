#include "can/protocol/mapping.hpp"

#include <cmath>
#include <limits>

#include "codec.hpp"

namespace can::co {

namespace {
template <typename T>
T scale(double v, double unit, bool& ok) noexcept {
  if (!std::isfinite(v)) {
    ok = false;
    return 0;
  }
  const double x = std::round(v / unit);
  constexpr double lo = static_cast<double>(std::numeric_limits<T>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<T>::max());
  if (x < lo) {
    ok = false;
    return std::numeric_limits<T>::min();
  }
  if (x > hi) {
    ok = false;
    return std::numeric_limits<T>::max();
  }
  return static_cast<T>(x);
}
}  // namespace

using co::detail::make;
using co::detail::node_of;
using co::detail::plain;

std::int32_t to_i32(double v, double unit, bool& ok) noexcept { return scale<std::int32_t>(v, unit, ok); }
std::int16_t to_i16(double v, double unit, bool& ok) noexcept { return scale<std::int16_t>(v, unit, ok); }
std::uint16_t to_u16(double v, double unit, bool& ok) noexcept { return scale<std::uint16_t>(v, unit, ok); }

Frame encode_rpdo1(std::uint8_t node, const Rpdo1& p) noexcept {
  Frame f = make(co::kRpdo1Base + node, kRpdo1Len);
  put_u16(f, 0, p.controlword);
  put_i32(f, 2, p.target_velocity);
  return f;
}

co::Status decode_rpdo1(const Frame& f, std::uint8_t& node, Rpdo1& out) noexcept {
  const co::Status st = node_of(f, co::kRpdo1Base, kRpdo1Len, node);
  if (st == co::Status::kOk) out = {get_u16(f, 0), get_i32(f, 2)};
  return st;
}

Frame encode_tpdo1(std::uint8_t node, const Tpdo1& p) noexcept {
  Frame f = make(co::kTpdo1Base + node, kTpdo1Len);
  put_u16(f, 0, p.statusword);
  put_i32(f, 2, p.position);
  put_i16(f, 6, p.velocity);
  return f;
}

co::Status decode_tpdo1(const Frame& f, std::uint8_t& node, Tpdo1& out) noexcept {
  const co::Status st = node_of(f, co::kTpdo1Base, kTpdo1Len, node);
  if (st == co::Status::kOk) out = {get_u16(f, 0), get_i32(f, 2), get_i16(f, 6)};
  return st;
}

Frame encode_tpdo1_standard(std::uint8_t node, std::uint16_t statusword, std::int32_t position) noexcept {
  Frame f = make(co::kTpdo1Base + node, kTpdo1StandardLen);
  put_u16(f, 0, statusword);
  put_i32(f, 2, position);
  return f;
}

co::Status decode_tpdo1_standard(const Frame& f, std::uint8_t& node, Tpdo1& out) noexcept {
  const co::Status st = node_of(f, co::kTpdo1Base, kTpdo1StandardLen, node);
  if (st == co::Status::kOk) out = {get_u16(f, 0), get_i32(f, 2), 0};
  return st;
}

Frame encode_tpdo2(std::uint8_t node, const Tpdo2& p) noexcept {
  Frame f = make(kTpdo2Base + node, p.has_error_code ? std::uint8_t{6} : std::uint8_t{4});
  put_i32(f, 0, p.velocity);
  if (p.has_error_code) put_u16(f, 4, p.error_code);
  return f;
}

co::Status decode_tpdo2(const Frame& f, std::uint8_t& node, Tpdo2& out) noexcept {
  const std::uint8_t len = f.len == 6 ? std::uint8_t{6} : std::uint8_t{4};
  const co::Status st = node_of(f, kTpdo2Base, len, node);
  if (st == co::Status::kOk) out = {get_i32(f, 0), len == 6 ? get_u16(f, 4) : std::uint16_t{0}, len == 6};
  return st;
}

int encode_obstacle(int slot, std::uint8_t seq, const hal::Obstacle& o, Frame (&out)[4]) noexcept {
  if (slot < 0 || slot >= hal::kMaxObstacles) {
    return 0;
  }
  const auto s = static_cast<std::uint32_t>(slot);
  bool ok = true;
  Frame pose;
  pose.id = kObstaclePoseBase + s;
  pose.len = 8;
  pose.data[0] = o.id;
  pose.data[1] = static_cast<std::uint8_t>(o.shape);
  Frame vel;
  vel.id = kObstacleVelocityBase + s;
  vel.len = 8;
  vel.data[0] = o.id;
  vel.data[1] = seq;
  Frame size;
  size.id = kObstacleSizeBase + s;
  size.len = 8;
  size.data[0] = o.id;
  size.data[1] = seq;
  for (int k = 0; k < 3; ++k) {
    const auto i = static_cast<std::size_t>(k);
    put_i16(pose, 2 + 2 * k, to_i16(o.position_m[i], kObstaclePositionUnitM, ok));
    put_i16(vel, 2 + 2 * k, to_i16(o.velocity_m_s[i], kObstacleVelocityUnitMS, ok));
    if (!(o.size_m[i] >= 0.0)) {
      ok = false;
    }
    put_u16(size, 2 + 2 * k, to_u16(o.size_m[i], kObstacleSizeUnitM, ok));
  }
  if (!ok) {
    return 0;
  }
  out[0] = pose;
  out[1] = vel;
  out[2] = size;
  if (o.shape == hal::ObstacleShape::kSphere) {
    return 3;
  }
  const auto& q = o.orientation_wxyz;
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 1e-9) || !std::isfinite(n)) {
    return 0;
  }
  Frame orient;
  orient.id = kObstacleOrientationBase + s;
  orient.len = 8;
  for (int k = 0; k < 4; ++k) {
    put_i16(orient, 2 * k, to_i16(q[static_cast<std::size_t>(k)] / n, kQuaternionUnit, ok));
  }
  out[3] = orient;
  return 4;
}

Frame encode_obstacle_end(std::uint8_t seq, std::uint8_t count, std::uint32_t sensor_ms, std::uint64_t age_us) noexcept {
  Frame f;
  f.id = kObstacleEndId;
  f.len = kObstacleEndLen;
  f.data[0] = seq;
  f.data[1] = count;
  put_u32(f, 2, sensor_ms);
  const std::uint64_t units = (age_us + 50U) / 100U;  // 0.1 ms, rounded
  put_u16(f, 6, static_cast<std::uint16_t>(units > kObstacleAgeMax ? kObstacleAgeMax : units));
  return f;
}

bool ObstacleAssembler::on_frame(const Frame& f, std::uint64_t now_us) noexcept {
  if (f.id < kObstaclePoseBase || f.id > kObstacleEndId) {
    return false;
  }
  if (!plain(f)) {
    ++errors_;
    return true;
  }
  if (f.id == kObstacleEndId) {
    if (f.len == kObstacleEndLenV1) {
      ++v1_list_ends_;  // an old sensor: no capture age, so no list (named at start-up)
      ++errors_;
      return true;
    }
    if (f.len != kObstacleEndLen || f.data[1] > hal::kMaxObstacles) {
      ++errors_;
      return true;
    }
    const std::uint8_t seq = f.data[0];
    const int count = f.data[1];
    hal::ObstacleList next;
    for (int i = 0; i < count; ++i) {
      Slot& sl = slots_[static_cast<std::size_t>(i)];
      const std::uint8_t need =
          sl.o.shape == hal::ObstacleShape::kSphere ? (kPose | kVel | kSize) : (kPose | kVel | kSize | kOrient);
      if ((sl.have & need) != need || sl.seq != seq) {
        ++errors_;  // incomplete or mixed publication: keep the previous list
        return true;
      }
      next.items[static_cast<std::size_t>(i)] = sl.o;
    }
    for (auto& sl : slots_) {
      sl.have = 0;
    }
    next.count = count;
    next.stamp_us = now_us;
    const std::uint64_t age_us = static_cast<std::uint64_t>(get_u16(f, 6)) * 100U;
    next.capture_us = now_us > age_us ? now_us - age_us : 1;
    next.sequence = latest_.sequence + 1;
    next.error_count = errors_;
    latest_ = next;
    return true;
  }
  if (f.len != 8) {
    ++errors_;
    return true;
  }
  const std::uint32_t kind = (f.id - kObstaclePoseBase) >> 4;
  Slot& sl = slots_[(f.id - kObstaclePoseBase) & 0x0FU];
  switch (kind) {
    case 0: {
      if (f.data[1] > static_cast<std::uint8_t>(hal::ObstacleShape::kBox)) {
        ++errors_;
        sl.have = 0;
        return true;
      }
      sl.have = kPose;
      sl.o = hal::Obstacle{};
      sl.o.id = f.data[0];
      sl.o.shape = static_cast<hal::ObstacleShape>(f.data[1]);
      sl.o.stamp_us = now_us;
      for (int k = 0; k < 3; ++k) {
        sl.o.position_m[static_cast<std::size_t>(k)] = get_i16(f, 2 + 2 * k) * kObstaclePositionUnitM;
      }
      return true;
    }
    case 1:
    case 2: {
      if ((sl.have & kPose) == 0 || f.data[0] != sl.o.id ||
          ((sl.have & (kVel | kSize)) != 0 && f.data[1] != sl.seq)) {
        ++errors_;
        sl.have = 0;
        return true;
      }
      sl.seq = f.data[1];
      for (int k = 0; k < 3; ++k) {
        const auto i = static_cast<std::size_t>(k);
        if (kind == 1) {
          sl.o.velocity_m_s[i] = get_i16(f, 2 + 2 * k) * kObstacleVelocityUnitMS;
        } else {
          sl.o.size_m[i] = get_u16(f, 2 + 2 * k) * kObstacleSizeUnitM;
        }
      }
      sl.have = static_cast<std::uint8_t>(sl.have | (kind == 1 ? kVel : kSize));
      return true;
    }
    default: {
      double q[4];
      double n2 = 0.0;
      for (int k = 0; k < 4; ++k) {
        q[k] = get_i16(f, 2 * k) * kQuaternionUnit;
        n2 += q[k] * q[k];
      }
      if ((sl.have & kPose) == 0 || n2 < 0.5) {
        ++errors_;
        sl.have = 0;
        return true;
      }
      const double n = std::sqrt(n2);
      for (int k = 0; k < 4; ++k) {
        sl.o.orientation_wxyz[static_cast<std::size_t>(k)] = q[k] / n;
      }
      sl.have = static_cast<std::uint8_t>(sl.have | kOrient);
      return true;
    }
  }
}

}  // namespace can::co
