#pragma once
// can::device::Cia402Slave: the device side of CANopen for one CiA 402 drive (node 1..127) over an
// abstract can::device::Axis. NMT slave with boot-up and heartbeat producer; SDO server (expedited
// and segmented) over its object dictionary: every object is served with its default value, access
// and size, an object the dictionary lacks is not (abort 0x06020000), and the objects with a
// behaviour (statusword, position, PDO parameters, factor group, ...) act on the axis; the CiA 402
// power state machine (one transition per SYNC), cyclic synchronous velocity (mode 9), a consumer
// of the master's heartbeat with the 0x1029 reaction, EMCY on limit violations and a lost master,
// EMCY 0x0000 on fault reset. Position and velocity are reported in the factor group's units.
//
// PDOs behave as on a real drive: after power-on and after every reset communication the mapping is
// the dictionary's default, and only what the master writes to 0x1400-0x1403, 0x1600-0x1603,
// 0x1800-0x1803 and 0x1A00-0x1A03 changes it (CiA 301 rules: the COB-ID's bit 31 must be set and the
// mapping count 0 while entries are written). With the project's EDS a master that skips the
// configuration gets a 2-byte TPDO1 and its 6-byte RPDO1 is answered with EMCY 0x8220 (PDO length
// exceeded):
//   default RPDO1 0x200+n {0x6040}           event    RPDO2 0x300+n {0x6040, 0x6060}  event
//           RPDO3 disabled {0x6040, 0x60FF}           RPDO4 0x500+n {0x6040, 0x60FF}  event
//           TPDO1 0x180+n {0x6041}           event    TPDO2 0x280+n {0x6041, 0x6061}  event
//           TPDO3 disabled {0x6041, 0x6064}  SYNC     TPDO4 disabled {0x6041, 0x606C}  SYNC
// Faults can be injected (DriveFault): what a faulty drive does on the bus.
//
// Contract: time is an argument, frames go out through a can::co::FrameSink; every call is noexcept.
// The dictionary is built at start-up (set_dictionary takes it); afterwards only the texts of
// string objects (written by SDO, restored at power-on and reset) may touch the heap. The slave
// drives the axis it was given and never owns it (rebind() when the owner is copied or moved).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "can/device/axis.hpp"
#include "can/protocol/canopen.hpp"
#include "can/protocol/cia402.hpp"
#include "can/protocol/frame.hpp"
#include "hal/joint_bus.hpp"

namespace can::device {

enum class DriveFault : std::uint8_t {
  kNone = 0,
  kSilent,          // stops answering anything (no heartbeat, no PDO, no SDO)
  kFault,           // goes to Fault now (EMCY 0x4210), once; fault reset works afterwards
  kCorruptPdo,      // TPDO1 sent with a wrong DLC (5 instead of 8)
  kFreezePosition,  // position actual stops updating (stuck encoder), velocity actual reads 0
  kPreOperational,  // drops to NMT pre-operational on its own (heartbeat says so; no PDOs)
  kStopped,         // drops to NMT stopped on its own
  kLocal,           // statusword bit 9 (remote) cleared: takes no commands from the bus
};
const char* to_string(DriveFault f) noexcept;
bool parse_fault(const char* s, DriveFault& out) noexcept;

// One object of a device's dictionary: what its EDS says (can::config::device_dictionary), and its
// value now.
struct OdEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint16_t data_type = 0;
  co::Access access = co::Access::kRo;
  bool pdo_mapping = false;
  std::uint32_t default_value = 0;  // numeric objects ($NODEID resolved)
  std::uint32_t value = 0;
  std::string default_text;         // VISIBLE_STRING objects
  std::string text;
};

class Cia402Slave {
 public:
  // Node `node` driving `axis`, with an empty dictionary until set_dictionary().
  Cia402Slave(std::uint8_t node, Axis& axis) noexcept;
  // Replaces the dictionary (start-up); power_on() applies its defaults.
  void set_dictionary(std::vector<OdEntry> od) noexcept;
  [[nodiscard]] const std::vector<OdEntry>& dictionary() const noexcept { return od_; }
  // The axis to drive from now on (the owner of slave and axis was copied or moved).
  void rebind(Axis& axis) noexcept { axis_ = &axis; }
  [[nodiscard]] const Axis& axis() const noexcept { return *axis_; }

