#include "can/master/master.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace can::master {

// ---- BusMaster ---------------------------------------------------------------------------------

BusConfig default_bus_config() noexcept {
  BusConfig c;
  for (int j = 0; j < hal::kJoints; ++j) {
    c.drives[static_cast<std::size_t>(j)].node = static_cast<std::uint8_t>(j + 1);
    c.drives[static_cast<std::size_t>(j)].master_node = c.master_node;
    c.drives[static_cast<std::size_t>(j)].cycle_us = c.cycle_us;
  }
  return c;
}

BusMaster::BusMaster(const BusConfig& cfg) noexcept : cfg_{cfg} {
  for (std::size_t j = 0; j < drives_.size(); ++j) {
    drives_[j] = Cia402Drive{cfg.drives[j]};
  }
}

void BusMaster::start(std::uint64_t now_us) noexcept {
  now_us_ = now_us;
  for (auto& d : drives_) {
    d.start(now_us);
  }
}

void BusMaster::on_bus_event(BusEvent e, std::uint64_t now_us) noexcept {
  now_us_ = now_us;
  switch (e) {
    case BusEvent::kErrorPassive:
      if (!status_.error_passive) {
        ++status_.passive_episodes;
      }
      status_.error_passive = true;
      break;
    case BusEvent::kErrorActive:
      status_.error_passive = false;
      break;
    case BusEvent::kBusOff:
      status_.bus_off = true;
      break;
    case BusEvent::kRestarted:
      // After bus-off every drive may have reset or taken its communication-error reaction
      // (0x1029): configure them all again from reset communication.
      status_.bus_off = false;
      status_.error_passive = false;
      ++status_.restarts;
      start(now_us);
      break;
  }
}

void BusMaster::on_frame(const co::Frame& f, std::uint64_t now_us) noexcept {
  now_us_ = now_us;
  if (!f.is_error() && !f.is_extended()) {
    // Frames only a master sends, which this master never receives from itself: another master.
    const bool sync = f.id == co::kSyncId;
    const bool nmt = f.id == co::kNmtId;
    const bool master_hb = f.id == co::kHeartbeatBase + cfg_.master_node;
    bool rpdo = false;  // a second producer of one of our drives' RPDO1
    for (const auto& d : drives_) {
      rpdo = rpdo || f.id == co::kRpdo1Base + d.config().node;
    }
    if (sync || nmt || master_hb || rpdo) {
      if (!status_.second_master) {
        status_.second_master = true;
        status_.second_master_id = f.id;
      }
      return;
    }
  }
  if (obstacles_.on_frame(f, now_us)) {
    return;
  }
  for (auto& d : drives_) {
    if (d.on_frame(f, now_us)) {
      return;
    }
  }
  ++unknown_frames_;
}

bool BusMaster::send_sync(std::uint64_t now_us, co::FrameSink& out) noexcept {
  now_us_ = now_us;
  if (!any_running()) {
    return false;
  }
  if (!out.send(co::encode_sync())) {
    ++send_failures_;
    return false;
  }
  for (auto& d : drives_) {
    d.note_sync(now_us);
  }
  return true;
}

void BusMaster::send_heartbeat_when_due(std::uint64_t now_us, co::FrameSink& out) noexcept {
  if (!heartbeat_sent_ || now_us - last_heartbeat_us_ >= cfg_.master_heartbeat_ms * 1000ULL) {
    if (out.send(co::encode_heartbeat(cfg_.master_node, co::NmtState::kOperational))) {
      heartbeat_sent_ = true;
      last_heartbeat_us_ = now_us;
    } else {
      ++send_failures_;
    }
  }
}

void BusMaster::send_commands(std::uint64_t now_us, co::FrameSink& out) noexcept {
  now_us_ = now_us;
  for (auto& d : drives_) {
    d.process(now_us, out);
  }
  send_heartbeat_when_due(now_us, out);
}

void BusMaster::cycle(std::uint64_t now_us, co::FrameSink& out) noexcept {
  // RPDOs first, then SYNC (the drives apply the RPDO at SYNC), then the heartbeat: the order of the
  // golden traces.
  now_us_ = now_us;
  for (auto& d : drives_) {
    d.process(now_us, out);
  }
  send_sync(now_us, out);
  send_heartbeat_when_due(now_us, out);
}

bool BusMaster::any_running() const noexcept {
  for (const auto& d : drives_) {
    if (d.phase() == DrivePhase::kRunning) return true;
  }
  return false;
}

bool BusMaster::any_failed() const noexcept {
  for (const auto& d : drives_) {
    if (d.phase() == DrivePhase::kFailed) return true;
  }
  return false;
}

bool BusMaster::awaiting_feedback() const noexcept {
  for (const auto& d : drives_) {
    if (d.phase() == DrivePhase::kRunning && d.awaiting_reply()) return true;
  }
  return false;
}

bool BusMaster::read(hal::JointBusFeedback& out) noexcept {
  bool any = false;
  for (int j = 0; j < hal::kJoints; ++j) {
    hal::JointFeedback& fb = out.joints[static_cast<std::size_t>(j)];
    fb = drive(j).feedback(now_us_);
    if (status_.second_master) {
      fb.state = hal::DriveState::kLost;  // nobody knows whose commands the drives follow
      fb.link = hal::LinkLoss::kSecondMaster;
      fb.fresh = false;
    }
    any = any || fb.fresh;
  }
  out.stamp_us = now_us_;
  out.error_count = error_count();
  return any;
}

void BusMaster::write(const hal::JointCommand& cmd) noexcept {
  for (int j = 0; j < hal::kJoints; ++j) {
    drive(j).set_target_velocity(cmd.velocity_rad_s[static_cast<std::size_t>(j)]);
  }
}

void BusMaster::request(hal::DriveRequest r, int joint) noexcept {
  if (joint == -1) {
    for (auto& d : drives_) {
      d.request(r);
    }
  } else if (joint >= 0 && joint < hal::kJoints) {
    drive(joint).request(r);
  } else {
    ++rejected_commands_;
  }
}

bool BusMaster::read(hal::ObstacleList& out) noexcept {
  out = obstacles_.latest();
  return out.stamp_us != 0;
}

bool BusMaster::all_in(hal::DriveState s) const noexcept {
  for (const auto& d : drives_) {
    if (d.state() != s) {
      return false;
    }
  }
  return true;
}

bool BusMaster::awaiting_reply() const noexcept {
  for (const auto& d : drives_) {
    if (d.awaiting_reply()) {
      return true;
    }
  }
  return false;
}

std::uint32_t BusMaster::error_count() const noexcept {
  std::uint32_t n = unknown_frames_ + rejected_commands_ + send_failures_ + obstacles_.errors();
  n += status_.restarts + status_.passive_episodes + (status_.second_master ? 1U : 0U);
  for (const auto& d : drives_) {
    const auto& c = d.counters();
    n += c.bad_frames + c.emcy + c.heartbeat_timeouts + c.feedback_timeouts + c.sdo_timeouts +
         c.unexpected_bootups + c.send_failures + c.rejected_commands + c.unexpected_sdo + c.frozen_feedback +
         c.link_faults;
  }
  return n;
}

}  // namespace can::master
