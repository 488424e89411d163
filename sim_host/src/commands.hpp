#pragma once
// The subcommands of ivpf-sim. Each lives in its own cmd_*.cpp and registers itself on the app;
// its callback sets the process exit code through `exit_code`.
#include <CLI/CLI.hpp>

#include <string>

namespace sim::cli {

// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the run itself failed (e.g. a scenario did not arrive)
inline constexpr int kExitUsage = 2;     // bad command line or malformed input

// `--set NAME=NUMBER` (run, sweep): false unless NAME is non-empty and NUMBER a whole finite number.
bool parse_set_option(const std::string& kv, std::string& name, double& value);

void add_fk_command(CLI::App& app, int& exit_code);
void add_run_command(CLI::App& app, int& exit_code);  // in-process simulator (issue 5)
void add_paper_command(CLI::App& app, int& exit_code);  // the paper's experiments (issue 5)
void add_sweep_command(CLI::App& app, int& exit_code);  // randomized sweep (issue 5)
void add_distance_command(CLI::App& app, int& exit_code);  // shape distances (issue 3)
void add_drives_command(CLI::App& app, int& exit_code);  // CAN stand-ins (issue 6)
void add_sensor_command(CLI::App& app, int& exit_code);
void add_e2e_command(CLI::App& app, int& exit_code);  // end to end over CAN (issue 7)

}  // namespace sim::cli
