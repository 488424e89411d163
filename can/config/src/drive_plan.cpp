// One drive's plan from its EDS/DCF (can/config/drive_plan.hpp): the choices, then the check.
#include "can/config/drive_plan.hpp"

#include <cstdio>

#include "eds_text.hpp"

namespace can::config {

using detail::at;
using detail::obj_name;
using detail::section_of;
using master::ObjectUse;
using master::OperatingMode;
using master::Optional;

namespace {

std::string hex32(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "0x%08llX", static_cast<unsigned long long>(v));
  return b;
}

bool writable(const EdsEntry& e) {
  return (e.access == co::Access::kRw || e.access == co::Access::kRww || e.access == co::Access::kRwr ||
          e.access == co::Access::kWo) &&
         (e.obj_flags & 1U) == 0;
}
bool readable(const EdsEntry& e) { return e.access != co::Access::kWo; }
// Written through a receive PDO (ObjFlags concern a configuration download, not PDOs).
bool receivable(const EdsEntry& e) {
  return e.access == co::Access::kRw || e.access == co::Access::kRww || e.access == co::Access::kRwr ||
         e.access == co::Access::kWo;
}

std::string field_of(const EdsEntry* e, std::uint16_t index, std::uint8_t sub) {
  return e != nullptr ? e->section : section_of(index, sub == 0 ? -1 : sub);
}

// Why the object cannot be mapped as `bits` for `what` ("" when it can).
std::string mappable(const EdsDictionary& d, std::uint16_t index, std::uint8_t sub, int bits, bool receive) {
  const EdsEntry* e = d.find(index, sub);
  if (e == nullptr) return obj_name(index, sub) + " absent";
  if (!e->pdo_mapping) return obj_name(index, sub) + " not mappable ([" + e->section + "] PDOMapping=0)";
  if (co::type_size(e->data_type) * 8 != bits) {
    return obj_name(index, sub) + " is " + std::to_string(co::type_size(e->data_type) * 8) + " bits, not " +
           std::to_string(bits);
  }
  if (receive && !receivable(*e)) return obj_name(index, sub) + " not writable";
  if (!receive && !readable(*e)) return obj_name(index, sub) + " not readable";
  return "";
}

// Why the drive cannot run `m` ("" when it can, as far as the file says).
std::string mode_refusal(const EdsDictionary& d, OperatingMode m, std::uint8_t node) {
  const EdsEntry* modes = d.find(co::obj::kSupportedModes, 0);
  if (modes != nullptr && modes->has_default) {
    const hal::Result<std::uint64_t> v = default_value(d, *modes, node);
    if (v && (v.value() & master::supported_mode_bit(m)) == 0) {
      return "0x6502 is " + hex32(v.value()) + ", without bit " +
             std::to_string(__builtin_ctz(master::supported_mode_bit(m)));
    }
  }
  const std::uint16_t target = master::mode_target(m);
  return mappable(d, target, target == 0x60C1 ? 1 : 0, 32, true);
}

struct OptionalObject {
  Optional which;
  std::uint16_t index;
  std::uint8_t sub;
  const char* name;
};
constexpr OptionalObject kOptional[] = {
    {Optional::kCyclePeriod, 0x1006, 0, "communication cycle period"},
    {Optional::kErrorBehaviour, 0x1029, 1, "communication error behaviour"},
    {Optional::kQuickStopOption, 0x605A, 0, "quick stop option"},
    {Optional::kAbortConnection, 0x6007, 0, "abort connection option"},
    {Optional::kConsumerHeartbeat, 0x1016, 1, "consumer heartbeat time"},
    {Optional::kEmcyCobId, 0x1014, 0, "COB-ID EMCY"},
    {Optional::kInterpolationPeriod, 0x60C2, 1, "interpolation period value"},
    {Optional::kInterpolationIndex, 0x60C2, 2, "interpolation period index"},
    {Optional::kFollowingWindow, 0x6065, 0, "following error window"},
    {Optional::kProductCode, 0x1018, 2, "product code"},
    {Optional::kSiUnitPosition, 0x60A8, 0, "SI unit position"},
};

// The value the plan gives (index, sub), when it has that step.
bool planned_value(const master::ConfigPlan& p, std::uint16_t index, std::uint8_t sub, std::uint32_t& v) {
  for (int i = 0; i < p.count; ++i) {
    const master::ConfigStep& st = p.steps[static_cast<std::size_t>(i)];
    if (st.index == index && st.subindex == sub) {
      v = st.value;
      return true;
    }
  }
  return false;
}

bool plan_writes(const master::ConfigPlan& p, std::uint16_t index, std::uint8_t sub) {
  for (int i = 0; i < p.count; ++i) {
    const master::ConfigStep& st = p.steps[static_cast<std::size_t>(i)];
    if (st.index == index && st.subindex == sub && st.kind == co::SdoKind::kDownloadRequest) return true;
  }
  return false;
}

void choose_mode(const EdsDictionary& d, const PlanRequest& req, DrivePlan& out) {
  std::string why;
  for (const OperatingMode m : req.modes) {
    const std::string no = mode_refusal(d, m, out.cfg.node);
    if (no.empty()) {
      out.cfg.mode = m;
      out.notes.push_back(std::string{"mode: "} + master::to_string(m));
      const EdsEntry* modes = d.find(co::obj::kSupportedModes, 0);
      if (modes != nullptr && !modes->has_default) {
        out.notes.push_back("0x6502 has no DefaultValue: its bit " +
                            std::to_string(__builtin_ctz(master::supported_mode_bit(m))) + " is checked at bring-up");
      }
      return;
    }
    out.notes.push_back(std::string{"not "} + master::to_string(m) + ": " + no);
    why += (why.empty() ? "" : "; ") + std::string{master::to_string(m)} + ": " + no;
  }
  const EdsEntry* modes = d.find(co::obj::kSupportedModes, 0);
  out.problems.push_back(at(d, field_of(modes, co::obj::kSupportedModes, 0), modes != nullptr ? "DefaultValue" : "",
                            "no mode the master drives (" + why + ")"));
}

void choose_feedback(const EdsDictionary& d, const PlanRequest& req, DrivePlan& out) {
  master::DriveConfig& c = out.cfg;
  c.velocity_feedback = req.velocity_feedback;
  if (req.velocity_feedback == master::VelocityFeedback::kVelocity16) {
    out.notes.push_back("velocity feedback: 0x2100 (16 bits) in TPDO1, as the configuration asks (velocity_feedback)");
    return;  // the plan's check names what is missing
  }
  out.notes.push_back("velocity feedback: 0x606C (32 bits) in TPDO2");
  if (c.tpdos < 2) {
    out.problems.push_back(at(d, "1801", "", "no such section: the master needs a second transmit PDO for 0x606C (the velocity feedback)"));
  }
  const std::string no = mappable(d, co::obj::kErrorCode, 0, 16, false);
  c.error_code_feedback = no.empty();
  out.notes.push_back(no.empty() ? std::string{"error code 0x603F in TPDO2"}
                                 : "TPDO2 without the error code: " + no);
}

void choose_optional(const EdsDictionary& d, DrivePlan& out) {
  master::DriveConfig& c = out.cfg;
  // The values the master wants: the plan with every optional object written.
  master::DriveConfig all = c;
  for (ObjectUse& u : all.optional) u = ObjectUse::kWrite;
  all.optional[static_cast<std::size_t>(Optional::kFollowingWindow)] =
      c.mode == OperatingMode::kCyclicSyncPosition ? ObjectUse::kWrite : ObjectUse::kSkip;
  const master::ConfigPlan wanted = master::make_config_plan(all);
  for (const OptionalObject& o : kOptional) {
    ObjectUse& use = c.optional[static_cast<std::size_t>(o.which)];
    const bool interpolation = o.which == Optional::kInterpolationPeriod || o.which == Optional::kInterpolationIndex;
    if ((o.which == Optional::kFollowingWindow && c.mode != OperatingMode::kCyclicSyncPosition) ||
        (interpolation && c.mode == OperatingMode::kProfileVelocity)) {
      use = ObjectUse::kSkip;
      continue;
    }
    const EdsEntry* e = d.find(o.index, o.sub);
    const std::string what = obj_name(o.index, o.sub) + " (" + o.name + ")";
    if (e == nullptr) {
      use = ObjectUse::kSkip;
      if (o.which == Optional::kProductCode && c.product_code != 0) {
        out.problems.push_back(at(d, section_of(o.index, o.sub), "", "no such section: the bus file's product_code is checked in " + what));
      } else {
        out.notes.push_back(what + " absent: skipped");
      }
      continue;
    }
    std::uint32_t want = 0;
    if (o.which == Optional::kEmcyCobId) {
      want = co::kEmcyBase + c.node;
    } else if (o.which == Optional::kSiUnitPosition) {
      want = master::kSiUnitPositionIncrements;
    } else if (!planned_value(wanted, o.index, o.sub, want)) {
      continue;
    }
    const bool check_only =
        o.which == Optional::kEmcyCobId || o.which == Optional::kProductCode || o.which == Optional::kSiUnitPosition;
    if (!check_only && writable(*e)) {
      use = ObjectUse::kWrite;
      continue;
    }
    if (!readable(*e)) {
      use = ObjectUse::kSkip;
      out.notes.push_back(what + " neither writable nor readable: skipped");
      continue;
    }
    use = ObjectUse::kCheck;
    if (o.which == Optional::kProductCode) continue;
    if (e->has_default) {
      const hal::Result<std::uint64_t> v = configured_value(d, *e, c.node);
      const int size = co::type_size(e->data_type);
      const std::uint64_t mask = size >= 8 ? ~0ULL : (1ULL << (size * 8)) - 1ULL;
      if (!v) {
        out.problems.push_back(v.error());
      } else if ((v.value() & mask) != (want & mask)) {
        out.problems.push_back(at(d, e->section, e->value_key,
                                  std::string{co::to_string(e->access)} + " " + what + " holds " + hex32(v.value()) +
                                      ", the master needs " + hex32(want)));
        continue;
      }
    }
    out.notes.push_back(what + " " + co::to_string(e->access) + ": checked (must read " + hex32(want) + ")");
  }
}

void choose_units(const EdsDictionary& d, DrivePlan& out) {
  master::DriveConfig& c = out.cfg;
  const struct {
    std::uint16_t index;
    std::uint8_t sub;
    const char* key;
  } f[master::kFactorObjects] = {{0x608F, 1, "encoder_increments"},
                                 {0x608F, 2, "encoder_motor_revolutions"},
                                 {0x6091, 1, "gear_motor_revolutions"},
                                 {0x6091, 2, "gear_shaft_revolutions"},
                                 {0x60A9, 0, "si_unit_velocity"}};
  std::uint32_t* const values[master::kFactorObjects] = {&c.factor.encoder_increments, &c.factor.encoder_revolutions,
                                                         &c.factor.gear_motor_revolutions, &c.factor.gear_shaft_revolutions,
                                                         &c.factor.si_unit_velocity};
  co::FactorGroup offline = c.factor;  // what the drive will have, as far as the file says
  std::uint32_t* const offline_values[master::kFactorObjects] = {&offline.encoder_increments, &offline.encoder_revolutions,
                                                                 &offline.gear_motor_revolutions, &offline.gear_shaft_revolutions,
                                                                 &offline.si_unit_velocity};
  for (int i = 0; i < master::kFactorObjects; ++i) {
    ObjectUse& use = c.factor_use[static_cast<std::size_t>(i)];
    const EdsEntry* e = d.find(f[i].index, f[i].sub);
    const std::string what = obj_name(f[i].index, f[i].sub);
    if (e == nullptr) {
      use = ObjectUse::kSkip;
      out.notes.push_back(what + " absent: the bus file's " + f[i].key + " " + hex32(*values[i]) + " is the drive's");
      continue;
    }
    const bool reads = !writable(*e) || c.units == master::UnitsPolicy::kRead;
    use = writable(*e) ? ObjectUse::kWrite : ObjectUse::kCheck;
    if (reads) {
      if (!readable(*e)) {
        out.problems.push_back(at(d, e->section, "AccessType", "is wo: the master reads " + what + " (the units)"));
        continue;
      }
      // A read-only object holds its DefaultValue; a writable one may have been set otherwise.
      const bool expected = (c.factor_expected & (1U << i)) != 0;
      if (!writable(*e) && !expected && e->has_default) {
        if (const hal::Result<std::uint64_t> v = configured_value(d, *e, c.node); v) {
          *offline_values[i] = static_cast<std::uint32_t>(v.value());
        }
      }
      out.notes.push_back(what + " read (" + co::to_string(e->access) + ")");
    } else {
      out.notes.push_back(what + " written: " + hex32(*values[i]));
    }
  }
  co::DriveUnits u;
  std::uint16_t bad = 0;
  const char* why = nullptr;
  if (!master::check_units(offline, c.velocity_feedback, u, bad, why)) {
    char obj[16];
    std::snprintf(obj, sizeof obj, "0x%04X", bad);
    out.problems.push_back(at(d, section_of(bad, -1), "", std::string{"units: ("} + obj + ") " + why));
  }
}

void dcf_values(const EdsDictionary& d, DrivePlan& out) {
  master::DriveConfig& c = out.cfg;
  const master::ConfigPlan p = master::make_config_plan(c);
  for (const EdsEntry& e : d.entries) {
    if (!e.has_parameter) continue;
    const std::string what = obj_name(e.index, e.subindex) + " ParameterValue " + e.parameter_value;
    const bool pdo = e.index >= 0x1400 && e.index < 0x1C00;
    if (pdo || plan_writes(p, e.index, e.subindex) || e.index == co::obj::kModesOfOperation) {
      out.notes.push_back(what + ": superseded by the master's own configuration");
      continue;
    }
    const int size = co::type_size(e.data_type);
    if (!writable(e) || size == 0 || size > 4) {
      out.notes.push_back(what + ": not written (" + (size == 0 || size > 4 ? "not an expedited number" : "not writable") + ")");
      continue;
    }
    const hal::Result<std::uint64_t> v = configured_value(d, e, c.node);
    if (!v) {
      out.problems.push_back(v.error());
      continue;
    }
    if (c.parameter_count >= master::kMaxParameterWrites) {
      out.problems.push_back(at(d, e.section, "ParameterValue", "more than 16 configured values for the master to write"));
      return;
    }
    c.parameters[static_cast<std::size_t>(c.parameter_count++)] = {e.index, e.subindex, static_cast<std::uint8_t>(size),
                                                                   static_cast<std::uint32_t>(v.value())};
    out.notes.push_back(what + ": written");
  }
}

void check_device(const EdsDictionary& d, const PlanRequest& req, DrivePlan& out) {
  const master::DriveConfig& c = out.cfg;
  if (d.node_id != 0 && d.node_id != c.node) {
    out.problems.push_back(at(d, "DeviceComissioning", "NodeID",
                              std::to_string(d.node_id) + ": the bus file gives node " + std::to_string(c.node)));
  }
  if (req.bitrate != 0 && d.bitrate != 0 && d.bitrate != req.bitrate) {
    out.problems.push_back(at(d, "DeviceComissioning", "Baudrate",
                              std::to_string(d.bitrate / 1000) + " kbit/s: the bus runs at " + std::to_string(req.bitrate) + " bit/s"));
  }
  if (req.bitrate != 0 && !d.supports_bitrate(req.bitrate)) {
    out.problems.push_back(at(d, "DeviceInfo", "BaudRate_" + std::to_string(req.bitrate / 1000),
                              "not 1: the drive does not declare the bus's " + std::to_string(req.bitrate) + " bit/s"));
  }
  if (c.vendor_id != 0 && d.has_vendor && d.vendor != c.vendor_id) {
    out.problems.push_back(at(d, "DeviceInfo", "VendorNumber", hex32(d.vendor) + ": the bus file's vendor_id is " + hex32(c.vendor_id)));
  }
  if (c.product_code != 0 && d.has_product && d.product != c.product_code) {
    out.problems.push_back(at(d, "DeviceInfo", "ProductNumber", hex32(d.product) + ": the bus file's product_code is " + hex32(c.product_code)));
  }
}

int count_pdos(const EdsDictionary& d, std::uint16_t comm) {
  int n = 0;
  while (n < 4 && d.has(static_cast<std::uint16_t>(comm + n))) ++n;
  return n;
}

}  // namespace