  // Power-on: boot-up message, pre-operational.
  void power_on(std::uint64_t now_us, co::FrameSink& out) noexcept;
  void on_frame(const co::Frame& f, std::uint64_t now_us, co::FrameSink& out) noexcept;
  // Timers: heartbeat producer, master-heartbeat consumer.
  void process(std::uint64_t now_us, co::FrameSink& out) noexcept;
  void inject(DriveFault f, std::uint64_t now_us, co::FrameSink& out) noexcept;

  [[nodiscard]] std::uint8_t node() const noexcept { return node_; }
  [[nodiscard]] co::NmtState nmt() const noexcept { return nmt_; }
  [[nodiscard]] hal::DriveState state() const noexcept { return state_; }
  [[nodiscard]] std::uint16_t statusword() const noexcept;
  [[nodiscard]] DriveFault fault() const noexcept { return fault_; }
  [[nodiscard]] std::int8_t mode() const noexcept { return mode_; }
  [[nodiscard]] std::uint16_t error_code() const noexcept { return error_code_; }
  [[nodiscard]] std::uint32_t bad_frames() const noexcept { return bad_frames_; }
  [[nodiscard]] std::uint32_t syncs() const noexcept { return syncs_; }
  [[nodiscard]] bool remote() const noexcept { return remote_; }
  void set_remote(bool on) noexcept { remote_ = on; }
  // The factor group (0x608F, 0x6091, 0x60A9): 0x6064 is reported in encoder increments through the
  // gear, 0x60FF is taken and 0x606C reported in the 0x60A9 unit, 0x2100 in 100 of them. Power-on
  // restores the drive's defaults (the EDS's; the shipped one has a vendor's: 4096 increments per
  // turn, no gear, rpm), which this replaces for the drive's life (a different drive); reset
  // communication leaves the factor group alone.
  void set_factor_defaults(const co::FactorGroup& f) noexcept;
  [[nodiscard]] const co::FactorGroup& factor_group() const noexcept { return factor_; }
  [[nodiscard]] const co::DriveUnits& units() const noexcept { return units_; }
  static constexpr co::FactorGroup kVendorFactor{
      4096, 1, 1, 1, co::si::velocity(0, co::si::kRevolution, co::si::kMinute)};

  // The PDO configuration as the master left it (index 0..3 = PDO 1..4).
  struct Pdo {
    std::uint32_t cob_id = 0;  // bit 31 set: not valid
    std::uint8_t type = 255;   // transmission type
    std::uint8_t count = 0;    // mapped objects
    std::array<std::uint32_t, 8> map{};
    std::uint8_t syncs = 0;    // SYNCs since the last transmission (types 1..240)
    std::array<std::uint8_t, 8> last{};  // last data sent (event-driven TPDOs)
    std::uint8_t last_len = 0;
    bool sent = false;
  };
  [[nodiscard]] const Pdo& rpdo(int i) const noexcept { return rpdo_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] const Pdo& tpdo(int i) const noexcept { return tpdo_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] std::int16_t quick_stop_option() const noexcept { return quick_stop_option_; }
  [[nodiscard]] std::int16_t abort_connection_option() const noexcept { return abort_connection_; }
  [[nodiscard]] std::uint8_t error_behaviour() const noexcept { return error_behaviour_; }
  [[nodiscard]] std::uint32_t cycle_us() const noexcept { return cycle_us_; }
  [[nodiscard]] std::uint8_t interpolation_value() const noexcept { return ip_value_; }
  [[nodiscard]] std::int8_t interpolation_index() const noexcept { return ip_index_; }

  // 0x2000: the joint's label (VISIBLE_STRING, up to 32 bytes, written by segmented download).
  [[nodiscard]] const char* label() const noexcept;

