// Cia402Drive's start-up check (docs/can.md, "Start-up faults"): a drive found in Fault by the first
// TPDO after its bring-up has its error code read over SDO (0x603F, then the newest entry of the
// EMCY history 0x1003), and the configured policy (StartupFaultReset) decides: a fault reset
// (controlword bit 7, rising edge) and the enable sequence, or a failed bring-up naming the code.
#include "can/master/master.hpp"

namespace can::master {

bool is_connection_loss(std::uint16_t code) noexcept {
  switch (code) {
    case co::emcy::kCommunication:
    case co::emcy::kErrorPassive:
    case co::emcy::kHeartbeat:
    case co::emcy::kBusOffRecovered:
    case co::emcy::kRpdoTimeout: return true;
    default: return false;
  }
}

bool resets(StartupFaultReset p, std::uint16_t code) noexcept {
  switch (p) {
    case StartupFaultReset::kAll: return true;
    case StartupFaultReset::kNone: return false;
    case StartupFaultReset::kCommunication: break;
  }
  return is_connection_loss(code);
}

void Cia402Drive::start_check_tpdo(std::uint16_t statusword) noexcept {
  const hal::DriveState s = co::decode_state(statusword);
  const bool in_fault = s == hal::DriveState::kFault || s == hal::DriveState::kFaultReactionActive;
  switch (check_) {
    case StartCheck::kPending:
      if (!in_fault) {
        check_ = StartCheck::kDone;
        return;
      }
      startup_fault_ = {true, false, 0, statusword};
      if (fault_reset_pending_) {
        // An operator's explicit recovery resets any fault: no need to ask the drive why.
        start_check_decide(last_emcy_);
        return;
      }
      check_ = StartCheck::kErrorCode;
      check_tries_ = 0;
      return;
    case StartCheck::kResetting:
      if (!in_fault) {
        check_ = StartCheck::kDone;  // reset: the enable sequence follows (goal)
        return;
      }
      // A fault reaction still ramping down is not yet a Fault to reset; a Fault that stays after
      // the reset edges has a cause that is still there.
      if (s == hal::DriveState::kFault && ++fault_tpdos_ > cfg_.fault_reset_tpdos) {
        fail(BringUpError::Kind::kFaultPersists, 0, startup_fault_.code, 0);
        error_.index = co::obj::kErrorCode;
      }
      return;
    default: return;
  }
}

void Cia402Drive::start_check_decide(std::uint16_t code) noexcept {
  startup_fault_.code = code;
  if (fault_reset_pending_ || resets(cfg_.startup_fault_reset, code)) {
    startup_fault_.reset = true;
    fault_reset_pending_ = true;
    fault_tpdos_ = 0;
    check_ = StartCheck::kResetting;
    return;
  }
  check_ = StartCheck::kDone;
  fail(BringUpError::Kind::kFaultNotReset, 0, code, static_cast<std::uint32_t>(cfg_.startup_fault_reset));
  error_.index = co::obj::kErrorCode;
}

void Cia402Drive::start_check_sdo(const co::Sdo& s) noexcept {
  const bool error_code = check_ == StartCheck::kErrorCode;
  const std::uint16_t want_index = error_code ? co::obj::kErrorCode : co::obj::kErrorHistory;
  const std::uint8_t want_sub = error_code ? 0 : 1;
  if (!sdo_outstanding_ || s.index != want_index || s.subindex != want_sub) {
    ++counters_.unexpected_sdo;
    return;
  }
  sdo_outstanding_ = false;
  // An abort: the drive does not have the object (both are optional); a code of 0: none recorded.
  const auto code = static_cast<std::uint16_t>(s.kind == co::SdoKind::kUploadResponse ? s.value & 0xFFFFU : 0U);
  if (code != 0 || !error_code) {
    start_check_decide(code);
    return;
  }
  check_ = StartCheck::kHistory;
  check_tries_ = 0;
}

void Cia402Drive::start_check_process(std::uint64_t now_us, co::FrameSink& out) noexcept {
  if (check_ != StartCheck::kErrorCode && check_ != StartCheck::kHistory) {
    return;
  }
  const bool error_code = check_ == StartCheck::kErrorCode;
  const co::Sdo req{co::SdoKind::kUploadRequest, error_code ? co::obj::kErrorCode : co::obj::kErrorHistory,
                    static_cast<std::uint8_t>(error_code ? 0 : 1), 0, 0};
  if (sdo_outstanding_ && now_us - sdo_sent_us_ > cfg_.sdo_timeout_us) {
    ++counters_.sdo_timeouts;
    sdo_outstanding_ = false;
    if (++check_tries_ > cfg_.sdo_retries) {
      send(out, co::encode_sdo_request(cfg_.node, {co::SdoKind::kAbort, req.index, req.subindex,
                                                   co::abort_code::kTimeout, 0}));
      if (!error_code) {
        start_check_decide(0);  // no code to be had: a fault of unknown cause
        return;
      }
      check_ = StartCheck::kHistory;  // the next cycle asks the EMCY history
      check_tries_ = 0;
      return;
    }
  }
  if (!sdo_outstanding_ && send(out, co::encode_sdo_request(cfg_.node, req))) {
    sdo_outstanding_ = true;
    sdo_sent_us_ = now_us;
  }
}

}  // namespace can::master
