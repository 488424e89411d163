#include "can/config/bus_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <set>

#include "can/config/eds.hpp"
#include "hal/config/reader.hpp"

namespace can::config {

namespace {

std::string folder_of(const std::string& p) {
  const auto slash = p.find_last_of('/');
  return slash == std::string::npos ? std::string{"."} : p.substr(0, slash);
}

struct Reader {
  const std::string& file;
  hal::Error& error;

  bool fail(const std::string& key, const std::string& what) {
    error = hal::Error{file, key, what};
    return false;
  }
  // The typed reads are hal::config's (errors with the node's line).
  template <typename T>
  bool get(const YAML::Node& n, const std::string& key, T lo, T hi, T& out) {
    hal::Result<long long> v = hal::config::Reader(file).integer_in(n, key, static_cast<long long>(lo),
                                                                    static_cast<long long>(hi));
    if (!v.ok()) {
      error = v.error();
      return false;
    }
    out = static_cast<T>(v.value());
    return true;
  }
  bool number(const YAML::Node& n, const std::string& key, double lo, double hi, const char* unit, double& out) {
    hal::Result<double> v = hal::config::Reader(file).number_in(n, key, lo, hi, unit);
    if (!v.ok()) {
      error = v.error();
      return false;
    }
    out = v.value();
    return true;
  }
  // Applies one drive key (from defaults or a node) to d; `dcf` gets the EDS name.
  bool drive_key(const std::string& prefix, const std::string& k, const YAML::Node& v, master::DriveConfig& d,
                 PlanRequest& req, std::string& dcf, DriveLimits& lim, bool& lower_given, bool& upper_given) {
    const std::string key = prefix + "." + k;
    std::uint32_t ms = 0;
    if (k == "velocity_feedback") {
      std::uint32_t obj = 0;
      if (!get<std::uint32_t>(v, key, 0, 0xFFFF, obj)) return false;
      if (obj == co::obj::kVelocityActual) req.velocity_feedback = master::VelocityFeedback::kVelocityActual;
      else if (obj == co::obj::kVelocityActual16) req.velocity_feedback = master::VelocityFeedback::kVelocity16;
      else return fail(key, "not 0x606C (velocity actual, standard) or 0x2100 (the project's 16-bit copy)");
      return true;
    }
    if (k == "mode") {
      std::string m;
      try {
        m = v.as<std::string>();
      } catch (const YAML::Exception&) {
        return fail(key, "not a string");
      }
      using M = master::OperatingMode;
      if (m == "auto") req.modes = PlanRequest{}.modes;
      else if (m == "csv") req.modes = {M::kCyclicSyncVelocity};
      else if (m == "csp") req.modes = {M::kCyclicSyncPosition};
      else if (m == "ip") req.modes = {M::kInterpolatedPosition};
      else if (m == "pv") req.modes = {M::kProfileVelocity};
      else return fail(key, "'" + m + "': auto (csv, csp, ip, pv, the first the drive has), csv, csp, ip or pv");
      return true;
    }
    if (k == "max_speed") {
      if (!number(v, key, 1e-3, 10.0, "rad/s", lim.max_speed)) return false;
      lim.has_max_speed = true;
      return true;
    }
    if (k == "position_lower" || k == "position_upper") {
      if (prefix == "defaults") return fail(key, "a position limit is per joint (nodes.joint_N)");
      const bool lower = k == "position_lower";
      constexpr double kTurn = 2.0 * 3.14159265358979323846;
      if (!number(v, key, -kTurn, kTurn, "rad", lower ? lim.lower : lim.upper)) return false;
      (lower ? lower_given : upper_given) = true;
      return true;
    }
    if (k == "node_id") return get<std::uint8_t>(v, key, 1, 127, d.node);
    if (k == "dcf") {
      dcf = v.as<std::string>();
      return true;
    }
    if (k == "heartbeat_producer") return get<std::uint16_t>(v, key, 0, 65535, d.producer_heartbeat_ms);
    if (k == "heartbeat_consumer") return get<std::uint16_t>(v, key, 0, 65535, d.consumer_heartbeat_ms);
    if (k == "heartbeat_timeout") {
      if (!get<std::uint32_t>(v, key, 1, 60000, ms)) return false;
      d.heartbeat_timeout_us = ms * 1000U;
      return true;
    }
    if (k == "sdo_timeout") {
      if (!get<std::uint32_t>(v, key, 1, 10000, ms)) return false;
      d.sdo_timeout_us = ms * 1000U;
      return true;
    }
    // CSP/IP: the master's supervision of set-point against 0x6064 (and 0x6065 where writable).
    if (k == "following_error") return number(v, key, 1e-3, 1.0, "rad", d.following_error_rad);
    if (k == "acceleration") return number(v, key, 0.01, 1000.0, "rad/s^2", d.setpoint_accel_rad_s2);
    if (k == "vendor_id") return get<std::uint32_t>(v, key, 0, 0xFFFFFFFFU, d.vendor_id);
    if (k == "product_code") return get<std::uint32_t>(v, key, 0, 0xFFFFFFFFU, d.product_code);
    if (k == "quick_stop_option") return get<std::int16_t>(v, key, -32768, 32767, d.quick_stop_option);
    if (k == "abort_connection_option") return get<std::int16_t>(v, key, -32768, 32767, d.abort_connection_option);
    if (k == "error_behaviour") return get<std::uint8_t>(v, key, 0, 2, d.error_behaviour);
    if (k == "units") {
      std::string u;
      try {
        u = v.as<std::string>();
      } catch (const YAML::Exception&) {
        return fail(key, "not a string");
      }
      if (u == "configure") d.units = master::UnitsPolicy::kConfigure;
      else if (u == "read") d.units = master::UnitsPolicy::kRead;
      else return fail(key, "'" + u + "': configure (write the factor group) or read (convert with the drive's)");
      return true;
    }
    // The factor group: the values written (units: configure) or expected (units: read).
    const char* const factor_keys[master::kFactorObjects] = {"encoder_increments", "encoder_motor_revolutions",
                                                      "gear_motor_revolutions", "gear_shaft_revolutions",
                                                      "si_unit_velocity"};
    std::uint32_t* const factor_values[master::kFactorObjects] = {
        &d.factor.encoder_increments, &d.factor.encoder_revolutions, &d.factor.gear_motor_revolutions,
        &d.factor.gear_shaft_revolutions, &d.factor.si_unit_velocity};
    for (int i = 0; i < master::kFactorObjects; ++i) {
      if (k != factor_keys[i]) continue;
      const std::uint32_t lo = i == master::kFactorObjects - 1 ? 0U : 1U;
      if (!get<std::uint32_t>(v, key, lo, 0xFFFFFFFFU, *factor_values[i])) return false;
      d.factor_expected = static_cast<std::uint8_t>(d.factor_expected | (1U << i));
      return true;
    }
    return fail(key, "unknown key");
  }
};

bool read_bus_file(const std::string& path, BusFile& out, hal::Error& error, bool collect) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    error = hal::Error{path, "", e.what()};
    return false;
  }
  Reader r{path, error};
  out = BusFile{};
  master::BusConfig& bus = out.bus;
  std::string dcf_path = folder_of(path);
  master::DriveConfig defaults = bus.drives[0];
  PlanRequest default_request;  // the standard feedback unless the file asks for 0x2100
  DriveLimits default_limits;
  std::string default_dcf;
  const char* bitrate_key = nullptr;  // the first of master.bitrate / master.baudrate given
  if (!root.IsMap()) return r.fail("(top)", "not a mapping");
  for (const auto& top : root) {
    const std::string section = top.first.as<std::string>();
    const YAML::Node& n = top.second;
    if (section != "options" && section != "master" && section != "defaults" && section != "nodes") {
      return r.fail(section, "unknown section (options, master, defaults, nodes)");
    }
    if (!n.IsMap()) return r.fail(section, "not a mapping");
    if (section == "options") {
      for (const auto& kv : n) {
        const std::string k = kv.first.as<std::string>();
        if (k != "dcf_path") return r.fail("options." + k, "unknown key");
        const std::string p = kv.second.as<std::string>();
        dcf_path = !p.empty() && p[0] == '/' ? p : folder_of(path) + "/" + p;
      }
    } else if (section == "master") {
      for (const auto& kv : n) {
        const std::string k = kv.first.as<std::string>();
        const std::string key = "master." + k;
        bool ok = true;
        if (k == "node_id") ok = r.get<std::uint8_t>(kv.second, key, 1, 127, bus.master_node);
        else if (k == "bitrate" || k == "baudrate") {
          // bit/s, or ros2_canopen's kbit/s
          const std::uint32_t scale = k == "bitrate" ? 1U : 1000U;
          std::uint32_t v = 0;
          ok = r.get<std::uint32_t>(kv.second, key, 1, 1000000U / scale, v);
          if (ok && !master::is_standard_bitrate(v * scale)) {
            ok = r.fail(key, std::to_string(v) + (scale == 1U ? " bit/s" : " kbit/s") +
                                 ": not a CiA 301 bit rate (10000, 20000, 50000, 125000, 250000, 500000, 800000, "
                                 "1000000 bit/s)");
          }
          if (ok && bitrate_key != nullptr && v * scale != out.bitrate) {
            ok = r.fail(key, std::to_string(v * scale) + " bit/s disagrees with master." + bitrate_key + " (" +
                                 std::to_string(out.bitrate) + " bit/s)");
          }
          if (ok) {
            out.bitrate = v * scale;
            bitrate_key = k == "bitrate" ? "bitrate" : "baudrate";
          }
        } else if (k == "sensor_rate") {
          ok = r.number(kv.second, key, 0.0, 1000.0, "Hz", out.sensor.rate_hz);
        } else if (k == "sensor_obstacles") {
          ok = r.get<int>(kv.second, key, 1, hal::kMaxObstacles, out.sensor.obstacles);
        }
        else if (k == "sync_period") ok = r.get<std::uint32_t>(kv.second, key, 250, 100000, bus.cycle_us);
        else if (k == "heartbeat_producer") ok = r.get<std::uint16_t>(kv.second, key, 1, 65535, bus.master_heartbeat_ms);
        else return r.fail(key, "unknown key");
        if (!ok) return false;
      }
    } else if (section == "defaults") {
      for (const auto& kv : n) {
        if (kv.first.as<std::string>() == "node_id") return r.fail("defaults.node_id", "a node id is per node");
        bool lo = false, hi = false;
        if (!r.drive_key("defaults", kv.first.as<std::string>(), kv.second, defaults, default_request, default_dcf,
                         default_limits, lo, hi)) {
          return false;
        }
      }
    }
  }
  // Nodes after the defaults, whatever the order in the file.
  const YAML::Node nodes = root["nodes"];
  if (!nodes || !nodes.IsMap()) return r.fail("nodes", "missing: one entry per joint, joint_1..joint_6");
  std::array<bool, hal::kJoints> seen{};
  std::array<PlanRequest, hal::kJoints> requests{};
  std::set<int> ids;
  for (const auto& kv : nodes) {
    const std::string name = kv.first.as<std::string>();
    int j = -1;
    if (name.size() == 7 && name.compare(0, 6, "joint_") == 0 && name[6] >= '1' && name[6] <= '6') j = name[6] - '1';
    if (j < 0) return r.fail("nodes." + name, "not a joint name (joint_1..joint_6)");
    if (!kv.second.IsMap()) return r.fail("nodes." + name, "not a mapping");
    master::DriveConfig d = defaults;
    PlanRequest req = default_request;
    DriveLimits lim = default_limits;
    std::string dcf = default_dcf;
    bool has_id = false;
    bool lower_given = false, upper_given = false;
    for (const auto& item : kv.second) {
      const std::string k = item.first.as<std::string>();
      has_id = has_id || k == "node_id";
      if (!r.drive_key("nodes." + name, k, item.second, d, req, dcf, lim, lower_given, upper_given)) return false;
    }
    if (lower_given != upper_given) {
      return r.fail("nodes." + name + (lower_given ? ".position_upper" : ".position_lower"),
                    std::string{"missing ("} + (lower_given ? "position_lower" : "position_upper") +
                        " given: a joint's position limits come in pairs)");
    }
    if (lower_given) {
      if (!(lim.lower < lim.upper)) {
        char b[96];
        std::snprintf(b, sizeof b, "%g rad is not above position_lower %g rad", lim.upper, lim.lower);
        return r.fail("nodes." + name + ".position_upper", b);
      }
      lim.has_position = true;
    }
    out.limits[static_cast<std::size_t>(j)] = lim;
    if (!has_id) return r.fail("nodes." + name + ".node_id", "missing");
    if (!ids.insert(d.node).second) return r.fail("nodes." + name + ".node_id", "used twice: " + std::to_string(d.node));
    if (d.node == bus.master_node) return r.fail("nodes." + name + ".node_id", "is the master's");
    if (dcf.empty()) return r.fail("nodes." + name + ".dcf", "missing (and no defaults.dcf)");
    if (d.units == master::UnitsPolicy::kConfigure) {
      co::DriveUnits u;
      std::uint16_t bad = 0;
      const char* why = nullptr;
      if (!master::check_units(d.factor, req.velocity_feedback, u, bad, why)) {
        const char* keys = bad == co::obj::kSiUnitVelocity ? "si_unit_velocity"
                           : bad == co::obj::kGearRatio    ? "gear_motor_revolutions/gear_shaft_revolutions"
                                                               : "encoder_increments/encoder_motor_revolutions";
        char obj[16];
        std::snprintf(obj, sizeof obj, "0x%04X", bad);
        return r.fail("nodes." + name + "." + keys, std::string{"("} + obj + ") " + why);
      }
    }
    d.master_node = bus.master_node;
    d.cycle_us = bus.cycle_us;
    bus.drives[static_cast<std::size_t>(j)] = d;
    req.bitrate = out.bitrate;
    requests[static_cast<std::size_t>(j)] = req;
    std::string file = dcf;
    if (dcf[0] != '/') {
      file = dcf_path;
      file += '/';
      file += dcf;
    }
    out.eds[static_cast<std::size_t>(j)] = file;
    seen[static_cast<std::size_t>(j)] = true;
  }
  for (int j = 0; j < hal::kJoints; ++j) {
    if (!seen[static_cast<std::size_t>(j)]) return r.fail("nodes.joint_" + std::to_string(j + 1), "missing");
  }
  // Every drive's plan from its EDS/DCF (can/config/drive_plan.hpp): the master follows it.
  for (int j = 0; j < hal::kJoints; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    config::EdsDictionary dict;
    if (const hal::Result<> loaded = config::load_eds(out.eds[jj], dict); !loaded) {
      error = loaded.error();  // names the EDS file itself
      return false;
    }
    out.plans[jj] = plan_drive(dict, bus.drives[jj], requests[jj]);
    const DrivePlan& plan = out.plans[jj];
    if (!plan.accepted() && !collect) {
      error = plan.problems.front().within(path + ": nodes.joint_" + std::to_string(j + 1));
      return false;
    }
    if (plan.accepted()) bus.drives[jj] = plan.cfg;
  }
  return true;
}

}  // namespace

hal::Result<> load_bus_file(const std::string& path, BusFile& out) {
  hal::Error error;
  if (!read_bus_file(path, out, error, false)) return error;
  return {};
}

hal::Result<> built_in_bus(BusFile& out, bool collect) {
  out = BusFile{};
  config::EdsDictionary dict;
  if (hal::Result<> r = config::load_eds_text(kShippedEdsName, shipped_eds_text(), dict); !r) return r;
  for (int j = 0; j < hal::kJoints; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    out.eds[jj] = kShippedEdsName;
    PlanRequest req;
    req.velocity_feedback = out.bus.drives[jj].velocity_feedback;
    req.bitrate = out.bitrate;
    out.plans[jj] = plan_drive(dict, out.bus.drives[jj], req);
    const DrivePlan& plan = out.plans[jj];
    if (!plan.accepted() && !collect) {
      return plan.problems.front().within("built-in bus configuration: joint_" + std::to_string(j + 1));
    }
    if (plan.accepted()) out.bus.drives[jj] = plan.cfg;
  }
  return {};
}

hal::Result<> check_bus_file(const std::string& path, BusFile& out) {
  hal::Error error;
  if (!read_bus_file(path, out, error, true)) return error;
  return {};
}

}  // namespace can::config