DrivePlan plan_drive(const EdsDictionary& eds, const master::DriveConfig& wanted, const PlanRequest& req) {
  DrivePlan out;
  out.cfg = wanted;
  out.cfg.parameter_count = 0;
  out.cfg.rpdos = static_cast<std::uint8_t>(count_pdos(eds, co::obj::kRpdoComm));
  out.cfg.tpdos = static_cast<std::uint8_t>(count_pdos(eds, co::obj::kTpdoComm));
  if (eds.dcf) out.notes.push_back("a DCF: its configured values (ParameterValue) are honoured");
  check_device(eds, req, out);
  choose_mode(eds, req, out);
  choose_feedback(eds, req, out);
  choose_optional(eds, out);
  choose_units(eds, out);
  dcf_values(eds, out);
  out.notes.push_back("PDOs: " + std::to_string(out.cfg.rpdos) + " receive, " + std::to_string(out.cfg.tpdos) +
                      " transmit (the unused ones disabled)");
  out.plan = master::make_config_plan(out.cfg);
  if (!out.plan.ok) {
    std::uint8_t v = 0;
    std::int8_t e = 0;
    const bool ip = out.cfg.optional[static_cast<std::size_t>(Optional::kInterpolationPeriod)] != ObjectUse::kSkip;
    out.problems.push_back(hal::Error{
        eds.file, "",
        ip && !master::interpolation_period(out.cfg.cycle_us, v, e)
            ? "no 0x60C2 interpolation period (u8 mantissa x 10^index s) for the SYNC period of " +
                  std::to_string(out.cfg.cycle_us) + " us (master.sync_period)"
            : std::string{"the configuration does not fit the master's plan (units, PDOs or more than 80 steps)"}});
  }
  check_plan_all(eds, out.plan, out.problems);
  return out;
}

std::string describe(const master::ConfigStep& st) {
  char b[96];
  if (st.kind == co::SdoKind::kDownloadRequest) {
    std::snprintf(b, sizeof b, "write %s = 0x%0*X (%u byte%s)", obj_name(st.index, st.subindex).c_str(), st.size * 2,
                  st.value, st.size, st.size == 1 ? "" : "s");
    return b;
  }
  const char* check = "";
  switch (st.check) {
    case master::StepCheck::kNone: check = ""; break;
    case master::StepCheck::kEqual: check = ", must equal"; break;
    case master::StepCheck::kLow16: check = ", low 16 bits must equal"; break;
    case master::StepCheck::kAllBits: check = ", must have the bits"; break;
  }
  if (st.check == master::StepCheck::kNone) {
    std::snprintf(b, sizeof b, "read %s%s", obj_name(st.index, st.subindex).c_str(), st.capture != 0 ? " (units)" : "");
  } else {
    std::snprintf(b, sizeof b, "read %s%s 0x%08X", obj_name(st.index, st.subindex).c_str(), check, st.value);
  }
  return b;
}

}  // namespace can::config
