#include "can/master/sdo_client.hpp"

#include <cstring>

namespace can::master {

using co::SdoFrame;
using co::SdoFrameKind;

bool SdoClient::upload(std::uint8_t node, std::uint16_t index, std::uint8_t subindex, std::uint64_t now_us) noexcept {
  if (state_ == State::kBusy) return false;
  *this = SdoClient{timeout_us_};
  state_ = State::kBusy;
  uploading_ = true;
  node_ = node;
  index_ = index;
  subindex_ = subindex;
  pending_ = Step::kInit;
  sent_us_ = now_us;
  return true;
}

bool SdoClient::download(std::uint8_t node, std::uint16_t index, std::uint8_t subindex, const std::uint8_t* data,
                         std::size_t n, std::uint64_t now_us) noexcept {
  if (state_ == State::kBusy || n > kMaxData || (n > 0 && data == nullptr)) return false;
  *this = SdoClient{timeout_us_};
  state_ = State::kBusy;
  uploading_ = false;
  node_ = node;
  index_ = index;
  subindex_ = subindex;
  if (n > 0) std::memcpy(buf_.data(), data, n);
  size_ = n;
  expedited_ = n >= 1 && n <= 4;
  pending_ = Step::kInit;
  sent_us_ = now_us;
  return true;
}

void SdoClient::fail(std::uint32_t code, bool by_server) noexcept {
  abort_ = code;
  by_server_ = by_server;
  state_ = State::kAborted;
  waiting_ = false;
  pending_ = by_server ? Step::kNone : Step::kAbort;  // tell the server why we gave up
}

void SdoClient::process(std::uint64_t now_us, co::FrameSink& out) noexcept {
  if (state_ == State::kBusy && waiting_ && now_us - sent_us_ > timeout_us_) {
    fail(co::abort_code::kTimeout, false);
  }
  if (pending_ == Step::kNone) return;
  SdoFrame s;
  s.node = node_;
  s.index = index_;
  s.subindex = subindex_;
  switch (pending_) {
    case Step::kInit:
      if (uploading_) {
        s.kind = SdoFrameKind::kInitUpload;
      } else {
        s.kind = SdoFrameKind::kInitDownload;
        s.expedited = expedited_;
        s.size_indicated = true;
        if (expedited_) {
          s.len = static_cast<std::uint8_t>(size_);
          for (std::size_t i = 0; i < size_; ++i) s.value |= static_cast<std::uint32_t>(buf_[i]) << (8U * i);
        } else {
          s.value = static_cast<std::uint32_t>(size_);
        }
      }
      break;
    case Step::kSegment:
      if (uploading_) {
        s.kind = SdoFrameKind::kUploadSegmentRequest;
        s.toggle = toggle_;
      } else {
        s.kind = SdoFrameKind::kDownloadSegment;
        s.toggle = toggle_;
        const std::size_t n = size_ - pos_ < 7 ? size_ - pos_ : 7;
        s.len = static_cast<std::uint8_t>(n);
        std::memcpy(s.data.data(), buf_.data() + pos_, n);
        s.last = pos_ + n >= size_;
      }
      break;
    case Step::kAbort:
      s.kind = SdoFrameKind::kAbort;
      s.value = abort_;
      break;
    case Step::kNone: return;
  }
  if (!out.send(co::encode_sdo_frame(s, false))) return;  // retried on the next call
  if (pending_ == Step::kSegment && !uploading_) {
    pos_ += s.len;
    ++segments_;
  }
  waiting_ = pending_ != Step::kAbort;
  pending_ = Step::kNone;
  sent_us_ = now_us;
}

bool SdoClient::on_frame(const co::Frame& f, std::uint64_t now_us) noexcept {
  if (f.id != co::kSdoTxBase + node_ || state_ != State::kBusy) return false;
  SdoFrame s;
  const co::Status st = co::decode_sdo_frame(f, true, s);
  if (!waiting_) return true;  // nothing asked: ignore
  if (st != co::Status::kOk) {
    fail(co::abort_code::kBadCommand, false);
    return true;
  }
  if (s.kind == SdoFrameKind::kAbort) {
    fail(s.value, true);
    return true;
  }
  waiting_ = false;
  sent_us_ = now_us;
  const bool initiate = !started_;
  if (uploading_) {
    if (initiate && s.kind == SdoFrameKind::kInitUploadResponse) {
      if (s.index != index_ || s.subindex != subindex_) return fail(co::abort_code::kBadCommand, false), true;
      if (s.expedited) {
        expedited_ = true;
        size_ = s.len != 0 ? s.len : 4;
        for (std::size_t i = 0; i < size_; ++i) buf_[i] = static_cast<std::uint8_t>(s.value >> (8U * i));
        finish();
        return true;
      }
      expect_ = s.size_indicated ? s.value : 0;
      if (expect_ > kMaxData) return fail(co::abort_code::kOutOfMemory, false), true;
      started_ = true;
      pending_ = Step::kSegment;
      return true;
    }
    if (!initiate && s.kind == SdoFrameKind::kUploadSegment) {
      if (s.toggle != toggle_) return fail(co::abort_code::kToggleBit, false), true;
      if (size_ + s.len > kMaxData) return fail(co::abort_code::kOutOfMemory, false), true;
      std::memcpy(buf_.data() + size_, s.data.data(), s.len);
      size_ += s.len;
      ++segments_;
      toggle_ = !toggle_;
      if (s.last && expect_ != 0 && size_ != expect_) return fail(co::abort_code::kLengthMismatch, false), true;
      return done_or_next_segment(s.last);
    }
    fail(co::abort_code::kBadCommand, false);
    return true;
  }
  // Download.
  if (initiate && s.kind == SdoFrameKind::kInitDownloadResponse) {
    if (s.index != index_ || s.subindex != subindex_) return fail(co::abort_code::kBadCommand, false), true;
    started_ = true;
    return done_or_next_segment(expedited_ || size_ == 0);
  }
  if (!initiate && s.kind == SdoFrameKind::kDownloadSegmentResponse) {
    if (s.toggle != toggle_) return fail(co::abort_code::kToggleBit, false), true;
    toggle_ = !toggle_;
    return done_or_next_segment(pos_ >= size_);
  }
  fail(co::abort_code::kBadCommand, false);
  return true;
}

}  // namespace can::master