 private:
  void on_sync(std::uint64_t now_us, co::FrameSink& out) noexcept;
  // The modes it runs (0x6060): those of its 0x6502 among pv 3, ip 7, csp 8, csv 9.
  static constexpr std::int8_t kModePv = 3, kModeIp = 7, kModeCsp = 8, kModeCsv = 9;
  [[nodiscard]] bool mode_supported(std::int8_t m) const noexcept;
  void on_sdo(const co::Sdo& s, co::FrameSink& out) noexcept;
  void on_nmt(co::NmtCommand c, std::uint64_t now_us, co::FrameSink& out) noexcept;
  void apply_controlword() noexcept;
  void enter_fault(std::uint16_t code, std::uint64_t now_us, co::FrameSink& out) noexcept;
  void emcy(std::uint16_t code, co::FrameSink& out) noexcept;
  void heartbeat(co::FrameSink& out) noexcept;
  void reset_communication() noexcept;
  void sdo_pdo(const co::Sdo& s, bool write, co::FrameSink& out) noexcept;
  // Segmented transfers (and expedited ones of string objects); false: not such a frame.
  bool sdo_segmented(const co::Frame& f, co::FrameSink& out) noexcept;
  // Object value for PDOs: 0 when mappable (value, bits set), else the abort code.
  std::uint32_t read_object(std::uint32_t entry, std::uint32_t& value) const noexcept;
  bool write_object(std::uint32_t entry, std::uint32_t value) noexcept;
  std::uint32_t check_mapping(bool receive, std::uint32_t entry) const noexcept;
  void on_rpdo(Pdo& p, const co::Frame& f, co::FrameSink& out) noexcept;
  void send_tpdos(bool sync, co::FrameSink& out) noexcept;
  void enter_nmt(co::NmtState s, std::uint64_t now_us, co::FrameSink& out) noexcept;

  std::uint8_t node_ = 1;
  Axis* axis_;
  co::NmtState nmt_ = co::NmtState::kBootUp;
  hal::DriveState state_ = hal::DriveState::kNotReadyToSwitchOn;
  std::uint16_t controlword_ = 0;
  std::uint16_t prev_controlword_ = 0;
  std::int32_t target_ = 0;  // urad/s
  std::int8_t mode_ = 0;
  std::uint16_t producer_ms_ = 0;
  std::uint32_t consumer_ = 0;  // 0x1016:1
  std::uint64_t last_hb_sent_us_ = 0;
  std::uint64_t master_hb_us_ = 0;
  bool master_seen_ = false;
  bool master_lost_ = false;
  std::uint64_t last_sync_us_ = 0;
  std::uint32_t cycle_us_ = 4000;  // 0x1006: the axis advances this far per SYNC (CSV)
  std::uint16_t error_code_ = 0;
  bool speed_limited_ = false;
  DriveFault fault_ = DriveFault::kNone;
  std::int32_t frozen_position_ = 0;
  std::uint32_t bad_frames_ = 0;
  std::uint32_t syncs_ = 0;
  bool remote_ = true;
  struct Segmented {
    bool active = false;
    bool upload = false;
    std::uint16_t index = 0;
    std::uint8_t subindex = 0;
    std::array<std::uint8_t, 32> buf{};
    std::uint8_t size = 0;     // upload: bytes to send; download: bytes received
    std::uint8_t expect = 0;   // download: indicated size
    std::uint8_t pos = 0;      // upload: bytes sent
    bool toggle = false;
  };
  Segmented seg_{};
  std::array<Pdo, 4> rpdo_{};
  std::array<Pdo, 4> tpdo_{};
  bool length_emcy_sent_ = false;
  std::int16_t quick_stop_option_ = 2;
  std::int16_t abort_connection_ = 1;
  std::uint8_t error_behaviour_ = 0;
  std::uint8_t ip_value_ = 1;
  std::int8_t ip_index_ = -3;
  co::FactorGroup factor_ = kVendorFactor;
  co::FactorGroup fixed_factor_ = kVendorFactor;  // the values of the factor-group objects its EDS lacks
  std::uint32_t supported_modes_ = 0;    // 0x6502 as powered on
  int target_position_ = -1;             // od_ index of 0x607A (CSP); -1: not in the dictionary
  int ip_setpoint_ = -1;                 // od_ index of 0x60C1:01 (IP)
  co::DriveUnits units_{};
  void set_factor(const co::FactorGroup& f) noexcept;
  std::vector<OdEntry> od_;
  [[nodiscard]] OdEntry* od_find(std::uint16_t index, std::uint8_t sub) noexcept;
  [[nodiscard]] const OdEntry* od_find(std::uint16_t index, std::uint8_t sub) const noexcept;
  [[nodiscard]] std::uint32_t od_default(std::uint16_t index, std::uint8_t sub, std::uint32_t fallback) const noexcept;
  [[nodiscard]] co::FactorGroup factor_defaults() const noexcept;
  void load_pdo(Pdo& p, std::uint16_t comm, std::uint16_t mapping) const noexcept;
};

}  // namespace can::device
