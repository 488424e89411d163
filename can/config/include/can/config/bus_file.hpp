#pragma once
// The bus configuration file: YAML after ros2_canopen's bus.yml convention (options / master /
// defaults / nodes), read into a can::master::BusConfig before start-up (it allocates). Every
// drive's EDS (or DCF) is read and checked against the configuration the master will write
// (can/config/eds.hpp).
//
//   options:  {dcf_path: .}                    # EDS paths are relative to this (default: the file's folder)
//   master:   {node_id: 127, bitrate: 1000000, sync_period: 4000, heartbeat_producer: 50,
//              sensor_rate: 30, sensor_obstacles: 16}
//   defaults: {dcf: ivpf_cia402_drive.eds, heartbeat_producer: 100, heartbeat_consumer: 150, ...}
//   nodes:
//     joint_1: {node_id: 1}                    # joint_1..joint_6, each with the defaults' keys as overrides
//
// Per-drive keys: node_id, dcf, heartbeat_producer (ms, 0x1017), heartbeat_consumer (ms, 0x1016:1),
// heartbeat_timeout (ms, the master's watch), sdo_timeout (ms), vendor_id, product_code (0x1018,
// 0 = not checked), quick_stop_option (0x605A), abort_connection_option (0x6007),
// error_behaviour (0x1029:1); following_error (rad, the master's set-point supervision in CSP/IP);
// acceleration (rad/s^2, what the drive reaches: the CSP/IP set-point ramps within it; default
// the firmware's safety.joint_accel); mode: auto | csv | csp | ip | pv (auto: the first of those the
// drive has); velocity_feedback: 0x606C (default, TPDO2) | 0x2100 (the shipped EDS's 16-bit copy
// in TPDO1); units: configure | read (default configure) with the factor group
// encoder_increments / encoder_motor_revolutions (0x608F:1/2), gear_motor_revolutions /
// gear_shaft_revolutions (0x6091:1/2), si_unit_velocity (0x60A9, CiA 303-2 code, e.g. 0xFA100300 =
// 10^-6 rad/s): written when configure, compared with the drive's when read (only the keys given).
// Limits of the drive's joint, over the built-in J2N6S200 table (the firmware applies them and
// allows only a tightening, firmware/config.hpp): max_speed (rad/s, also in defaults),
// position_lower / position_upper (rad, per node, both or neither).
// bitrate is in bit/s, one of CiA 301's (10k, 20k, 50k, 125k, 250k, 500k, 800k, 1M; default 1M);
// ros2_canopen's baudrate (kbit/s) is accepted as its other spelling (both given: they must agree).
// ivpf-fw computes the worst cycle's load at it and compares it with the interface's (can/linux/netlink.hpp).
// sensor_rate (Hz, 0: the obstacle sensor is not on this bus) and sensor_obstacles (1..16, the most
// per list) are the sensor's traffic in that load (can/master/bus_load.hpp).
// sync_period is in us, other times in ms.
#include <array>
#include <string>

#include "can/config/drive_plan.hpp"
#include "can/master/bus_load.hpp"
#include "can/master/master.hpp"
#include "hal/joint_limits.hpp"
#include "hal/base/result.hpp"

namespace can::config {

// One joint's limits as the file gives them (unset: the built-in table's); the firmware's type.
using DriveLimits = hal::DriveLimits;

struct BusFile {
  master::BusConfig bus = master::default_bus_config();
  std::array<DriveLimits, hal::kJoints> limits{};
  std::uint32_t bitrate = master::kDefaultBitrate;  // bit/s
  master::SensorTraffic sensor{};
  std::array<std::string, hal::kJoints> eds{};  // resolved paths
  std::array<DrivePlan, hal::kJoints> plans{};  // each drive's plan from its EDS (bus.drives holds the accepted ones)
};

// The error names the file and the key. Unknown keys are errors; so is a drive whose plan from
// its EDS is refused (the first problem, within "FILE: nodes.joint_N").
hal::Result<> load_bus_file(const std::string& path, BusFile& out);
// The same, but a refused plan is no error: every drive's plan, notes and problems are in
// out.plans (ivpf-fw --check-bus).
hal::Result<> check_bus_file(const std::string& path, BusFile& out);
// The built-in configuration (master::default_bus_config, can/bus/default.yml's values) planned
// against the shipped EDS as compiled in; `collect` as check_bus_file, else the first problem.
hal::Result<> built_in_bus(BusFile& out, bool collect);

}  // namespace can::config
