#pragma once
// CANopen CiA 301 codecs as pure functions: NMT, SYNC, heartbeat, EMCY and SDO expedited transfer.
// Encoders build a Frame; decoders check identifier range and length and return a Status, never
// trusting the input (a wrong DLC or an unknown command is an error code, not a crash).
#include <cstdint>

#include "can/protocol/frame.hpp"

namespace can::co {

enum class Status : std::uint8_t {
  kOk = 0,
  kWrongId,       // frame is not of this kind
  kWrongLength,   // DLC does not match
  kBadValue,      // field out of range / unknown command specifier
  kUnsupported,   // valid CANopen, but not handled here (e.g. segmented SDO)
};
const char* to_string(Status s) noexcept;

// COB-ID bases (CiA 301 predefined connection set).
inline constexpr std::uint32_t kNmtId = 0x000;
inline constexpr std::uint32_t kSyncId = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;
inline constexpr std::uint32_t kTpdo1Base = 0x180;
inline constexpr std::uint32_t kRpdo1Base = 0x200;
inline constexpr std::uint32_t kSdoTxBase = 0x580;  // server -> client
inline constexpr std::uint32_t kSdoRxBase = 0x600;  // client -> server
inline constexpr std::uint32_t kHeartbeatBase = 0x700;

inline constexpr bool valid_node(int n) noexcept { return n >= 1 && n <= 127; }

// --- NMT ---------------------------------------------------------------------------------------
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};
struct Nmt {
  NmtCommand command;
  std::uint8_t node;  // 0: all nodes
};
Frame encode_nmt(NmtCommand cmd, std::uint8_t node) noexcept;
Status decode_nmt(const Frame& f, Nmt& out) noexcept;

// --- SYNC --------------------------------------------------------------------------------------
Frame encode_sync() noexcept;                       // no counter (DLC 0)
Frame encode_sync(std::uint8_t counter) noexcept;   // with counter (DLC 1, 1..240)
Status decode_sync(const Frame& f, int& counter) noexcept;  // counter -1 when absent

// --- Heartbeat ---------------------------------------------------------------------------------
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};
struct Heartbeat {
  std::uint8_t node;
  NmtState state;
};
Frame encode_heartbeat(std::uint8_t node, NmtState state) noexcept;
Status decode_heartbeat(const Frame& f, Heartbeat& out) noexcept;

// --- EMCY --------------------------------------------------------------------------------------
namespace emcy {
inline constexpr std::uint16_t kNoError = 0x0000;
inline constexpr std::uint16_t kGeneric = 0x1000;
inline constexpr std::uint16_t kDcLinkOverVoltage = 0x3210;
inline constexpr std::uint16_t kTemperature = 0x4210;
inline constexpr std::uint16_t kMotorBlocked = 0x7121;
inline constexpr std::uint16_t kSensor = 0x7300;
inline constexpr std::uint16_t kCanOverrun = 0x8110;
inline constexpr std::uint16_t kHeartbeat = 0x8130;
inline constexpr std::uint16_t kPdoLength = 0x8210;
inline constexpr std::uint16_t kRpdoTimeout = 0x8250;
inline constexpr std::uint16_t kPositionLimit = 0x8611;   // positioning controller: following/limit
inline constexpr std::uint16_t kControl = 0x8A00;
inline constexpr std::uint16_t kCommunication = 0x8100;
inline constexpr std::uint16_t kErrorPassive = 0x8120;
inline constexpr std::uint16_t kBusOffRecovered = 0x8140;
}  // namespace emcy
// The CiA 301 / CiA 402 name of an error code (EMCY, 0x603F, 0x1003), by its most specific entry:
// "heartbeat or life guard error" for 0x8130, the class ("temperature") for an unlisted 0x42xx,
// "manufacturer-specific" for 0xFFxx.
const char* emcy_text(std::uint16_t code) noexcept;
struct Emcy {
  std::uint8_t node;
  std::uint16_t code;
  std::uint8_t error_register;
  std::array<std::uint8_t, 5> manufacturer;
};
Frame encode_emcy(const Emcy& e) noexcept;
// The error register (0x1001, EMCY byte 2) for an active error `code` (CiA 301): bit 0 generic,
// with bit 1 current (0x2xxx), 2 voltage (0x3xxx), 3 temperature (0x4xxx), 4 communication
// (0x81xx, 0x82xx), 5 device profile specific (0x83xx-0x8Fxx: CiA 402's controllers), 7
// manufacturer specific (0xFFxx); 0 for 0x0000 (no error).
std::uint8_t error_register_of(std::uint16_t code) noexcept;
Status decode_emcy(const Frame& f, Emcy& out) noexcept;

