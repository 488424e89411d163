// `ivpf-fw --check-bus` as a user runs it (the built binary, IVPF_FW_BIN): the whole plan of every
// drive (header, mode, units, every SDO step in order as can::config plans it, the notes), every
// problem of every refused drive (not only the first), the count, and the exit code (0: all
// accepted, 2: not; a broken bus file: 2 with the error). Buses: the built-in one; one of the
// real drives' files (../shared/eds, where present) beside refused drives, one with two problems.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "can/config/bus_file.hpp"

#include <CppUTest/TestHarness.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace {

struct Run {
  int exit_code = -1;
  std::vector<std::string> lines;  // stdout
  std::string err;                 // stderr
};

// One directory for the run (a plain array: CppUTest counts a static string as a leak).
std::string temp_dir() {
  static char dir[32] = "";
  if (dir[0] == '\0') {
    char tmpl[] = "/tmp/ivpf-check-bus-XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    std::snprintf(dir, sizeof dir, "%s", d != nullptr ? d : "/tmp");
  }
  return dir;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void write(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

// ivpf-fw with `args` (shell words), its output captured.
Run run_fw(const std::string& args) {
  const std::string out = temp_dir() + "/out.txt";
  const std::string err = temp_dir() + "/err.txt";
  const std::string cmd = std::string{IVPF_FW_BIN} + " " + args + " </dev/null >'" + out + "' 2>'" + err + "'";
  // NOLINTNEXTLINE(concurrency-mt-unsafe, cert-env33-c): the test runs the program as a user would
  const int st = std::system(cmd.c_str());
  Run r;
  r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::istringstream s(slurp(out));
  for (std::string l; std::getline(s, l);) r.lines.push_back(l);
  r.err = slurp(err);
  return r;
}

Run check_bus(const std::string& bus_path) {
  return run_fw(bus_path.empty() ? std::string{"--check-bus"} : "--check-bus --bus '" + bus_path + "'");
}

// The index of the first line equal to `want` at or after `from`, or -1.
int find_line(const Run& r, const std::string& want, int from = 0) {
  for (int i = from; i < static_cast<int>(r.lines.size()); ++i) {
    if (r.lines[static_cast<std::size_t>(i)] == want) return i;
  }
  return -1;
}

std::string dump(const Run& r) {
  std::string s = "exit " + std::to_string(r.exit_code) + "\n";
  for (const std::string& l : r.lines) s += l + "\n";
  return s + r.err;
}

// Drive j's block, as the plan says it must be printed: the headline, every note, the plan's
// steps numbered in order between the bring-up lines, every problem; consecutive lines.
void check_block(const Run& r, const can::config::BusFile& bus, int j) {
  const can::config::DrivePlan& p = bus.plans[static_cast<std::size_t>(j)];
  char head[512];
  std::snprintf(head, sizeof head, "joint_%d: node %u, %s: %s, %s, units %s, %d SDO steps", j + 1, p.cfg.node,
                bus.eds[static_cast<std::size_t>(j)].c_str(), p.accepted() ? "accepted" : "REFUSED",
                can::master::to_string(p.cfg.mode), can::master::to_string(p.cfg.units), p.plan.count);
  int at = find_line(r, head);
  CHECK_TEXT(at >= 0, (std::string{"no line '"} + head + "' in\n" + dump(r)).c_str());
  std::vector<std::string> want;
  for (const std::string& n : p.notes) want.push_back("  note: " + n);
  want.emplace_back("  plan: reset communication, wait for boot-up");
  for (int i = 0; i < p.plan.count; ++i) {
    char b[16];
    std::snprintf(b, sizeof b, "  %2d ", i + 1);
    want.push_back(b + can::config::describe(p.plan.steps[static_cast<std::size_t>(i)]));
  }
  want.emplace_back("  plan: NMT start, wait for 'operational', then the CiA 402 enable ladder");
  for (const hal::Error& e : p.problems) want.push_back("  problem: " + e.message());
  for (const std::string& w : want) {
    ++at;
    CHECK_TEXT(at < static_cast<int>(r.lines.size()), ("output ends before '" + w + "'").c_str());
    STRCMP_EQUAL(w.c_str(), r.lines[static_cast<std::size_t>(at)].c_str());
  }
}

const std::string kRealDir = IVPF_REAL_EDS_DIR;
bool real_present() { return std::filesystem::exists(kRealDir + "/maxon_epos4_module_50-5.eds"); }

}  // namespace

TEST_GROUP(CheckBus){};

TEST(CheckBus, GivenTheBuiltInConfigurationThenEveryDrivesWholePlanIsPrintedAndTheExitIsZero) {
  const Run r = check_bus("");
  can::config::BusFile bus;
  const hal::Result<> loaded = can::config::built_in_bus(bus, true);
  CHECK_TEXT(loaded.ok(), loaded.message().c_str());
  CHECK_EQUAL_TEXT(0, r.exit_code, dump(r).c_str());
  STRCMP_EQUAL("built-in bus configuration: 1000000 bit/s, SYNC every 4000 us, master node 0x7F", r.lines.at(0).c_str());
  for (int j = 0; j < 6; ++j) {
    CHECK_TRUE(bus.plans[static_cast<std::size_t>(j)].accepted());
    CHECK_EQUAL(41, bus.plans[static_cast<std::size_t>(j)].plan.count);
    check_block(r, bus, j);
  }
  STRCMP_EQUAL("6 of 6 drives accepted", r.lines.back().c_str());
  // The first step of every drive, by value: the identity check of 0x1000 (profile 402).
  CHECK_TRUE(find_line(r, "   1 read 0x1000:00, low 16 bits must equal 0x00000192") > 0);
}

namespace {
void refused_drives();
}

TEST(CheckBus, GivenRefusedDrivesThenEveryProblemOfEachIsListedTheOthersPlannedAndTheExitIsTwo) {
  // yaml-cpp keeps allocations of its own (as in test_bus_file): the whole body without the
  // leak detector's new/delete, so nothing it allocates is freed under the other.
  MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads();
  refused_drives();
  MemoryLeakWarningPlugin::restoreNewDeleteOverloads();
}

namespace {
void refused_drives() {
  const std::string dir = temp_dir();
  // A crafted drive with two problems: no position actual 0x6064, and 0x6060 read-only.
  std::string eds = slurp(std::string{IVPF_CAN_DIR} + "/eds/ivpf_cia402_drive.eds");
  const std::size_t b = eds.find("\n[6064]\n");
  const std::size_t e = eds.find("\n[", b + 1);
  CHECK_TRUE(b != std::string::npos && e != std::string::npos);
  eds.erase(b + 1, e - b);
  const std::size_t m = eds.find("\n[6060]\n");
  const std::size_t acc = eds.find("AccessType=", m);
  CHECK_TRUE(m != std::string::npos && acc != std::string::npos);
  eds.replace(acc, eds.find('\n', acc) - acc, "AccessType=ro");
  write(dir + "/broken.eds", eds);
  write(dir + "/ivpf_cia402_drive.eds", slurp(std::string{IVPF_CAN_DIR} + "/eds/ivpf_cia402_drive.eds"));
  const bool real = real_present();
  std::string bus = "options: {dcf_path: " + dir + "}\nmaster: {node_id: 127, bitrate: 1000000, sync_period: 4000}\n"
                    "defaults: {dcf: ivpf_cia402_drive.eds}\nnodes:\n";
  if (real) {
    bus += "  joint_1: {node_id: 1, dcf: " + kRealDir + "/maxon_epos4_module_50-5.eds}\n";
    bus += "  joint_2: {node_id: 2, dcf: " + kRealDir + "/pilz_prbt_0_1.dcf}\n";
    bus += "  joint_3: {node_id: 3, dcf: " + kRealDir + "/pilz_prbt_0_1.dcf, mode: csv}\n";  // the PRBT has no CSV
  } else {
    std::printf("\n*** SKIPPED (part): the real drives' files are absent: %s\n", kRealDir.c_str());
    bus += "  joint_1: {node_id: 1}\n  joint_2: {node_id: 2}\n  joint_3: {node_id: 3, mode: ip}\n";  // no IP in the shipped EDS
  }
  bus += "  joint_4: {node_id: 4}\n  joint_5: {node_id: 5, dcf: broken.eds}\n  joint_6: {node_id: 6, mode: pv}\n";
  write(dir + "/bus.yml", bus);
  const Run r = check_bus(dir + "/bus.yml");
  can::config::BusFile expected;
  const hal::Result<> loaded = can::config::check_bus_file(dir + "/bus.yml", expected);
  CHECK_TEXT(loaded.ok(), loaded.message().c_str());
  CHECK_EQUAL_TEXT(2, r.exit_code, dump(r).c_str());
  STRCMP_EQUAL((dir + "/bus.yml: 1000000 bit/s, SYNC every 4000 us, master node 0x7F").c_str(), r.lines.at(0).c_str());
  for (int j = 0; j < 6; ++j) check_block(r, expected, j);
  // Drive 3 refused for its mode, drive 5 for both of its problems, each named; the rest accepted.
  const auto& p3 = expected.plans[2];
  const auto& p5 = expected.plans[4];
  CHECK_FALSE(p3.accepted());
  CHECK_EQUAL(2, static_cast<int>(p5.problems.size()));
  const std::string broken = dir + "/broken.eds";
  CHECK_TRUE(find_line(r, "  problem: " + broken + ": [6060] AccessType: is ro: the master writes 0x6060:00 (the mode of operation)") > 0);
  CHECK_TRUE(find_line(r, "  problem: " + broken + ": [6064]: no such section: the master maps 0x6064:00 into 0x1A00:02 (the position feedback)") > 0);
  if (real) {
    CHECK_TRUE(find_line(r, "  problem: " + kRealDir + "/pilz_prbt_0_1.dcf: [6502] DefaultValue: no mode the master drives "
                            "(cyclic synchronous velocity (9): 0x6502 is 0x00000043, without bit 8)") > 0);
    CHECK_TRUE(expected.plans[1].cfg.mode == can::master::OperatingMode::kInterpolatedPosition);
    // The EPOS4's 0x60A8 (SI unit position) is checked to be increments, never written.
    bool checked = false;
    bool written = false;
    for (const std::string& l : r.lines) {
      checked = checked || l.find("read 0x60A8:00, must equal 0x00B50000") != std::string::npos;
      written = written || l.find("write 0x60A8") != std::string::npos;
    }
    CHECK_TRUE(checked);
    CHECK_FALSE(written);
  }
  for (int j : {0, 1, 3, 5}) CHECK_TRUE(expected.plans[static_cast<std::size_t>(j)].accepted());
  CHECK_TRUE(expected.plans[5].cfg.mode == can::master::OperatingMode::kProfileVelocity);
  STRCMP_EQUAL("4 of 6 drives accepted", r.lines.back().c_str());
}
}  // namespace

TEST(CheckBus, GivenABrokenBusFileThenTheErrorNamesFileAndKeyAndTheExitIsTwo) {
  const std::string path = temp_dir() + "/typo.yml";
  write(path, "master: {node_id: 127, bitrat: 1000000}\n");
  const Run r = check_bus(path);
  CHECK_EQUAL_TEXT(2, r.exit_code, dump(r).c_str());
  CHECK_TRUE(r.lines.empty());
  STRCMP_CONTAINS((path + ": master.bitrat").c_str(), r.err.c_str());
  STRCMP_CONTAINS("ivpf-fw: error: ", r.err.c_str());
}

// The start-up target passes the command socket's goal checks before the bus is touched: refused
// by name with exit 2, the CAN interface never opened (a name no machine has is given).
TEST_GROUP(StartTarget){};

TEST(StartTarget, GivenAnUnreachableTargetThenTheStartIsRefusedWithTheClosestReachablePointBeforeTheBus) {
  const Run r = run_fw("--can ivpfnosuch0 --target 1.1,0,0.3");
  CHECK_EQUAL_TEXT(2, r.exit_code, dump(r).c_str());
  STRCMP_CONTAINS("ivpf-fw: error: target: (1.100, 0.000, 0.300) refused: unreachable: the closest reachable tool point is (",
                  r.err.c_str());
  STRCMP_CONTAINS("; nothing moved", r.err.c_str());
  CHECK_TEXT(r.err.find("ivpfnosuch0") == std::string::npos, r.err.c_str());  // refused before the interface
}

TEST(StartTarget, GivenATargetUnderTheMountingPlaneOrInAZoneThenTheStartIsRefusedNamingTheCellElement) {
  Run r = run_fw("--can ivpfnosuch0 --target 0.4,0,-0.05");
  CHECK_EQUAL_TEXT(2, r.exit_code, dump(r).c_str());
  STRCMP_CONTAINS("refused: in-cell: -0.0500 m from the cell's mounting plane (tolerance 0.0100 m); nothing moved",
                  r.err.c_str());
  const std::string cfg = temp_dir() + "/zone.yaml";
  write(cfg,
        "can: ivpfnosuch0\n"
        "target: {position: [0.15, 0.27, 0.45], tolerance: 0.02}\n"
        "cell:\n"
        "  zones:\n"
        "    - {name: fixture, position: [0.15, 0.27, 0.45], size: [0.12, 0.12, 0.30], applies_to: tool}\n");
  r = run_fw("--config '" + cfg + "'");
  CHECK_EQUAL_TEXT(2, r.exit_code, dump(r).c_str());
  STRCMP_CONTAINS("refused: in-keep-out: -0.0600 m from the cell's fixture (tolerance 0.0200 m)", r.err.c_str());
}

TEST(StartTarget, GivenAReachableClearTargetThenItIsCheckedAndTheStartGoesOnToTheInterface) {
  const Run r = run_fw("--can ivpfnosuch0 --target 0.45,0,0.4");
  STRCMP_CONTAINS("ivpf-fw: target (0.450, 0.000, 0.400) checked: reachable, clear of the cell", r.err.c_str());
  // Then the interface, which this name is not: refused to start (1), not a usage error.
  CHECK_EQUAL_TEXT(1, r.exit_code, dump(r).c_str());
  STRCMP_CONTAINS("ivpfnosuch0", r.err.c_str());
}
