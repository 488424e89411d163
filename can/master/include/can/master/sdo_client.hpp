#pragma once
// can::master::SdoClient: one SDO client channel (CiA 301) for transfers of any length up to kMaxData bytes:
// expedited when the data fit in 4 bytes, segmented otherwise (7 bytes per segment, alternating
// toggle bit). Protocol logic only: time comes in as an argument, frames go out through a FrameSink,
// so timeouts and protocol errors are tested without sleeping. Failures end in an abort code with
// its CiA 301 meaning (co::abort_text): the server's own abort, or the one this client sent
// (0x05040000 timeout, 0x05030000 toggle bit, 0x05040001 unexpected command, 0x06070010 length).
#include <array>
#include <cstddef>
#include <cstdint>

#include "can/protocol/canopen.hpp"
#include "can/protocol/frame.hpp"

namespace can::master {

class SdoClient {
 public:
  static constexpr std::size_t kMaxData = 256;
  enum class State : std::uint8_t { kIdle, kBusy, kDone, kAborted };

  explicit SdoClient(std::uint32_t timeout_us = 50000) noexcept : timeout_us_{timeout_us} {}

  // Starts a transfer; false while another is busy or when n exceeds kMaxData.
  bool upload(std::uint8_t node, std::uint16_t index, std::uint8_t subindex, std::uint64_t now_us) noexcept;
  bool download(std::uint8_t node, std::uint16_t index, std::uint8_t subindex, const std::uint8_t* data,
                std::size_t n, std::uint64_t now_us) noexcept;
  // Feeds a received frame; true when it was this transfer's.
  bool on_frame(const co::Frame& f, std::uint64_t now_us) noexcept;
  // Sends what is due (the request, the next segment, an abort) and checks the timeout.
  void process(std::uint64_t now_us, co::FrameSink& out) noexcept;

  [[nodiscard]] State state() const noexcept { return state_; }
  [[nodiscard]] std::uint32_t abort_code() const noexcept { return abort_; }
  [[nodiscard]] bool aborted_by_server() const noexcept { return by_server_; }
  [[nodiscard]] const std::uint8_t* data() const noexcept { return buf_.data(); }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] int segments() const noexcept { return segments_; }
  [[nodiscard]] bool expedited() const noexcept { return expedited_; }

 private:
  enum class Step : std::uint8_t { kNone, kInit, kSegment, kAbort };
  void fail(std::uint32_t code, bool by_server) noexcept;
  void finish() noexcept { state_ = State::kDone; pending_ = Step::kNone; }
  // After an accepted reply: done, or the next segment is due. True (the frame was the transfer's).
  bool done_or_next_segment(bool done) noexcept {
    if (done) {
      finish();
    } else {
      pending_ = Step::kSegment;
    }
    return true;
  }

  std::uint32_t timeout_us_;
  State state_ = State::kIdle;
  bool uploading_ = false;
  bool expedited_ = false;
  std::uint8_t node_ = 0;
  std::uint16_t index_ = 0;
  std::uint8_t subindex_ = 0;
  std::array<std::uint8_t, kMaxData> buf_{};
  std::size_t size_ = 0;      // download: bytes to send; upload: bytes received
  std::size_t expect_ = 0;    // upload: indicated size (0: not indicated)
  std::size_t pos_ = 0;       // download: bytes sent
  bool toggle_ = false;
  bool started_ = false;  // the initiate response was accepted
  int segments_ = 0;
  Step pending_ = Step::kNone;  // the frame process() has to send
  bool waiting_ = false;        // a response is due
  std::uint64_t sent_us_ = 0;
  std::uint32_t abort_ = 0;
  bool by_server_ = false;
};

}  // namespace can::master
