// ivpf-fw --check-bus: each drive's plan from its EDS/DCF, printed whole, with every problem
// (docs/can.md, "The plan from the EDS"). Nothing is opened or sent.
#include <cstdio>

#ifdef IVPF_HAVE_BUS_FILE
#include "can/config/bus_file.hpp"
#endif
#include "app.hpp"

namespace firmware::app {

int check_bus(const Options& o) {
#ifdef IVPF_HAVE_BUS_FILE
  can::config::BusFile bus;
  const std::string name = o.bus_path.empty() ? std::string{"built-in bus configuration"} : o.bus_path;
  const hal::Result<> r = o.bus_path.empty() ? can::config::built_in_bus(bus, true) : can::config::check_bus_file(o.bus_path, bus);
  if (!r) return fail(kExitUsage, r.error());
  int refused = 0;
  std::printf("%s: %u bit/s, SYNC every %u us, master node 0x%02X\n", name.c_str(), bus.bitrate, bus.bus.cycle_us,
              bus.bus.master_node);
  for (int j = 0; j < hal::kJoints; ++j) {
    const can::config::DrivePlan& p = bus.plans[static_cast<std::size_t>(j)];
    const bool ok = p.accepted();
    refused += ok ? 0 : 1;
    std::printf("\njoint_%d: node %u, %s: %s, %s, units %s, %d SDO steps\n", j + 1, p.cfg.node,
                bus.eds[static_cast<std::size_t>(j)].c_str(), ok ? "accepted" : "REFUSED", can::master::to_string(p.cfg.mode),
                can::master::to_string(p.cfg.units), p.plan.count);
    for (const std::string& n : p.notes) std::printf("  note: %s\n", n.c_str());
    std::printf("  plan: reset communication, wait for boot-up\n");
    for (int i = 0; i < p.plan.count; ++i) {
      std::printf("  %2d %s\n", i + 1, can::config::describe(p.plan.steps[static_cast<std::size_t>(i)]).c_str());
    }
    std::printf("  plan: NMT start, wait for 'operational', then the CiA 402 enable ladder\n");
    for (const hal::Error& e : p.problems) std::printf("  problem: %s\n", e.message().c_str());
  }
  std::printf("\n%d of %d drives accepted\n", hal::kJoints - refused, hal::kJoints);
  return refused == 0 ? kExitOk : kExitUsage;
#else
  (void)o;
  return fail(kExitUsage, {"--check-bus", "", "built without the bus file reader (yaml-cpp and inih)"});
#endif
}

}  // namespace firmware::app