// --- SDO expedited -----------------------------------------------------------------------------
namespace abort_code {
// CiA 301 SDO abort codes (table 22 of CiA 301 v4.2).
inline constexpr std::uint32_t kToggleBit = 0x05030000;
inline constexpr std::uint32_t kTimeout = 0x05040000;
inline constexpr std::uint32_t kBadCommand = 0x05040001;
inline constexpr std::uint32_t kBlockSize = 0x05040002;
inline constexpr std::uint32_t kSequence = 0x05040003;
inline constexpr std::uint32_t kCrc = 0x05040004;
inline constexpr std::uint32_t kOutOfMemory = 0x05040005;
inline constexpr std::uint32_t kUnsupportedAccess = 0x06010000;
inline constexpr std::uint32_t kWriteOnly = 0x06010001;
inline constexpr std::uint32_t kReadOnly = 0x06010002;
inline constexpr std::uint32_t kNoObject = 0x06020000;
inline constexpr std::uint32_t kNotMappable = 0x06040041;
inline constexpr std::uint32_t kPdoTooLong = 0x06040042;
inline constexpr std::uint32_t kParameterIncompatible = 0x06040043;
inline constexpr std::uint32_t kInternalIncompatible = 0x06040047;
inline constexpr std::uint32_t kHardware = 0x06060000;
inline constexpr std::uint32_t kLengthMismatch = 0x06070010;
inline constexpr std::uint32_t kTooLong = 0x06070012;
inline constexpr std::uint32_t kTooShort = 0x06070013;
inline constexpr std::uint32_t kNoSubindex = 0x06090011;
inline constexpr std::uint32_t kValueRange = 0x06090030;
inline constexpr std::uint32_t kValueTooHigh = 0x06090031;
inline constexpr std::uint32_t kValueTooLow = 0x06090032;
inline constexpr std::uint32_t kMaxBelowMin = 0x06090036;
inline constexpr std::uint32_t kResource = 0x060A0023;
inline constexpr std::uint32_t kGeneral = 0x08000000;
inline constexpr std::uint32_t kCannotStore = 0x08000020;
inline constexpr std::uint32_t kLocalControl = 0x08000021;
inline constexpr std::uint32_t kDeviceState = 0x08000022;
inline constexpr std::uint32_t kNoDictionary = 0x08000023;
inline constexpr std::uint32_t kNoData = 0x08000024;
}  // namespace abort_code
const char* abort_text(std::uint32_t code) noexcept;

enum class SdoKind : std::uint8_t {
  kDownloadRequest,   // client -> server: write `size` bytes of `value`
  kDownloadResponse,  // server -> client: write done
  kUploadRequest,     // client -> server: read
  kUploadResponse,    // server -> client: `size` bytes of `value` (size 0: not indicated, 4 sent)
  kAbort,             // either way: `value` is the abort code
};
struct Sdo {
  SdoKind kind;
  std::uint16_t index;
  std::uint8_t subindex;
  std::uint32_t value;  // data (little-endian, zero-extended) or abort code
  std::uint8_t size;    // 1..4 bytes of data; 0 = not indicated
};
// Client requests go to 0x600+node, server responses to 0x580+node.
Frame encode_sdo_request(std::uint8_t node, const Sdo& s) noexcept;
Frame encode_sdo_response(std::uint8_t node, const Sdo& s) noexcept;
// Decode a frame on 0x600+node (client->server) or 0x580+node (server->client); `node` gets the id.
Status decode_sdo_request(const Frame& f, std::uint8_t& node, Sdo& out) noexcept;
Status decode_sdo_response(const Frame& f, std::uint8_t& node, Sdo& out) noexcept;

}  // namespace can::co

namespace can::co {

// --- SDO frames of every kind, segmented transfer included (CiA 301 7.2.4.3) -------------------
// The expedited helpers above cover the configuration's fast path; these cover the rest: initiate
// with size indicated (e = 0, s = 1), download and upload segments with their toggle bit.
enum class SdoFrameKind : std::uint8_t {
  kInitDownload,          // client: initiate download (expedited or with size)
  kInitDownloadResponse,  // server
  kInitUpload,            // client
  kInitUploadResponse,    // server: expedited data or the size of a segmented upload
  kDownloadSegment,       // client: up to 7 bytes, toggle, last
  kDownloadSegmentResponse,  // server: toggle
  kUploadSegmentRequest,  // client: toggle
  kUploadSegment,         // server: up to 7 bytes, toggle, last
  kAbort,                 // either way
};
struct SdoFrame {
  SdoFrameKind kind = SdoFrameKind::kAbort;
  std::uint8_t node = 0;
  std::uint16_t index = 0;       // initiate frames and aborts
  std::uint8_t subindex = 0;
  bool expedited = false;        // initiate: data in bytes 4..7
  bool size_indicated = false;
  std::uint32_t value = 0;       // expedited data, indicated size, or abort code
  bool toggle = false;           // segments
  bool last = false;             // segments: c bit
  std::uint8_t len = 0;          // expedited data bytes (1..4, 0 = not indicated) or segment bytes (0..7)
  std::array<std::uint8_t, 7> data{};  // segment payload
};
// from_server: the frame is on 0x580+node (server -> client), else on 0x600+node.
Frame encode_sdo_frame(const SdoFrame& s, bool from_server) noexcept;
Status decode_sdo_frame(const Frame& f, bool from_server, SdoFrame& out) noexcept;

// --- Object dictionary entries (CiA 301 7.4, CiA 306 AccessType) ------------------------------
enum class Access : std::uint8_t { kRo, kWo, kRw, kRwr, kRww, kConst };
const char* to_string(Access a) noexcept;
// Size in bytes of a basic CiA 301 data type (0: not a fixed-size basic type).
int type_size(std::uint16_t data_type) noexcept;

}  // namespace can::co
